// The paper's shooting-and-bisection method (Algorithms 1 and 2), with RK4 integration of
// paper eq. (3). A second, independent method: it handles any path family (ComPath), and it
// checks the exact solver. Works in the forward frame (the CoM moves towards +x).
#pragma once

#include <optional>
#include <string>

#include "capture/path.h"
#include "capture/types.h"

namespace footholds::capture {

/// The most integration steps one shot may take (horizon / dt): a finer dt takes hours.
inline constexpr double kMaxStepsPerShot = 1e6;

/// Shooting parameters (problem file key "shooting"), with the documented defaults.
struct ShootingOptions {
  double dt = 0.001;                  ///< RK4 step [s]
  double position_tolerance = 0.001;  ///< delta_p of paper eq. (13) [m]
  double velocity_tolerance = 0.001;  ///< delta_v of paper eq. (13) [m/s]
  double horizon = 5.0;               ///< maximum integrated time per shot [s]
  int max_iterations = 60;            ///< N_it, bisection steps of Algorithms 1 and 2
  /// Algorithm 2 searches a over the parabolas whose CoM height above the base at rest lies
  /// in [z_min, z_max] (paper Sec. III-C: a_min, a_max). That range is the com_height limit
  /// when one is set, else this one [m].
  Range com_height_search{0.01, 10.0};

  /// Throws a usage Error naming the bad field (prefixed with `prefix`).
  void validate(const std::string& prefix = "shooting.") const;
};

enum class ShotOutcome {
  kCaptured,    ///< |xb - x| < delta_p and |xd| < delta_v (paper eq. (13))
  kOvershoot,   ///< x > xb: the CoM passed over the base
  kUndershoot,  ///< xd < 0: the CoM turned back before the base
  kTangency,    ///< h <= 0: the rod became tangent to the path (paper eq. (14))
  kHorizon,     ///< none of the above within the horizon, or too stiff to integrate (a step
                ///< below dt / 4096 would be needed): no verdict
};

struct Shot {
  ShotOutcome outcome = ShotOutcome::kHorizon;
  double x = 0.0;   ///< final horizontal position [m]
  double xd = 0.0;  ///< final horizontal velocity [m/s]
  double t = 0.0;   ///< integrated time [s]
  int steps = 0;
};

/// Integrates paper eq. (3) with RK4 from (x0, xd0 > 0) towards a base ahead (base.x > x0),
/// stopping early on capture, overshoot, undershoot or tangency. The step is opt.dt, halved
/// (down to dt / 4096) where the speed would change by more than 5% in one step, or where one
/// step would cover more than a quarter of the remaining way to the base.
Shot shoot(const ComPath& path, double x0, double xd0, Point2 base, double g,
           const ShootingOptions& opt);

/// Result of a bisection search.
struct ShootingResult {
  bool found = false;
  double value = 0.0;  ///< a (Algorithm 2) or xb (Algorithm 1)
  double z = 0.0;      ///< zb (Algorithm 1)
  int iterations = 0;  ///< bisection steps used
};

/// The [z_min, z_max] that Algorithm 2 searches: the com_height limit where set, else
/// opt.com_height_search (for either open end of the limit too).
Range searchRange(const ShootingOptions& opt, const std::optional<Range>& com_height);

/// Paper Algorithm 2: the a of the parabola (paper eq. (15)) through the state that makes
/// `base` a capture point, by bisection on a in [a_min, a_max] (from searchRange) starting
/// from a_max. State in world coordinates, vx != 0 (mirrored internally when vx < 0).
ShootingResult shootingCurvature(const State& s, Point2 base, double g, const ShootingOptions& opt,
                                 const std::optional<Range>& com_height = std::nullopt);

/// Paper Algorithm 1: the capture point on the segment (p1, p2) for a given path, by
/// bisection on xb starting from the far end. State in world coordinates, vx != 0; `path`
/// in world coordinates.
ShootingResult shootingCapturePoint(const ComPath& path, const State& s, Point2 p1, Point2 p2,
                                    double g, const ShootingOptions& opt);

}  // namespace footholds::capture
