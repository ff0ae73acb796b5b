// Paper Algorithm 3: enumerate the capture points and their parabolic CoM paths (paper
// eq. (15)) on a polygonal terrain, on the candidate grid of docs/INTERFACES.md, and
// classify each against the limits of feasibility.h. Two methods: the exact solver (closed
// forms, exact.h) and the paper's shooting method (shooting.h).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "capture/feasibility.h"
#include "capture/shooting.h"
#include "capture/swing.h"
#include "capture/terrain_index.h"
#include "capture/types.h"

namespace footholds::capture {

enum class Method { kExact, kShooting };

/// Parses "exact" / "shooting". @throws Error (usage) for anything else.
Method parseMethod(const std::string& name);
const char* methodName(Method m);

struct CaptureOptions {
  double gravity = kDefaultGravity;  ///< [m/s^2], > 0
  double resolution = 0.01;          ///< candidate grid step [m], > 0
  Method method = Method::kExact;
  Limits limits;             ///< unset limits are not checked
  ShootingOptions shooting;  ///< used by Method::kShooting
  /// The swing (swing.h): each candidate's capture path starts from the CoM's state when its
  /// foot lands. Off by default.
  SwingOptions swing;
  /// Refuse problems whose grid holds more candidate positions than this (a guard against
  /// a resolution that would run for hours, or whose candidates would not fit in memory: 2e6
  /// candidates are about 150 MB, and 460 MB of JSON, written a candidate at a time).
  long max_grid_points = 2'000'000;
  /// Capture in up to this many steps (steps.h, planSteps): 1 (one step, the paper's) to 3;
  /// more than one needs a swing (the model of the motion between the steps).
  int max_steps = 1;

  /// Throws a usage Error naming the bad field.
  void validate() const;
};

/// One capture point on the terrain (a foothold candidate).
struct Candidate {
  double x = 0.0, z = 0.0;       ///< foothold (pendulum base) [m]
  int polyline = 0;              ///< terrain polyline index
  int segment = 0;               ///< segment index in the polyline
  long k = 0;                    ///< grid index: x = x0 + k * resolution * sign(vx)
  double a = 0.0, b = 0.0;       ///< the capture path, paper eq. (15), world frame
  double com_height = 0.0;       ///< gamma: CoM height above the foothold at rest [m]
  std::uint32_t violations = 0;  ///< bit set of Violation
  int iterations = 0;            ///< bisection steps (shooting method; 0 for exact)
  /// With a swing: its time [s] and the CoM's state at touchdown (the capture path's start;
  /// a and b are of the path from there). Without: 0 and the state at the push.
  double swing_time = 0.0;
  State touchdown;
  /// With max_steps > 1 (steps.h, planSteps): the least steps from this foothold that bring
  /// the robot to rest (1: it captures; 0: none within max_steps); for steps > 1 one such
  /// plan's later footholds (`next`, steps - 1 of them) and the extent along x of the second
  /// footholds that lead to rest in that many steps.
  int steps = 0;
  std::array<Point2, 2> next{};
  double second_lo = 0.0, second_hi = 0.0;
  [[nodiscard]] bool feasible() const { return violations == 0; }
  /// The height of its capture path, paper eq. (15), at `at` (from its start, `touchdown`).
  [[nodiscard]] double pathZ(double at) const {
    const double u = at - touchdown.x;
    return (a * u + b) * u + touchdown.z;
  }
};

inline constexpr double kMaxCoordinate = 1e6;  ///< [m] positions, terrain coordinates
inline constexpr double kMaxSpeed = 1e4;       ///< [m/s]
/// The shooting method is refused when grid points x max_iterations exceed this (its work),
inline constexpr double kMaxShootingShots = 5e6;
/// ... or when its shots' integration steps could exceed this (shots x horizon / dt: at the
/// default dt and horizon, what kMaxShootingShots allows; a finer dt needs fewer shots).
inline constexpr double kMaxShootingSteps = 2.5e10;

/// Throws a usage Error unless the state is finite and within +-kMaxCoordinate, +-kMaxSpeed.
void validateState(const State& s);

/// The candidate grid indices k >= 1 (x_k = x0 + sign(vx) k resolution) that a non-vertical
/// segment holds: [first, last], empty when first > last. Membership is decided per k: a
/// vertex within the floating-point rounding bound of computing its k (8 ulp of the
/// coordinates' magnitude over the resolution) is on that grid point, so 1.36 = 1.0 + 36 x 0.01
/// belongs to its segment whatever the binary rounding of 0.36 / 0.01. A vertex shared with an
/// earlier non-vertical segment of the polyline (directly, or across vertical risers) counts
/// once, on that earlier segment (docs/INTERFACES.md, "Candidate grid").
struct GridRange {
  long first = 1, last = 0;
  [[nodiscard]] bool empty() const { return first > last; }
  [[nodiscard]] long size() const { return empty() ? 0 : last - first + 1; }
};
GridRange gridRange(double x0, double sigma, double resolution, const TerrainSegment& segment);

/// The swing of a problem resolved against its terrain: the stance foot (given, or the
/// terrain point below the CoM), the swing foot's start, the slope under the stance foot, and
/// the fall over the longest swing time any grid point needs. Empty without a swing (or with
/// the CoM at rest). @throws Error (usage) when no terrain lies below the CoM for a default
/// stance foot, or the CoM is not above the stance foot.
struct ResolvedSwing {
  Point2 stance, start;
  double t_max = 0.0;
  Fall fall;
};
std::optional<ResolvedSwing> resolveSwing(const TerrainIndex& terrain, const State& s,
                                          const CaptureOptions& opt);

/// Algorithm 3: all candidates, sorted by grid index k then polyline then segment, written
/// into `out` (cleared first). Does not allocate when `out` already has the capacity (reuse
/// the buffer across calls). vx = 0: the single terrain point below the CoM, at k = 0.
/// @throws Error (usage) for invalid options, state, or a grid over max_grid_points.
/// With `swing`, that resolved swing (resolveSwing of the same terrain, state and options) is
/// used rather than resolved again.
void enumerateCandidates(const TerrainIndex& terrain, const State& s, const CaptureOptions& opt,
                         std::vector<Candidate>& out, const ResolvedSwing* swing = nullptr);

/// The foothold's own checks, whatever the motion onto it: its segment's slope (`tan_max_slope`:
/// tan of limits.max_slope, +inf when unchecked) and its distance to the segment's ends less
/// their uncertainty (limits.edge_margin). The kSlope and kEdge bits.
std::uint32_t footholdViolations(const Limits& limits, double tan_max_slope,
                                 const TerrainSegment& segment, Point2 base);

/// The violations of a capture at (xb, zb) on `segment` with path coefficient a: the checks of
/// feasibility.h. Requires a valid capture (vx != 0, D > 0, H > 0, gamma > 0).
std::uint32_t evaluateLimits(const TerrainIndex& terrain, const State& s, double g,
                             const Limits& limits, const TerrainSegment& segment, Point2 base,
                             double a);

/// The steps a controller takes from the candidates (indices into them): `chosen`, the
/// feasible candidate closest to the robot (the least |x - x0|, the paper's rule: "the foot is
/// set to move to the Capture Point closest to the robot"), and `most_robust`, the feasible
/// candidate with the largest margin: its distance to the nearest infeasible candidate and to
/// every edge (a polyline's end or a riser, less the edge's uncertainty), whichever is nearer.
/// Empty when no candidate is feasible.
struct StepChoice {
  std::optional<std::size_t> chosen, most_robust;
  double margin = 0.0;  ///< most_robust's margin [m]
};
StepChoice chooseSteps(const std::vector<Candidate>& candidates, const TerrainIndex& terrain,
                       const State& s);

/// A capture point on the terrain found by Algorithm 1.
struct TerrainCapture {
  Point2 point;
  int polyline = 0;
  int segment = 0;
  int iterations = 0;  ///< shooting method only
};

/// Algorithm 1: the first capture point along the motion for the parabola with coefficient a
/// (a = 0: the straight path tangent to the velocity), ignoring the limits, or empty.
std::optional<TerrainCapture> firstCapturePoint(const TerrainIndex& terrain, const State& s,
                                                double a, const CaptureOptions& opt);

/// Algorithm 2: the parabola coefficient a that makes `target` a capture point, or empty.
struct TargetCurvature {
  double a = 0.0;
  int iterations = 0;
};
std::optional<TargetCurvature> targetCurvature(const State& s, Point2 target,
                                               const CaptureOptions& opt);

}  // namespace footholds::capture
