// CoM paths z(x) for the nonlinear inverted pendulum (NIP), and the NIP dynamics.
//
// A path constrains the CoM to z(x) in the push plane. The parabola of paper eq. (15) is the
// family the capture core enumerates; any other path can be integrated by the shooting method.
#pragma once

#include "capture/types.h"

namespace footholds::capture {

/// A CoM path z(x) with its first and second derivatives. Implementations must be cheap to
/// evaluate: the shooting integrator calls them several times per RK4 step.
class ComPath {
 public:
  virtual ~ComPath() = default;
  [[nodiscard]] virtual double z(double x) const = 0;    ///< height [m]
  [[nodiscard]] virtual double dz(double x) const = 0;   ///< dz/dx [-]
  [[nodiscard]] virtual double ddz(double x) const = 0;  ///< d2z/dx2 [1/m]
};

/// Paper eq. (15): z(x) = a (x - x0)^2 + b (x - x0) + z0, so z'' = 2a (a is the paper's
/// coefficient, not a curvature). b = vz0 / vx0 makes the path tangent to the initial velocity.
class ParabolaPath final : public ComPath {
 public:
  ParabolaPath(double a, double b, double x0, double z0) : a_(a), b_(b), x0_(x0), z0_(z0) {}
  /// The parabola through the state's position, tangent to its velocity (requires vx != 0).
  static ParabolaPath fromState(const State& s, double a) { return {a, s.vz / s.vx, s.x, s.z}; }
  [[nodiscard]] double z(double x) const override {
    const double u = x - x0_;
    return (a_ * u + b_) * u + z0_;
  }
  [[nodiscard]] double dz(double x) const override { return 2.0 * a_ * (x - x0_) + b_; }
  [[nodiscard]] double ddz(double /*x*/) const override { return 2.0 * a_; }
  [[nodiscard]] double a() const { return a_; }
  [[nodiscard]] double b() const { return b_; }

 private:
  double a_, b_, x0_, z0_;
};

/// A path seen in the frame mirrored about x = xm (x -> 2 xm - x), used to turn a motion
/// with vx < 0 into one with vx > 0. z is unchanged, z' flips sign, z'' is unchanged.
class MirroredPath final : public ComPath {
 public:
  MirroredPath(const ComPath& path, double xm) : path_(path), xm_(xm) {}
  [[nodiscard]] double z(double x) const override { return path_.z(2.0 * xm_ - x); }
  [[nodiscard]] double dz(double x) const override { return -path_.dz(2.0 * xm_ - x); }
  [[nodiscard]] double ddz(double x) const override { return path_.ddz(2.0 * xm_ - x); }

 private:
  const ComPath& path_;
  double xm_;
};

/// The denominator of eqs. (3)/(4): h = (z - zb) - (x - xb) z'. The motion is defined only
/// while h > 0; h = 0 is the rod-tangency singularity (paper eqs. (14), (16)).
inline double pendulumDenominator(const ComPath& path, double x, Point2 base) {
  return (path.z(x) - base.z) - (x - base.x) * path.dz(x);
}

/// Paper eq. (3), horizontal NIP dynamics: xdd = (x - xb)(g + xd^2 z'') / h.
inline double horizontalAcceleration(const ComPath& path, double x, double xd, Point2 base,
                                     double g) {
  return (x - base.x) * (g + xd * xd * path.ddz(x)) / pendulumDenominator(path, x, base);
}

/// Paper eq. (4), vertical NIP dynamics: zdd = ((z - zb) xd^2 z'' + (x - xb) g z') / h.
inline double verticalAcceleration(const ComPath& path, double x, double xd, Point2 base,
                                   double g) {
  return ((path.z(x) - base.z) * xd * xd * path.ddz(x) + (x - base.x) * g * path.dz(x)) /
         pendulumDenominator(path, x, base);
}

}  // namespace footholds::capture
