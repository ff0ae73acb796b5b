// An independent integrator for the tests: the point-mass pendulum on a parabolic CoM path,
// derived here from paper eqs. (1)-(2) (not from the library's eq. (3) code), integrated with
// RK4 at a step scaled to the pendulum's own time constant.
#pragma once

#include <algorithm>
#include <cmath>

namespace footholds::testing {

enum class Fate { kCaptured, kOvershoot, kUndershoot, kUndecided };

struct ReferenceProblem {
  double g = 9.81;
  double z0 = 1.0;  ///< CoM height at x = 0
  double vx = 1.0;  ///< > 0
  double b = 0.0;   ///< path slope at x = 0
  double a = 0.0;   ///< path coefficient, z = a x^2 + b x + z0
  double xb = 0.5;  ///< base, ahead of the CoM
  double zb = 0.0;
};

/// Integrates from x = 0 and classifies the motion: captured when it gets within
/// (pos_tol, vel_tol) of rest above the base before passing it or turning back.
inline Fate referenceFate(const ReferenceProblem& p, double pos_tol, double vel_tol) {
  auto z = [&](double x) { return (p.a * x + p.b) * x + p.z0; };
  auto dz = [&](double x) { return 2.0 * p.a * x + p.b; };
  const double ddz = 2.0 * p.a;
  // Contact force along the rod r - r_b with scalar f: m xdd = X f, m zdd = Z f - m g, and
  // the path constraint zdd = z' xdd + z'' xd^2 give f = (g + z'' xd^2) / (Z - z' X).
  auto acc = [&](double x, double v) {
    const double X = x - p.xb;
    const double Z = z(x) - p.zb;
    const double f = (p.g + ddz * v * v) / (Z - dz(x) * X);
    return X * f;
  };
  const double gamma = z(p.xb) - p.zb;
  const double omega = std::sqrt(p.g / std::fabs(gamma));
  // The initial phase can be much faster than the final one: scale by both rates.
  const double omega0 = std::sqrt(std::fabs((p.g + ddz * p.vx * p.vx) / (z(0.0) - p.zb)));
  const double dt = 0.002 / std::max(omega, omega0);
  const long steps = static_cast<long>(80.0 / omega / dt);
  double x = 0.0, v = p.vx;
  for (long i = 0; i < steps; ++i) {
    // Take smaller steps while the acceleration is large against the speed.
    double h = dt;
    const double a1 = acc(x, v);
    while (std::fabs(a1) * h > 0.02 * (std::fabs(v) + vel_tol) && h > dt / 1024.0) h *= 0.5;
    const double k1x = v, k1v = a1;
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, k2x);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, k3x);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, k4x);
    x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (std::fabs(x - p.xb) < pos_tol && std::fabs(v) < vel_tol) return Fate::kCaptured;
    if (x > p.xb) return Fate::kOvershoot;
    if (v < 0.0) return Fate::kUndershoot;
  }
  return Fate::kUndecided;
}

}  // namespace footholds::testing
