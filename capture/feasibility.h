// Contact and kinematic limits of a capture candidate (docs/CAPTURE_MATH.md,
// "Contact and kinematic limits"). A candidate is feasible when every configured check holds;
// the checks that fail are reported as a bit set of Violation.
//
// The checks are exact: along a captured parabolic motion the speed is known in closed form
// from the orbital energy, so the extremes of the leg force and of the friction ratio over the
// whole motion are computed, not sampled.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "capture/types.h"

namespace footholds::capture {

enum Violation : std::uint32_t {
  kComHeight = 1u << 0,  ///< "com_height": gamma outside [h_min, h_max] (paper eq. (12))
  kLegLength = 1u << 1,  ///< "leg_length": CoM-foothold distance at touchdown or at rest
  kLegForce = 1u << 2,   ///< "leg_force": leg force [g] along the motion outside its range
  kFriction = 1u << 3,   ///< "friction": the leg force leaves the friction cone
  kSlope = 1u << 4,      ///< "slope": the segment under the foothold is too steep
  kEdge = 1u << 5,       ///< "edge": the foothold is too close to its segment's ends
  kClearance = 1u << 6,  ///< "clearance": the CoM path comes too close to the terrain
  /// With a swing (swing.h): "stance_force": the stance leg would have to pull before
  /// touchdown; "stance_friction": its force leaves the stance foot's friction cone;
  /// "swing_clearance": the swing foot's way to the foothold does not clear the terrain.
  kStanceForce = 1u << 7,
  kStanceFriction = 1u << 8,
  kSwingClearance = 1u << 9,
  /// "step_length": the foothold lies farther than swing.max_step from the swing's start.
  kStepLength = 1u << 10,
};
inline constexpr int kViolationCount = 11;

/// The name of violation bit `i` (0-based), as written in result files.
const char* violationName(int i);

/// Kinematic and contact limits. A limit left empty is not checked.
struct Limits {
  std::optional<Range> com_height;    ///< gamma [m]
  std::optional<Range> leg_length;    ///< [m]
  std::optional<Range> leg_force_g;   ///< leg force per unit weight [-]
  std::optional<double> friction;     ///< friction coefficient mu >= 0
  std::optional<double> max_slope;    ///< [deg] in [0, 90]
  std::optional<double> edge_margin;  ///< [m] >= 0
  std::optional<double> clearance;    ///< [m] >= 0

  /// Throws a usage Error naming the bad field (prefixed with `prefix`).
  void validate(const std::string& prefix = "limits.") const;
};

/// The default robot profile: a human-sized biped (CoM about 0.95 m high standing, legs up to
/// 1.3 m). The run's configuration starts from it; `footholds config --defaults` prints it.
Limits defaultRobotLimits();

/// A captured parabolic motion in base-centred forward coordinates X in [-D, 0]:
/// f(X) = a X^2 + beta X + gamma is the CoM height above the base, h(X) = gamma - a X^2 the
/// denominator of paper eq. (3).
struct CapturedMotion {
  double a = 0.0;
  double beta = 0.0;   ///< 2 a D + b
  double gamma = 0.0;  ///< CoM height above the base at rest
  double D = 0.0;      ///< forward distance from the CoM to the base at touchdown, > 0
  [[nodiscard]] double f(double X) const { return (a * X + beta) * X + gamma; }
  [[nodiscard]] double h(double X) const { return gamma - a * X * X; }
};

/// Leg force per unit weight at X: |r - r_b| (1 + xd^2 z'' / g) / h, which on the captured
/// motion simplifies to |r - r_b| gamma^2 / h^3 (so the leg never pulls). 1 at rest.
double legForceG(const CapturedMotion& m, double X);

/// Exact [min, max] of legForceG over X in [-D, 0] (endpoints and the real roots of the
/// quintic d/dX (|r - r_b|^2 / h^6) = 0).
Range legForceRange(const CapturedMotion& m);

/// Whether legForceG stays inside `limit` over the motion: a cheap interval bound first,
/// the exact extremes only when the bound is inconclusive.
bool legForceWithin(const CapturedMotion& m, const Range& limit);

/// Largest |tangential / normal| ratio of the leg force w.r.t. a foothold segment of forward
/// slope s, over the motion; +inf if the force ever stops pressing into the segment. The ratio
/// is monotone in X (its derivative is (1 + s^2) h / normal^2 > 0), so the ends decide.
double frictionRatio(const CapturedMotion& m, double s);

}  // namespace footholds::capture
