// Property suite over 10,000 random states and targets (4 shards of 2,500):
// - the closed-form a of Algorithm 2 captures under the test's own integrator, a + eps
//   undershoots and a - eps overshoots;
// - shooting Algorithm 2 agrees with the closed form wherever it converges, within the
//   energy its capture tolerance (paper eq. (13)) allows;
// - mirror symmetry for negative velocity, pointwise and for whole enumerations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "capture/enumerate.h"
#include "capture/exact.h"
#include "capture/shooting.h"
#include "reference_integrator.h"

namespace footholds::capture {
namespace {

using footholds::testing::Fate;
using footholds::testing::referenceFate;
using footholds::testing::ReferenceProblem;

constexpr double g = kDefaultGravity;
constexpr int kShards = 4;
constexpr int kCasesPerShard = 2500;

struct Case {
  State s;
  Point2 base;
  ExactCapture cap;
};

/// Random states and targets with a valid capture of moderate stiffness.
Case randomCase(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (;;) {
    const State s{0.0, 0.5 + u(rng), 0.3 + 2.7 * u(rng), -0.6 + 1.2 * u(rng)};
    const Point2 base{0.05 + 1.15 * u(rng), -0.4 + 0.8 * u(rng)};
    const auto cap = exactCurvature(s, base, g);
    if (!cap || cap->gamma < 0.15 || cap->gamma > 3.0 || std::fabs(cap->a) > 50.0) continue;
    return {s, base, *cap};
  }
}

class CaptureProperty : public ::testing::TestWithParam<int> {};

TEST_P(CaptureProperty, ClosedFormCapturesAndPerturbationsMiss) {
  std::mt19937_64 rng(1000 + GetParam());
  for (int i = 0; i < kCasesPerShard; ++i) {
    const Case c = randomCase(rng);
    const double D = c.base.x - c.s.x;
    ReferenceProblem p{g, c.s.z, c.s.vx, c.s.vz / c.s.vx, c.cap.a, c.base.x, c.base.z};
    const double omega = std::sqrt(g / c.cap.gamma);
    const double pos_tol = 1e-3 * D;
    const double vel_tol = 1e-3 * omega * D;
    ASSERT_EQ(referenceFate(p, pos_tol, vel_tol), Fate::kCaptured)
        << "case " << i << ": a " << c.cap.a << " D " << D << " gamma " << c.cap.gamma;
    const double eps = 1e-4 * (std::fabs(c.cap.a) + c.cap.H / (D * D));
    p.a = c.cap.a + eps;
    ASSERT_EQ(referenceFate(p, 0.0, 0.0), Fate::kUndershoot) << "case " << i;
    p.a = c.cap.a - eps;
    ASSERT_EQ(referenceFate(p, 0.0, 0.0), Fate::kOvershoot) << "case " << i;
  }
}

TEST_P(CaptureProperty, ShootingAlgorithm2AgreesWhereItConverges) {
  std::mt19937_64 rng(1000 + GetParam());
  const ShootingOptions opt;  // the documented defaults
  int converged = 0;
  double worst = 0.0;
  for (int i = 0; i < kCasesPerShard; ++i) {
    const Case c = randomCase(rng);
    const ShootingResult r = shootingCurvature(c.s, c.base, g, opt);
    if (!r.found) continue;
    ++converged;
    const double D = c.base.x - c.s.x;
    // E at touchdown is linear in a with slope -g D^4 / 4 and zero for the closed form, and
    // it is conserved; shooting stops inside |X| < dp, |Xd| < dv, where |E| is at most:
    const double dp = opt.position_tolerance;
    const double dv = opt.velocity_tolerance;
    const double gamma_s = r.value * D * D + c.cap.H;
    const double h_box = gamma_s + std::fabs(r.value) * dp * dp;
    const double e_box =
        0.5 * dv * dv * h_box * h_box +
        g * (std::fabs(r.value) * dp * dp * dp * dp / 4.0 + std::fabs(gamma_s) * dp * dp / 2.0);
    const double e_err = g * D * D * D * D / 4.0 * std::fabs(r.value - c.cap.a);
    const double e_scale = 0.5 * c.s.vx * c.s.vx * c.cap.H * c.cap.H;
    EXPECT_LE(e_err, 1.05 * e_box + 1e-9 * e_scale) << "case " << i;
    worst = std::max(worst, e_err / (e_box + 1e-300));
    EXPECT_LE(r.iterations, opt.max_iterations);
  }
  std::printf("shard %d: shooting converged on %d of %d; worst |dE| / E_box = %.3f\n", GetParam(),
              converged, kCasesPerShard, worst);
  EXPECT_GE(converged, kCasesPerShard * 9 / 10);  // the test must exercise the comparison
}

TEST_P(CaptureProperty, MirrorSymmetryForNegativeVelocity) {
  std::mt19937_64 rng(1000 + GetParam());
  const ShootingOptions opt;
  for (int i = 0; i < kCasesPerShard; ++i) {
    const Case c = randomCase(rng);
    // x -> 2 x0 - x with x0 = 0 (exact in floating point); vx flips, vz stays.
    const State m{c.s.x, c.s.z, -c.s.vx, c.s.vz};
    const auto cm = exactCurvature(m, {-c.base.x, c.base.z}, g);
    ASSERT_TRUE(cm);
    EXPECT_EQ(cm->a, c.cap.a);
    EXPECT_EQ(cm->gamma, c.cap.gamma);
    if (i % 10 == 0) {  // shooting is slower: a tenth of the cases
      const ShootingResult f = shootingCurvature(c.s, c.base, g, opt);
      const ShootingResult b = shootingCurvature(m, {-c.base.x, c.base.z}, g, opt);
      EXPECT_EQ(f.found, b.found);
      EXPECT_EQ(f.value, b.value);
      EXPECT_EQ(f.iterations, b.iterations);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shards, CaptureProperty, ::testing::Range(0, kShards));

/// A random terrain: polylines of random steps, slopes and risers around x0 = 0.
Terrain randomTerrain(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Terrain t;
  double x = -1.5;
  while (x < 1.5) {
    Polyline line{{x, -0.3 + 0.6 * u(rng)}};
    const int n = 1 + static_cast<int>(6 * u(rng));
    for (int k = 0; k < n; ++k) {
      if (u(rng) < 0.3) line.push_back({x, line.back().z + (-0.2 + 0.4 * u(rng))});  // riser
      x += 0.03 + 0.3 * u(rng);
      line.push_back({x, line.back().z + (-0.1 + 0.2 * u(rng))});
    }
    t.push_back(line);
    x += 0.1 * u(rng);  // a gap
  }
  return t;
}

Terrain mirrored(const Terrain& t) {
  Terrain m = t;
  for (Polyline& line : m)
    for (Point2& p : line) p.x = -p.x;
  return m;
}

TEST(EnumerationMirror, NegativeVelocityGivesTheMirrorImage) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  CaptureOptions opt;
  opt.limits.com_height = Range{0.5, 1.2};
  opt.limits.leg_length = Range{0.3, 1.3};
  opt.limits.leg_force_g = Range{0.0, 2.5};
  opt.limits.friction = 0.7;
  opt.limits.max_slope = 25.0;
  opt.limits.edge_margin = 0.02;
  opt.limits.clearance = 0.4;
  std::vector<Candidate> fwd, back;
  std::size_t total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Terrain t = randomTerrain(rng);
    const State s{0.0, 0.7 + 0.6 * u(rng), 0.5 + 2.0 * u(rng), -0.4 + 0.8 * u(rng)};
    const State m{0.0, s.z, -s.vx, s.vz};
    enumerateCandidates(TerrainIndex(t), s, opt, fwd);
    enumerateCandidates(TerrainIndex(mirrored(t)), m, opt, back);
    ASSERT_EQ(fwd.size(), back.size()) << "trial " << trial;
    for (std::size_t i = 0; i < fwd.size(); ++i) {
      const Candidate& f = fwd[i];
      const Candidate& b = back[i];
      EXPECT_EQ(f.k, b.k);
      EXPECT_EQ(f.polyline, b.polyline);
      EXPECT_EQ(f.segment, b.segment);
      EXPECT_EQ(b.x, -f.x);
      EXPECT_NEAR(b.z, f.z, 1e-15);
      EXPECT_NEAR(b.a, f.a, 1e-12 * (1.0 + std::fabs(f.a)));
      EXPECT_EQ(b.b, -f.b);
      EXPECT_EQ(b.violations, f.violations) << "trial " << trial << " k " << f.k;
    }
    total += fwd.size();
  }
  EXPECT_GT(total, 1000u);
}

}  // namespace
}  // namespace footholds::capture
