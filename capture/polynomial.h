// Real roots of small polynomials on an interval, to machine precision, without allocation.
//
// Used by the exact solver (the capture conditions on a segment are polynomials in the
// forward distance D) and by the feasibility checks (extrema of the leg force along a path).
#pragma once

#include <array>
#include <cstddef>
#include <initializer_list>

namespace footholds::capture {

/// A polynomial c[0] + c[1] x + ... + c[degree] x^degree of degree <= kMaxPolyDegree.
struct Polynomial {
  static constexpr int kMaxDegree = 8;
  std::array<double, kMaxDegree + 1> c{};
  int degree = 0;

  [[nodiscard]] double operator()(double x) const {
    double v = c[static_cast<std::size_t>(degree)];
    for (int i = degree - 1; i >= 0; --i) v = v * x + c[static_cast<std::size_t>(i)];
    return v;
  }
  [[nodiscard]] Polynomial derivative() const;
  /// Sum of |c_i| |x|^i: the scale against which a value at x is "zero" in floating point.
  [[nodiscard]] double magnitude(double x) const;
};

/// The least value of a u^2 + b u + c over [lo, hi].
double quadraticMin(double a, double b, double c, double lo, double hi);

/// A polynomial from its coefficients, lowest degree first.
Polynomial makePolynomial(std::initializer_list<double> coefficients);
Polynomial operator*(const Polynomial& p, const Polynomial& q);  ///< degrees must sum <= max
Polynomial operator+(const Polynomial& p, const Polynomial& q);

/// Roots found on an interval, ascending. A polynomial of degree n has at most n roots.
struct Roots {
  std::array<double, Polynomial::kMaxDegree> value{};
  int count = 0;
};

/// All real roots of p in [lo, hi], ascending, each to machine precision. Roots are isolated
/// between the roots of p' (recursively), then polished by safeguarded Newton-bisection;
/// a double root (a touching zero) is reported once. A zero polynomial has no isolated
/// roots and yields none. Requires lo <= hi, both finite.
Roots realRootsIn(const Polynomial& p, double lo, double hi);

}  // namespace footholds::capture
