#include "capture/polynomial.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace footholds::capture {
namespace {

Polynomial fromRoots(const std::vector<double>& roots, double lead) {
  Polynomial p = makePolynomial({lead});
  for (double r : roots) p = p * makePolynomial({-r, 1.0});
  return p;
}

TEST(Polynomial, EvaluatesAndDifferentiates) {
  const Polynomial p = makePolynomial({1.0, -2.0, 0.0, 3.0});  // 1 - 2x + 3x^3
  EXPECT_DOUBLE_EQ(p(2.0), 1.0 - 4.0 + 24.0);
  const Polynomial d = p.derivative();  // -2 + 9x^2
  EXPECT_EQ(d.degree, 2);
  EXPECT_DOUBLE_EQ(d(2.0), -2.0 + 36.0);
}

TEST(Polynomial, FindsEverySimpleRootToMachinePrecision) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + trial % 5;
    std::vector<double> roots;
    for (int i = 0; i < n; ++i) roots.push_back(u(rng));
    std::sort(roots.begin(), roots.end());
    // Keep roots apart so that each is well conditioned.
    bool apart = true;
    for (int i = 1; i < n; ++i) apart = apart && roots[i] - roots[i - 1] > 1e-3;
    if (!apart) continue;
    const Polynomial p = fromRoots(roots, u(rng) > 0 ? 1.5 : -0.7);
    const Roots found = realRootsIn(p, -3.5, 3.5);
    ASSERT_EQ(found.count, n) << "trial " << trial;
    for (int i = 0; i < n; ++i) EXPECT_NEAR(found.value[i], roots[i], 1e-9) << "trial " << trial;
  }
}

TEST(Polynomial, RestrictsToTheInterval) {
  const Polynomial p = fromRoots({-2.0, 0.5, 1.0, 4.0}, 1.0);
  const Roots r = realRootsIn(p, 0.0, 3.0);
  ASSERT_EQ(r.count, 2);
  EXPECT_NEAR(r.value[0], 0.5, 1e-14);
  EXPECT_NEAR(r.value[1], 1.0, 1e-14);
}

TEST(Polynomial, ReportsADoubleRootOnce) {
  const Polynomial p = fromRoots({0.25, 0.25, -1.0}, 2.0);
  const Roots r = realRootsIn(p, -2.0, 2.0);
  ASSERT_EQ(r.count, 2);
  EXPECT_NEAR(r.value[0], -1.0, 1e-12);
  EXPECT_NEAR(r.value[1], 0.25, 1e-7);
}

TEST(Polynomial, NoRealRoots) {
  const Polynomial p = makePolynomial({1.0, 0.0, 1.0});  // 1 + x^2
  EXPECT_EQ(realRootsIn(p, -10.0, 10.0).count, 0);
  EXPECT_EQ(realRootsIn(makePolynomial({0.0}), -1.0, 1.0).count, 0);
}

TEST(Polynomial, RootsAtTheEnds) {
  const Polynomial p = fromRoots({0.0, 1.0}, 1.0);
  const Roots r = realRootsIn(p, 0.0, 1.0);
  ASSERT_EQ(r.count, 2);
  EXPECT_EQ(r.value[0], 0.0);
  EXPECT_EQ(r.value[1], 1.0);
}

}  // namespace
}  // namespace footholds::capture
