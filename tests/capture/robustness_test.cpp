// Numerical robustness over 100,000 random problems (4 shards): extreme but finite states,
// tiny and huge segments, vertical and overhanging segments. No output is NaN or Inf, and
// where both methods accept a candidate, shooting agrees with the exact solver within the
// energy its capture tolerance allows.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <map>
#include <random>

#include "capture/enumerate.h"

namespace footholds::capture {
namespace {

constexpr int kShards = 4;
constexpr int kProblemsPerShard = 25000;

/// A log-uniform magnitude in [lo, hi].
double logUniform(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(std::log(lo), std::log(hi));
  return std::exp(u(rng));
}

struct Problem {
  State s;
  Terrain t;
  CaptureOptions opt;
};

Problem randomProblem(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Problem p;
  const double scale = logUniform(rng, 1e-3, 1e3);  // the problem's size [m]
  const double sign = u(rng) < 0.5 ? -1.0 : 1.0;
  p.s = {(u(rng) - 0.5) * 2e3, 0.0, sign * logUniform(rng, 1e-4, 1e3),
         (u(rng) - 0.5) * 2 * logUniform(rng, 1e-4, 1e3)};
  const double ground = (u(rng) - 0.5) * 1e3;
  p.s.z = ground + logUniform(rng, 1e-3, 1e3);
  // Polylines of random segments ahead of and behind the CoM: tiny and huge, risers,
  // overhangs (x going back).
  const int lines = 1 + static_cast<int>(3 * u(rng));
  for (int l = 0; l < lines; ++l) {
    Polyline line{{p.s.x + (u(rng) - 0.5) * 4 * scale, ground + (u(rng) - 0.5) * scale}};
    const int n = 1 + static_cast<int>(8 * u(rng));
    for (int k = 0; k < n; ++k) {
      Point2 q = line.back();
      const double kind = u(rng);
      const double len = logUniform(rng, 1e-6, 1.0) * scale;
      if (kind < 0.2)
        q.z += (u(rng) - 0.5) * 2 * len;  // vertical
      else if (kind < 0.3)
        q.x -= len, q.z += (u(rng) - 0.5) * len;  // overhang
      else
        q.x += len, q.z += (u(rng) - 0.5) * len;
      line.push_back(q);
    }
    p.t.push_back(line);
  }
  // A grid of at most a few hundred points over the terrain.
  double span = 0.0;
  for (const Polyline& l : p.t)
    for (const Point2& q : l) span = std::max(span, std::fabs(q.x - p.s.x));
  p.opt.resolution = std::max(1e-6, span / 200.0);
  p.opt.limits.com_height = Range{0.3 * scale, 2.0 * scale};
  p.opt.limits.leg_length = Range{0.0, 3.0 * scale};
  p.opt.limits.leg_force_g = Range{0.0, 3.0};
  p.opt.limits.friction = 0.8;
  p.opt.limits.max_slope = 30.0;
  p.opt.limits.edge_margin = 0.01 * scale;
  p.opt.limits.clearance = 0.1 * scale;
  return p;
}

bool finite(const Candidate& c) {
  return std::isfinite(c.x) && std::isfinite(c.z) && std::isfinite(c.a) && std::isfinite(c.b) &&
         std::isfinite(c.com_height);
}

class Robustness : public ::testing::TestWithParam<int> {};

TEST_P(Robustness, FiniteOutputsAndMethodsAgree) {
  std::mt19937_64 rng(500 + GetParam());
  std::vector<Candidate> exact, shoot;
  std::size_t candidates = 0, compared = 0, shooting_only = 0;
  for (int i = 0; i < kProblemsPerShard; ++i) {
    Problem p = randomProblem(rng);
    const TerrainIndex index(p.t);
    enumerateCandidates(index, p.s, p.opt, exact);
    candidates += exact.size();
    for (const Candidate& c : exact) ASSERT_TRUE(finite(c)) << "problem " << i;
    for (double a : {0.0, 1.0 / std::max(1e-3, p.s.z)}) {
      const auto cp = firstCapturePoint(index, p.s, a, p.opt);
      if (cp) ASSERT_TRUE(std::isfinite(cp->point.x) && std::isfinite(cp->point.z)) << i;
    }
    // The shooting method on one problem in 250, kept small; it searches a over the
    // com_height limit, so it accepts a subset of the exact candidates.
    if (i % 25 != 0 || exact.empty() || exact.size() > 40) continue;
    p.opt.method = Method::kShooting;
    p.opt.shooting.max_iterations = 60;
    enumerateCandidates(index, p.s, p.opt, shoot);
    std::map<std::pair<long, int>, const Candidate*> ex;
    for (const Candidate& c : exact) ex[{c.k, c.polyline * 1000 + c.segment}] = &c;
    const double g = p.opt.gravity, dp = p.opt.shooting.position_tolerance,
                 dv = p.opt.shooting.velocity_tolerance;
    for (const Candidate& c : shoot) {
      ASSERT_TRUE(finite(c));
      const auto it = ex.find({c.k, c.polyline * 1000 + c.segment});
      if (it == ex.end()) {
        // Shooting's acceptance (paper eq. (13): within dp of the base, slower than dv) can
        // differ from the exact condition only at the scale of its tolerance: footholds
        // within 2 dp of the CoM.
        EXPECT_LT(std::fabs(c.x - p.s.x), 2.0 * dp)
            << "shooting accepted what exact rejects, problem " << i << " vx " << p.s.vx;
        ++shooting_only;
        continue;
      }
      const double D = std::fabs(c.x - p.s.x);
      if (D < 2.0 * dp) {  // inside the tolerance scale: shooting accepts at once
        ++shooting_only;
        continue;
      }
      const double H = c.com_height - c.a * D * D;
      // The touchdown energy of the shot's parabola vs the exact one (zero), against the
      // energy inside the capture box |X| < dp, |Xd| < dv; plus RK4's error on the scale.
      const double e_err = g * D * D * D * D / 4.0 * std::fabs(c.a - it->second->a);
      const double h_box = c.com_height + std::fabs(c.a) * dp * dp;
      const double e_box =
          0.5 * dv * dv * h_box * h_box +
          g * (std::fabs(c.a) * dp * dp * dp * dp / 4 + c.com_height * dp * dp / 2);
      const double e_scale = 0.5 * p.s.vx * p.s.vx * H * H + g * c.com_height * D * D;
      EXPECT_LE(e_err, 1.05 * e_box + 1e-4 * e_scale)
          << "problem " << i << " D " << D << " vx " << p.s.vx << " vz " << p.s.vz << " H " << H
          << " a_shoot " << c.a << " a_exact " << it->second->a << " gamma_s " << c.com_height
          << " gamma_e " << it->second->com_height << " it " << c.iterations
          << std::setprecision(17) << " STATE " << p.s.x << " " << p.s.z << " " << p.s.vx << " "
          << p.s.vz << " BASE " << c.x << " " << c.z << " RANGE " << p.opt.limits.com_height->lo
          << " " << p.opt.limits.com_height->hi;
      ++compared;
    }
  }
  EXPECT_GT(candidates, 10000u);
  EXPECT_GT(compared, 0u);
  std::printf(
      "shard %d: %zu exact candidates, %zu compared with shooting, %zu accepted by "
      "shooting only (within 2 dp)\n",
      GetParam(), candidates, compared, shooting_only);
}

INSTANTIATE_TEST_SUITE_P(Shards, Robustness, ::testing::Range(0, kShards));

}  // namespace
}  // namespace footholds::capture
