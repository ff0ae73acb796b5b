#include "capture/feasibility.h"

#include <algorithm>
#include <cmath>

#include "capture/polynomial.h"
#include "common/error.h"

namespace footholds::capture {
namespace {

constexpr const char* kViolationNames[kViolationCount] = {
    "com_height", "leg_length",   "leg_force",       "friction",        "slope",      "edge",
    "clearance",  "stance_force", "stance_friction", "swing_clearance", "step_length"};

std::string show(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void validateRange(const std::optional<Range>& r, const std::string& prefix, const char* key,
                   bool nonnegative) {
  if (!r) return;
  const auto name = [&] { return prefix + key; };
  FOOTHOLDS_REQUIRE(!std::isnan(r->lo) && !std::isnan(r->hi), name() + " must not be NaN");
  FOOTHOLDS_REQUIRE(r->lo <= r->hi, name() + " has min " + show(r->lo) + " > max " + show(r->hi));
  FOOTHOLDS_REQUIRE(!nonnegative || r->lo >= 0.0 || r->lo == -kInf,
                    name() + " must not be negative (min " + show(r->lo) + ")");
}

void validateScalar(const std::optional<double>& v, const std::string& prefix, const char* key,
                    double lo, double hi) {
  if (!v) return;
  FOOTHOLDS_REQUIRE(
      std::isfinite(*v) && *v >= lo && *v <= hi,
      prefix + key + " must be in [" + show(lo) + ", " + show(hi) + "] (got " + show(*v) + ")");
}

/// [min, max] of the quadratic f over [lo, hi].
Range quadraticRange(double a, double b, double c, double lo, double hi) {
  auto f = [&](double x) { return (a * x + b) * x + c; };
  double mn = std::min(f(lo), f(hi));
  double mx = std::max(f(lo), f(hi));
  if (a != 0.0) {
    const double xv = -b / (2.0 * a);
    if (xv > lo && xv < hi) {
      mn = std::min(mn, f(xv));
      mx = std::max(mx, f(xv));
    }
  }
  return {mn, mx};
}

}  // namespace

const char* violationName(int i) {
  FOOTHOLDS_CHECK(i >= 0 && i < kViolationCount);
  return kViolationNames[i];
}

void Limits::validate(const std::string& prefix) const {
  validateRange(com_height, prefix, "com_height", false);
  validateRange(leg_length, prefix, "leg_length", true);
  validateRange(leg_force_g, prefix, "leg_force_g", false);
  validateScalar(friction, prefix, "friction", 0.0, 1e9);
  validateScalar(max_slope, prefix, "max_slope", 0.0, 90.0);
  validateScalar(edge_margin, prefix, "edge_margin", 0.0, 1e9);
  validateScalar(clearance, prefix, "clearance", 0.0, 1e9);
}

Limits defaultRobotLimits() {
  Limits l;
  l.com_height = Range{0.6, 1.1};
  l.leg_length = Range{0.3, 1.3};
  l.leg_force_g = Range{0.0, 3.0};
  l.friction = 0.8;
  l.max_slope = 30.0;
  l.edge_margin = 0.03;
  l.clearance = 0.3;
  return l;
}

double legForceG(const CapturedMotion& m, double X) {
  const double f = m.f(X);
  const double h = m.h(X);
  return std::sqrt(X * X + f * f) * m.gamma * m.gamma / (h * h * h);
}

Range legForceRange(const CapturedMotion& m) {
  // d/dX [(X^2 + f^2) / h^6] = 0  <=>  Q(X) = (X + f f') h + 6 a X (X^2 + f^2) = 0.
  const Polynomial f = makePolynomial({m.gamma, m.beta, m.a});
  const Polynomial df = makePolynomial({m.beta, 2.0 * m.a});
  const Polynomial x = makePolynomial({0.0, 1.0});
  const Polynomial h = makePolynomial({m.gamma, 0.0, -m.a});
  const Polynomial r2 = x * x + f * f;
  const Polynomial q = (x + f * df) * h + makePolynomial({0.0, 6.0 * m.a}) * r2;
  double lo = std::min(legForceG(m, -m.D), legForceG(m, 0.0));
  double hi = std::max(legForceG(m, -m.D), legForceG(m, 0.0));
  const Roots roots = realRootsIn(q, -m.D, 0.0);
  for (int i = 0; i < roots.count; ++i) {
    const double v = legForceG(m, roots.value[static_cast<std::size_t>(i)]);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

bool legForceWithin(const CapturedMotion& m, const Range& limit) {
  // The extremes include the end values: outside the limit there means a violation.
  const double f_start = legForceG(m, -m.D);
  const double f_rest = 1.0;  // legForceG(m, 0): the leg holds the weight at rest
  if (!limit.contains(f_start) || !limit.contains(f_rest)) return false;
  // A cheap enclosure next. h = gamma - a X^2 is monotone in X^2: its extremes are
  // H (X = -D) and gamma (X = 0).
  const double hD = m.h(-m.D);
  const double h_min = std::min(hD, m.gamma);
  const double h_max = std::max(hD, m.gamma);
  const Range fr = quadraticRange(m.a, m.beta, m.gamma, -m.D, 0.0);
  const double f_abs_max = std::max(std::fabs(fr.lo), std::fabs(fr.hi));
  const double f_abs_min =
      (fr.lo <= 0.0 && fr.hi >= 0.0) ? 0.0 : std::min(std::fabs(fr.lo), std::fabs(fr.hi));
  const double g2 = m.gamma * m.gamma;
  const double upper = std::sqrt(m.D * m.D + f_abs_max * f_abs_max) * g2 / (h_min * h_min * h_min);
  const double lower = f_abs_min * g2 / (h_max * h_max * h_max);
  if (upper <= limit.hi && lower >= limit.lo) return true;
  // Inconclusive: the exact extremes (interior critical points of the quintic).
  const Range exact = legForceRange(m);
  return exact.lo >= limit.lo && exact.hi <= limit.hi;
}

double frictionRatio(const CapturedMotion& m, double s) {
  // Leg force along (X, f(X)); segment tangent (1, s), normal (-s, 1) (unnormalised).
  // normal(X) = f - s X = a X^2 + (beta - s) X + gamma must stay > 0.
  const Range normal = quadraticRange(m.a, m.beta - s, m.gamma, -m.D, 0.0);
  if (!(normal.lo > 0.0)) return kInf;
  const double X = -m.D;
  const double f = m.f(X);
  const double start = (X + s * f) / (f - s * X);
  return std::max(std::fabs(start), std::fabs(s));  // at rest the ratio is s itself
}

}  // namespace footholds::capture
