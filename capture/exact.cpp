#include "capture/exact.h"

#include <cmath>
#include <utility>

#include "common/error.h"

namespace footholds::capture {

ForwardFrame ForwardFrame::of(const State& s, double g) {
  FOOTHOLDS_CHECK(s.vx != 0.0);
  ForwardFrame f;
  f.x0 = s.x;
  f.z0 = s.z;
  f.sigma = s.vx > 0.0 ? 1.0 : -1.0;
  f.speed = std::fabs(s.vx);
  f.b = s.vz / f.speed;
  f.g = g;
  return f;
}

std::optional<ExactCapture> exactCurvature(const ForwardFrame& f, double d, double zb) {
  if (!(d > 0.0)) return std::nullopt;
  const double H = f.z0 + f.b * d - zb;
  if (!(H > 0.0)) return std::nullopt;
  const double d2 = d * d;
  const double v2 = f.speed * f.speed;
  // gamma = H (2 vx^2 H / (g D^2) - 1) > 0  <=>  2 vx^2 H > g D^2.
  const double twoV2H = 2.0 * v2 * H;
  const double gD2 = f.g * d2;
  if (!(twoV2H > gD2)) return std::nullopt;
  ExactCapture c;
  c.H = H;
  c.a = H * (twoV2H - 2.0 * gD2) / (gD2 * d2);  // = (2H/D^2)(vx^2 H/(g D^2) - 1)
  c.gamma = H * (twoV2H - gD2) / gD2;           // = a D^2 + H
  return c;
}

std::optional<ExactCapture> exactCurvature(const State& s, Point2 base, double g) {
  if (s.vx == 0.0) return std::nullopt;
  const ForwardFrame f = ForwardFrame::of(s, g);
  return exactCurvature(f, f.distance(base.x), base.z);
}

double parabolaOrbitalEnergy(double a, double gamma, double X, double Xd, double g) {
  const double X2 = X * X;
  const double h = gamma - a * X2;
  return 0.5 * Xd * Xd * h * h + g * X2 * (0.25 * a * X2 - 0.5 * gamma);
}

SegmentCaptures exactCapturesOnSegment(const ForwardFrame& f, double a, Point2 p1, Point2 p2) {
  SegmentCaptures out;
  const double v2 = f.speed * f.speed;
  const double disc_a = 1.0 + 2.0 * v2 * a / f.g;
  if (!(disc_a >= 0.0) || p1.x == p2.x) return out;
  const double kappa = f.g * (1.0 + std::sqrt(disc_a)) / (2.0 * v2);
  // Segment in the forward frame: zb(D) = z1 + s (D - d1).
  double d1 = f.distance(p1.x);
  double d2 = f.distance(p2.x);
  double z1 = p1.z;
  double z2 = p2.z;
  if (d1 > d2) {
    std::swap(d1, d2);
    std::swap(z1, z2);
  }
  if (!(d2 > 0.0)) return out;
  const double s = (z2 - z1) / (d2 - d1);
  // H(D) = H0 + c D with H0 = z0 - z1 + s d1 and c = b - s; solve kappa D^2 - c D - H0 = 0.
  const double H0 = f.z0 - z1 + s * d1;
  const double c = f.b - s;
  const double disc = c * c + 4.0 * kappa * H0;
  if (!(disc >= 0.0)) return out;
  // Numerically stable roots: q = (c + sign(c) sqrt(disc)) / 2, roots q / kappa and -H0 / q.
  const double sq = std::sqrt(disc);
  const double q = 0.5 * (c + (c >= 0.0 ? sq : -sq));
  std::array<double, 2> r{};
  int n = 0;
  if (q != 0.0) {
    r[n++] = q / kappa;
    r[n++] = -H0 / q;
  } else {
    r[n++] = 0.0;  // c = 0 and H0 = 0: double root at D = 0, never ahead of the CoM
  }
  if (n == 2 && r[0] > r[1]) std::swap(r[0], r[1]);
  for (int i = 0; i < n; ++i) {
    const double d = r[static_cast<std::size_t>(i)];
    if (d > 0.0 && d >= d1 && d <= d2 && (out.count == 0 || out.d[0] != d)) {
      out.d[static_cast<std::size_t>(out.count++)] = d;
    }
  }
  return out;
}

double capturedSpeedSquared(double a, double gamma, double X, double g) {
  const double X2 = X * X;
  const double h = gamma - a * X2;
  return g * X2 * (2.0 * gamma - a * X2) / (2.0 * h * h);
}

}  // namespace footholds::capture
