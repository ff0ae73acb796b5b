// The swing (docs/CAPTURE_MATH.md, "The swing"): a step takes time, and while the swing foot
// travels the CoM falls about the stance foot. The paper's simulation predicts that fall
// "based on an inverted pendulum describing a circle" over the time the foot needs to reach
// the ground; the capture paths (paper eq. (15)) start from the state at touchdown.
//
// Two models of the fall about the stance foot (xs, zs):
//  - pendulum: a rigid leg of length L, the CoM on a circle, L theta'' = g sin theta (theta from
//    the vertical). The velocity along the leg at the push cannot be kept by a rigid leg: it is
//    dropped, the tangential part kept. Integrated by its Taylor series (order 12, from the
//    recurrences of theta'' = (g / L) sin theta, sin and cos carried as series too) in steps
//    of 0.3 / (sqrt(theta'^2 + 4 g / L) + sqrt(g / L)), each step's series the state at any
//    time within it: the orbital energy is kept to rounding (measured below 1e-14 of itself
//    down to the horizontal). A CoM that has fallen to the stance foot's height has fallen (the
//    time found within its step): no step lands after that (horizon()).
//  - lip: constant height, x'' = w^2 (x - xs), w^2 = g / (z0 - zs), in closed form (cosh, sinh);
//    the vertical velocity is dropped.
// The stance leg is checked as any leg: its force must never pull (pendulum: g cos theta -
// L theta'^2 >= 0 per unit mass) and must stay inside the stance foot's friction cone.
//
// Plain values, no I/O: the capture core.
#pragma once

#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "capture/types.h"

namespace footholds::capture {

enum class SwingModel { kPendulum, kLip };

/// Parses "pendulum" / "lip". @throws Error (usage) for anything else.
SwingModel parseSwingModel(const std::string& name);
const char* swingModelName(SwingModel m);

/// The longest swing time [s]: a candidate whose step would take longer is not listed.
inline constexpr double kMaxSwingTime = 10.0;

struct SwingOptions {
  bool enabled = false;          ///< off: every output as without a swing
  std::optional<Point2> stance;  ///< the stance foot; empty: the terrain point below the CoM
  std::optional<Point2> start;   ///< the swing foot's start; empty: the stance foot
  SwingModel model = SwingModel::kPendulum;
  /// The swing time: fixed, or the law T = min_time + |xb - start.x| / max_speed (a farther
  /// step takes longer; xb the foothold's x). Exactly one of `time` and `max_speed`.
  std::optional<double> time;
  double min_time = 0.0;
  std::optional<double> max_speed;
  double height = 0.1;      ///< the swing foot's apex over the higher of its two ends [m]
  double clearance = 0.02;  ///< its least height over the terrain at mid-swing [m]
  /// The longest step: the largest distance along x from a swing's start to its foothold
  /// [m] (a farther one violates "step_length"); empty: no limit. A later step of a plan
  /// (steps.h) starts from its stance foot.
  std::optional<double> max_step;

  /// @throws Error (usage) naming the bad field, prefixed with `prefix`.
  void validate(const std::string& prefix = "swing.") const;
  /// The swing time of a step to foothold x (from the swing foot's start `start_x`).
  [[nodiscard]] double timeFor(double x, double start_x) const {
    return time ? *time : min_time + std::fabs(x - start_x) / *max_speed;
  }
};

/// The fall about the stance foot from the state at the push, over [0, t_max].
class Fall {
 public:
  /// The order of each step's Taylor series of theta (pendulum).
  static constexpr int kOrder = 12;
  /// Per step: the series' coefficients a_0 .. a_kOrder, then cos a_0.
  static constexpr std::size_t kStride = kOrder + 2;

  /// `stance_slope`: dz/dx of the terrain under the stance foot (its friction cone's axis);
  /// `friction`: its coefficient (empty: not checked). @throws Error (usage) when the CoM is
  /// not above the stance foot or t_max is outside [0, kMaxSwingTime].
  Fall(const State& push, Point2 stance, SwingModel model, double g, double t_max,
       double stance_slope = 0.0, std::optional<double> friction = std::nullopt);

  /// The CoM's state t after the push, 0 <= t <= horizon().
  [[nodiscard]] State at(double t) const;
  /// t_max, or (pendulum) when the CoM fell to the stance foot's height before it: no step
  /// lands later.
  [[nodiscard]] double horizon() const { return t_max_; }
  /// The speed the model drops at the push: along the leg (pendulum), vertical (lip) [m/s].
  [[nodiscard]] double droppedVelocity() const { return dropped_; }
  /// The first time the stance leg would have to pull (+inf when never within t_max).
  [[nodiscard]] double forceLostAt() const { return force_lost_; }
  /// The first time the stance leg's force leaves the friction cone (+inf: never, or unchecked).
  [[nodiscard]] double frictionLostAt() const { return friction_lost_; }
  /// The stance leg's force per unit weight along the leg at time t (pendulum: (g cos theta -
  /// L theta'^2) / g; lip: L / h).
  [[nodiscard]] double legForce(double t) const;
  /// The orbital energy per unit mass at time t (pendulum: L^2 theta'^2 / 2 + g L cos theta;
  /// lip: the LIP's orbital energy vx^2 / 2 - w^2 (x - xs)^2 / 2): constant along the fall.
  [[nodiscard]] double energy(double t) const;
  /// Pendulum: a bound b with sigma x >= b for the CoM at every time of the integration step
  /// that holds t, when the CoM moves along sigma (+1 or -1) throughout that step; -inf
  /// otherwise (and for lip). A grid point x with sigma x < b lies behind the CoM whenever its
  /// foot lands within that step: no capture (enumerateCandidates skips it without a fall).
  [[nodiscard]] double forwardBound(double t, double sigma) const;
  /// Pendulum: whether a foothold at (x, zb) is out of the CoM's reach whenever its foot
  /// lands within the integration step that holds t (the CoM moving along sigma all through
  /// it): 2 vx^2 H <= g D^2 for every state of the step (exactCurvature's test fails), from
  /// bounds of the step's angle, rate and position. False when no bound holds (and for lip).
  [[nodiscard]] bool beyondReach(double t, double sigma, double x, double zb, double g) const;
  [[nodiscard]] Point2 stance() const { return stance_; }
  [[nodiscard]] SwingModel model() const { return model_; }

 private:
  struct Angle {
    double theta, omega;  ///< theta, theta'
  };
  [[nodiscard]] Angle angleAt(double t) const;
  /// Pendulum: the integration step holding t when the CoM moves along sigma all through it
  /// (forwardBound's and beyondReach's condition); empty otherwise.
  [[nodiscard]] std::optional<std::size_t> stepMovingAlong(double t, double sigma) const;
  [[nodiscard]] double frictionExcess(double t) const;  // > 0 outside the cone
  /// The first t in [0, t_max] where f > 0: f at every step's start (index) and at `also`
  /// (a time where f may peak between two: theta's turn), refined by bisection on f(t)
  /// (+inf: none).
  template <class Fk, class Ft>
  double firstPositive(Fk&& at_sample, Ft&& at_time, double also) const;

  State push_;
  Point2 stance_;
  SwingModel model_;
  double g_ = kDefaultGravity, t_max_ = 0.0;
  double psi_ = 0.0;  ///< the stance terrain normal's angle from the vertical
  std::optional<double> friction_;
  double length_ = 0.0, w_ = 0.0, h_ = 0.0, dropped_ = 0.0;
  double step_ = 0.0;
  std::vector<double> coeffs_;  ///< pendulum: kStride values per step (kOrder)
  /// pendulum: the CoM's x and theta' at every step's start, and at the last step's end
  std::vector<double> step_x_, step_omega_;
  struct StepAngle {
    double theta, sin, cos;
  };
  std::vector<StepAngle> step_theta_;  ///< pendulum: theta at the same times
  double force_lost_ = kInf, friction_lost_ = kInf;
};

/// The swing foot's way from `start` to the foothold `end`: the parabola in x through both
/// whose apex lies `height` over the higher end, z(u) = z_s + (z_e - z_s) u + 4 c u (1 - u),
/// u = (x - x_s) / (x_e - x_s). Whether it keeps `clearance` over the terrain at mid-swing:
/// the same parabola with its bulge c less the clearance (and less a segment's rise) stays on
/// or above every segment between the two (within 1e-9 m). Vertical segments strictly between
/// count by their top.
class TerrainIndex;
bool swingClears(const TerrainIndex& terrain, Point2 start, Point2 end, double height,
                 double clearance);

}  // namespace footholds::capture
