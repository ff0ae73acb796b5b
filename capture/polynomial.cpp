#include "capture/polynomial.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"

namespace footholds::capture {

double quadraticMin(double a, double b, double c, double lo, double hi) {
  auto q = [&](double u) { return (a * u + b) * u + c; };
  double m = std::min(q(lo), q(hi));
  if (a > 0.0) {
    const double uv = -b / (2.0 * a);
    if (uv > lo && uv < hi) m = std::min(m, q(uv));
  }
  return m;
}

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

/// Drops leading coefficients that are exactly zero.
Polynomial trimmed(const Polynomial& p) {
  Polynomial q = p;
  while (q.degree > 0 && q.c[static_cast<std::size_t>(q.degree)] == 0.0) --q.degree;
  return q;
}

void push(Roots& r, double x) {
  if (r.count > 0 && r.value[static_cast<std::size_t>(r.count - 1)] == x) return;
  r.value[static_cast<std::size_t>(r.count++)] = x;
}

/// The root of p in [lo, hi] given a sign change (flo = p(lo) and p(hi) differ in sign) and p
/// monotone there: Newton steps kept inside the shrinking bracket, bisection otherwise,
/// until the step is at rounding level or the bracket is down to adjacent doubles.
double polish(const Polynomial& p, const Polynomial& dp, double lo, double hi, double flo) {
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 300; ++it) {
    const double fx = p(x);
    if (fx == 0.0) return x;
    if ((fx < 0.0) == (flo < 0.0)) {
      lo = x;
    } else {
      hi = x;
    }
    const double d = dp(x);
    double next = (d != 0.0) ? x - fx / d : lo;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next <= lo || next >= hi) break;  // adjacent doubles
    if (std::fabs(next - x) <= kEps * std::fabs(next)) return next;
    x = next;
  }
  return std::fabs(p(lo)) <= std::fabs(p(hi)) ? lo : hi;
}

Roots rootsRecursive(const Polynomial& p, double lo, double hi) {
  Roots out;
  if (p.degree <= 0) return out;
  if (p.degree == 1) {
    const double x = -p.c[0] / p.c[1];
    if (x >= lo && x <= hi) push(out, x);
    return out;
  }
  const Polynomial dp = trimmed(p.derivative());
  const Roots crit = rootsRecursive(dp, lo, hi);
  // Monotone pieces [knots[i], knots[i+1]].
  std::array<double, Polynomial::kMaxDegree + 2> knots{};
  int n = 0;
  knots[static_cast<std::size_t>(n++)] = lo;
  for (int i = 0; i < crit.count; ++i) {
    const double c = crit.value[static_cast<std::size_t>(i)];
    if (c > lo && c < hi) knots[static_cast<std::size_t>(n++)] = c;
  }
  knots[static_cast<std::size_t>(n++)] = hi;

  // Values at the knots. A critical point where |p| is at rounding level is a touching (or
  // crossing) root: snap it to an exact zero so that it is reported once, at the knot.
  std::array<double, Polynomial::kMaxDegree + 2> f{};
  for (int j = 0; j < n; ++j) {
    const double x = knots[static_cast<std::size_t>(j)];
    double v = p(x);
    if (j > 0 && j + 1 < n && std::fabs(v) <= 8.0 * kEps * p.magnitude(x)) v = 0.0;
    f[static_cast<std::size_t>(j)] = v;
  }
  for (int i = 0; i + 1 < n; ++i) {
    const double a = knots[static_cast<std::size_t>(i)];
    const double fa = f[static_cast<std::size_t>(i)];
    const double fb = f[static_cast<std::size_t>(i + 1)];
    if (fa == 0.0) {
      push(out, a);
    } else if (fb != 0.0 && (fa < 0.0) != (fb < 0.0)) {
      push(out, polish(p, dp, a, knots[static_cast<std::size_t>(i + 1)], fa));
    }
  }
  if (f[static_cast<std::size_t>(n - 1)] == 0.0) push(out, hi);
  return out;
}

}  // namespace

Polynomial Polynomial::derivative() const {
  Polynomial d;
  d.degree = degree > 0 ? degree - 1 : 0;
  if (degree == 0) return d;
  for (int i = 1; i <= degree; ++i)
    d.c[static_cast<std::size_t>(i - 1)] = i * c[static_cast<std::size_t>(i)];
  return d;
}

double Polynomial::magnitude(double x) const {
  const double ax = std::fabs(x);
  double v = std::fabs(c[static_cast<std::size_t>(degree)]);
  for (int i = degree - 1; i >= 0; --i) v = v * ax + std::fabs(c[static_cast<std::size_t>(i)]);
  return v;
}

Polynomial makePolynomial(std::initializer_list<double> coefficients) {
  FOOTHOLDS_CHECK(coefficients.size() >= 1 &&
                  coefficients.size() <= static_cast<std::size_t>(Polynomial::kMaxDegree) + 1);
  Polynomial p;
  std::size_t i = 0;
  for (double c : coefficients) p.c[i++] = c;
  p.degree = static_cast<int>(coefficients.size()) - 1;
  return p;
}

Polynomial operator*(const Polynomial& p, const Polynomial& q) {
  FOOTHOLDS_CHECK(p.degree + q.degree <= Polynomial::kMaxDegree);
  Polynomial r;
  r.degree = p.degree + q.degree;
  for (int i = 0; i <= p.degree; ++i)
    for (int j = 0; j <= q.degree; ++j)
      r.c[static_cast<std::size_t>(i + j)] +=
          p.c[static_cast<std::size_t>(i)] * q.c[static_cast<std::size_t>(j)];
  return r;
}

Polynomial operator+(const Polynomial& p, const Polynomial& q) {
  Polynomial r;
  r.degree = std::max(p.degree, q.degree);
  for (int i = 0; i <= r.degree; ++i)
    r.c[static_cast<std::size_t>(i)] =
        p.c[static_cast<std::size_t>(i)] + q.c[static_cast<std::size_t>(i)];
  return r;
}

Roots realRootsIn(const Polynomial& p, double lo, double hi) {
  return rootsRecursive(trimmed(p), lo, hi);
}

}  // namespace footholds::capture
