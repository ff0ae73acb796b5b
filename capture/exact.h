// The exact capture solver: closed forms from the conserved orbital energy of the NIP on a
// parabolic path (docs/CAPTURE_MATH.md, "Exact capture condition"). No integration.
//
// Everything is solved in the forward frame of the motion: D = sigma (x - x0) with
// sigma = sign(vx0), so that the CoM always moves towards +D at speed |vx0|. This is the
// paper's mirroring for vx0 < 0 (x -> 2 x0 - x: a unchanged, b flips).
#pragma once

#include <array>
#include <optional>

#include "capture/types.h"

namespace footholds::capture {

/// The state seen along its direction of motion. Requires vx != 0.
struct ForwardFrame {
  double x0 = 0.0;     ///< world x of the CoM [m]
  double z0 = 0.0;     ///< CoM height [m]
  double speed = 0.0;  ///< |vx0| > 0 [m/s]
  double b = 0.0;      ///< path slope dz/dD at the CoM = vz0 / |vx0| [-]
  double sigma = 1.0;  ///< sign of vx0
  double g = kDefaultGravity;

  static ForwardFrame of(const State& s, double g);
  [[nodiscard]] double distance(double x) const { return sigma * (x - x0); }
  [[nodiscard]] double worldX(double d) const { return x0 + sigma * d; }
  /// The world-frame b of paper eq. (15): vz0 / vx0.
  [[nodiscard]] double worldB() const { return sigma * b; }
};

/// A parabola (paper eq. (15)) that captures at a foothold D ahead, with the quantities of
/// CAPTURE_MATH.md: H = z0 + b D - zb (initial tangent line above the base) and
/// gamma = a D^2 + H (CoM height above the base at rest).
struct ExactCapture {
  double a = 0.0;
  double H = 0.0;
  double gamma = 0.0;
};

/// Algorithm 2 in closed form: a = (2H/D^2)(vx0^2 H / (g D^2) - 1). Empty when no parabola of
/// the family captures there: D <= 0, H <= 0, or gamma <= 0 (equivalently 2 vx0^2 H <= g D^2).
std::optional<ExactCapture> exactCurvature(const ForwardFrame& f, double d, double zb);

/// Algorithm 2 in closed form in world coordinates. Empty when vx0 = 0 or none captures.
std::optional<ExactCapture> exactCurvature(const State& s, Point2 base, double g);

/// Orbital energy of the parabolic NIP in base-centred coordinates X = x - xb (per unit
/// mass, with f(X) = a X^2 + beta X + gamma): E = 1/2 Xd^2 (gamma - a X^2)^2
/// + g (a X^4 / 4 - gamma X^2 / 2). Conserved by paper eq. (3); zero at rest above the base.
double parabolaOrbitalEnergy(double a, double gamma, double X, double Xd, double g);

/// Capture points on one segment, ascending in forward distance (at most two).
struct SegmentCaptures {
  std::array<double, 2> d{};  ///< forward distances D of the capture points
  int count = 0;
};

/// Algorithm 1 in closed form on the segment (p1, p2) (world coordinates, non-vertical) for
/// the parabola with coefficient a through the state. With H = z0 + b D - zb linear in D
/// along the segment, the capture condition vx0^2 H^2 = (g D^2 / 2)(a D^2 + 2H) factors as
/// H = kappa D^2 with kappa = g (1 + sqrt(1 + 2 vx0^2 a / g)) / (2 vx0^2) (the other root has
/// gamma < 0), a quadratic in D. a = 0 gives the straight path: g D^2 = vx0^2 H.
/// Only roots with D > 0 inside the segment are returned. Empty when a < -g / (2 vx0^2).
SegmentCaptures exactCapturesOnSegment(const ForwardFrame& f, double a, Point2 p1, Point2 p2);

/// Squared horizontal speed along the captured motion at X in [-D, 0]:
/// Xd^2 = g X^2 (2 gamma - a X^2) / (2 (gamma - a X^2)^2) (from E = 0).
double capturedSpeedSquared(double a, double gamma, double X, double g);

}  // namespace footholds::capture
