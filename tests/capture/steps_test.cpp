// N-step capture (capture/steps.h) against Koolen et al.'s closed form (IJRR 2012,
// "Capturability-based analysis and control of legged locomotion, Part 1"): on level ground,
// with the linear pendulum, straight paths, point feet, a step length limit l and a fixed swing
// time dt, a state is N-step capturable exactly when its instantaneous capture point xi lies
// within d_N of the stance foot, d_0 = 0, d_N = (l + d_{N-1}) e^{-w dt}, w = sqrt(g / z0);
// and the per-candidate plans' monotonicity.
#include "capture/steps.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "capture/enumerate.h"
#include "capture/feasibility.h"
#include "capture/terrain_index.h"

namespace footholds::capture {
namespace {

constexpr double g = kDefaultGravity;

CaptureOptions koolenOptions(double l, double dt, int max_steps, Point2 stance) {
  CaptureOptions o;
  o.swing.enabled = true;
  o.swing.model = SwingModel::kLip;
  o.swing.time = dt;
  o.swing.max_step = l;
  o.swing.stance = stance;
  o.max_steps = max_steps;
  return o;
}

TEST(Steps, KoolensNStepCapturabilityOnLevelGround) {
  const TerrainIndex flat(Terrain{{{-50.0, 0.0}, {50.0, 0.0}}});
  int checked = 0;
  for (const double z0 : {0.8, 1.0}) {
    const double w = std::sqrt(g / z0);
    for (const double l : {0.3, 0.45}) {
      for (const double dt : {0.25, 0.4}) {
        double d[4] = {0.0, 0.0, 0.0, 0.0};
        for (int n = 1; n <= 3; ++n) d[n] = (l + d[n - 1]) * std::exp(-w * dt);
        // Stance feet behind, under and ahead of the CoM; pushes along +x and -x.
        for (const double offset : {-0.1, 0.0, 0.07}) {
          for (const double sigma : {1.0, -1.0}) {
            const double x0 = 0.3;
            const Point2 stance{x0 - sigma * offset, 0.0};
            for (int n = 1; n <= 3; ++n) {
              // xi - s = sigma d_N (1 -+ eps): the state's speed for that capture point.
              for (const double eps : {1e-9, 1e-7, 1e-4}) {
                for (const double side : {-1.0, 1.0}) {
                  const double dist = d[n] * (1.0 + side * eps);
                  const double xi = stance.x + sigma * dist;
                  const State s{x0, z0, (xi - x0) * w, 0.0};
                  const CaptureOptions o = koolenOptions(l, dt, 3, stance);
                  const int got = leastSteps(flat, s, o, true);
                  // Inside d_N (and outside d_{N-1}): N steps. Outside d_N: N + 1, none past 3.
                  const int want = side < 0 ? n : (n < 3 ? n + 1 : 0);
                  EXPECT_EQ(got, want)
                      << "z0 " << z0 << " l " << l << " dt " << dt << " offset " << offset
                      << " sigma " << sigma << " N " << n << " eps " << side * eps;
                  // A smaller max_steps finds the same plans up to it, none beyond.
                  for (int m = 1; m < 3; ++m) {
                    const int capped = leastSteps(flat, s, koolenOptions(l, dt, m, stance), true);
                    EXPECT_EQ(capped, want != 0 && want <= m ? want : 0);
                  }
                  ++checked;
                }
              }
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 2 * 2 * 2 * 3 * 2 * 3 * 3 * 2);
}

// A push that every step of the grid fails to capture on level ground (a step length limit):
// the candidates' plans, and monotone in max_steps.
TEST(Steps, CandidatePlansAreMonotoneAndLeaveOneStepResultsAlone) {
  const TerrainIndex flat(Terrain{{{-5.0, 0.0}, {20.0, 0.0}}});
  int by_steps[4] = {0, 0, 0, 0};
  for (const SwingModel model : {SwingModel::kLip, SwingModel::kPendulum}) {
    for (const double v : {0.6, 1.2, 1.8, 2.4}) {
      const State s{0.0, 1.0, v, 0.0};
      std::vector<std::vector<Candidate>> byMax;
      for (int m = 1; m <= 3; ++m) {
        CaptureOptions o;
        o.swing.enabled = true;
        o.swing.model = model;
        o.swing.time = 0.3;
        o.swing.max_step = 0.5;
        o.resolution = 0.05;
        o.limits.leg_length = Range{0.0, 1.4};
        o.limits.com_height = Range{0.8, 1.2};
        o.max_steps = m;
        std::vector<Candidate> c;
        enumerateCandidates(flat, s, o, c);
        if (m > 1) planSteps(flat, s, o, c);
        byMax.push_back(c);
      }
      for (int m = 1; m < 3; ++m) {
        ASSERT_EQ(byMax[m].size(), byMax[0].size());
        for (std::size_t i = 0; i < byMax[0].size(); ++i) {
          const Candidate& one = byMax[0][i];
          const Candidate& c = byMax[static_cast<std::size_t>(m)][i];
          // One-step results unchanged.
          EXPECT_EQ(c.x, one.x);
          EXPECT_EQ(c.violations, one.violations);
          EXPECT_EQ(c.a, one.a);
          EXPECT_EQ(c.steps == 1, one.feasible());
          // Capturable in N steps: capturable in N + 1 (with more allowed, never more steps).
          const Candidate& before = byMax[static_cast<std::size_t>(m - 1)][i];
          if (m >= 2 && before.steps > 0) {
            EXPECT_GT(c.steps, 0);
            EXPECT_LE(c.steps, before.steps);
          }
          EXPECT_LE(c.steps, m + 1);
          if (m == 2) ++by_steps[c.steps];
          if (c.steps >= 2) {
            // The plan's next foothold lies within reach of this one, ahead of it.
            EXPECT_LE(std::fabs(c.next[0].x - c.x), 0.5 + 1e-12);
            EXPECT_GT(c.next[0].x, c.x);
            EXPECT_LE(c.second_lo, c.next[0].x);
            EXPECT_GE(c.second_hi, c.next[0].x);
          }
        }
      }
    }
  }
  // The pushes need one, two and three steps, and some none.
  for (int n = 0; n < 4; ++n) EXPECT_GT(by_steps[n], 0) << n << " steps";
}

// The fall about a stance foot, integrated here on its own (RK4 of L theta'' = g sin theta at
// a small step, the velocity along the leg dropped at the start): the CoM's state after t.
State fallRk4(const State& s, Point2 foot, double t) {
  const double dx = s.x - foot.x, dz = s.z - foot.z, L = std::hypot(dx, dz);
  double th = std::atan2(dx, dz);
  double om = (s.vx * std::cos(th) - s.vz * std::sin(th)) / L;
  const int n = 20000;
  const double h = t / n;
  auto acc = [&](double a) { return g / L * std::sin(a); };
  for (int i = 0; i < n; ++i) {
    const double k1t = om, k1o = acc(th);
    const double k2t = om + 0.5 * h * k1o, k2o = acc(th + 0.5 * h * k1t);
    const double k3t = om + 0.5 * h * k2o, k3o = acc(th + 0.5 * h * k2t);
    const double k4t = om + h * k3o, k4o = acc(th + h * k3t);
    th += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
    om += h / 6 * (k1o + 2 * k2o + 2 * k3o + k4o);
    // The stance leg never pulls: g cos theta - L theta'^2 >= 0.
    EXPECT_GE(g * std::cos(th) - L * om * om, 0.0);
  }
  return {foot.x + L * std::sin(th), foot.z + L * std::cos(th), L * std::cos(th) * om,
          -L * std::sin(th) * om};
}

TEST(Steps, TwoStepsUpStairsCheckedByIntegratingTheWholeMotion) {
  // Level ground, then stairs of 0.15 m rise and 0.3 m run from x = 0.45 (risers vertical).
  Polyline stairs{{-1.0, 0.0}, {0.45, 0.0}};
  for (int i = 1; i <= 5; ++i) {
    stairs.push_back({0.45 + 0.3 * (i - 1), 0.15 * i});
    stairs.push_back({0.45 + 0.3 * i, 0.15 * i});
  }
  const TerrainIndex t(Terrain{stairs});
  CaptureOptions o;
  o.swing.enabled = true;
  o.swing.model = SwingModel::kPendulum;
  o.swing.time = 0.3;
  o.swing.max_step = 0.8;
  o.limits = defaultRobotLimits();
  o.max_steps = 2;
  // The slowest push beyond the speeds one step stops (0.9 m/s is) that no one step can stop
  // but two can.
  std::vector<Candidate> c;
  State s{};
  double v = 0.0;
  for (v = 0.9; v < 4.0; v += 0.05) {
    s = {0.0, 0.95, v, 0.0};
    enumerateCandidates(t, s, o, c);
    planSteps(t, s, o, c);
    bool one = false, two = false;
    for (const Candidate& k : c) one = one || k.steps == 1, two = two || k.steps == 2;
    if (!one && two) break;
  }
  ASSERT_LT(v, 4.0) << "no push needs exactly two steps";
  int checked = 0;
  for (const Candidate& first : c) {
    if (first.steps != 2) continue;
    EXPECT_FALSE(first.feasible());
    const Point2 foot1{first.x, first.z}, foot2 = first.next[0];
    EXPECT_LE(std::fabs(foot1.x - 0.0), 0.8 + 1e-12);
    EXPECT_LE(std::fabs(foot2.x - foot1.x), 0.8 + 1e-12);
    // 1. The fall about the stance foot (under the CoM) to the first touchdown.
    const State td1 = fallRk4(s, {0.0, 0.0}, 0.3);
    EXPECT_NEAR(td1.x, first.touchdown.x, 1e-9);
    EXPECT_NEAR(td1.z, first.touchdown.z, 1e-9);
    EXPECT_NEAR(td1.vx, first.touchdown.vx, 1e-9);
    EXPECT_NEAR(td1.vz, first.touchdown.vz, 1e-9);
    // 2. The fall about the first foothold to the second touchdown.
    const State td2 = fallRk4(td1, foot1, 0.3);
    ASSERT_GT(td2.vx, 0.0);
    ASSERT_GT(foot2.x - td2.x, 0.0);
    // 3. The capture on the second foothold: the parabola of paper eq. (15) through the CoM
    // at touchdown whose orbital energy is zero over the foothold (Algorithm 2's closed form),
    // then eq. (3) integrated along it: the CoM comes to rest above the foothold.
    const double D = foot2.x - td2.x, b = td2.vz / td2.vx, H = td2.z + b * D - foot2.z;
    const double a = 2.0 * H / (D * D) * (td2.vx * td2.vx * H / (g * D * D) - 1.0);
    const double gamma = a * D * D + H;  // the CoM's height over the foothold at rest
    EXPECT_GE(gamma, o.limits.com_height->lo);
    EXPECT_LE(gamma, o.limits.com_height->hi);
    auto z = [&](double x) { return (a * (x - td2.x) + b) * (x - td2.x) + td2.z; };
    auto dz = [&](double x) { return 2.0 * a * (x - td2.x) + b; };
    auto xdd = [&](double x, double xd) {
      const double h = (z(x) - foot2.z) - (x - foot2.x) * dz(x);
      return (x - foot2.x) * (g + xd * xd * 2.0 * a) / h;
    };
    double x = td2.x, xd = td2.vx;
    const double step = 1e-5;
    for (int i = 0; i < 300000 && foot2.x - x > 2e-3; ++i) {
      const double k1x = xd, k1v = xdd(x, xd);
      const double k2x = xd + 0.5 * step * k1v, k2v = xdd(x + 0.5 * step * k1x, k2x);
      const double k3x = xd + 0.5 * step * k2v, k3v = xdd(x + 0.5 * step * k2x, k3x);
      const double k4x = xd + step * k3v, k4v = xdd(x + step * k3x, k4x);
      x += step / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      xd += step / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      ASSERT_GT(xd, 0.0) << "the CoM stopped short of the foothold";
    }
    // Near the foothold the speed dies with the distance: at rest above it.
    EXPECT_LT(foot2.x - x, 2.1e-3);
    EXPECT_LT(xd, 0.05);
    // ... at the height gamma over it, within the limits checked above.
    EXPECT_NEAR(z(foot2.x) - foot2.z, gamma, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace footholds::capture
