// The swing (capture/swing.h): the fall about the stance foot against closed forms and an
// independent integrator, the stance leg's checks where they change, and each candidate's
// capture from its own touchdown state.
#include "capture/swing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "capture/enumerate.h"
#include "capture/exact.h"
#include "capture/terrain_index.h"
#include "common/error.h"

namespace footholds::capture {
namespace {

constexpr double g = kDefaultGravity;

CaptureOptions withSwing(SwingModel model, std::optional<double> time,
                         std::optional<double> max_speed = std::nullopt) {
  CaptureOptions o;
  o.swing.enabled = true;
  o.swing.model = model;
  o.swing.time = time;
  o.swing.max_speed = max_speed;
  return o;
}

TEST(Swing, LipStraightPathCapturePointGrowsAsTheInstantaneousCapturePoint) {
  // Flat ground: the straight path's capture point from the touchdown state is the LIP's
  // xi(T) = xs + (xi0 - xs) e^{w T}, xi0 = x0 + vx0 / w, for every T, stance and state.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const TerrainIndex flat(Terrain{{{-50.0, 0.0}, {50.0, 0.0}}});
  CaptureOptions plain;
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    const State s{u(rng) - 0.5, 0.6 + u(rng), 0.2 + 1.5 * u(rng), 0.0};
    const Point2 stance{s.x - 0.3 + 0.6 * u(rng), 0.0};
    const double T = 0.6 * u(rng);
    const Fall fall(s, stance, SwingModel::kLip, g, T);
    const State td = fall.at(T);
    const auto cap = firstCapturePoint(flat, td, 0.0, plain);
    ASSERT_TRUE(cap);
    const double w = std::sqrt(g / s.z);
    const double xi = stance.x + (s.x + s.vx / w - stance.x) * std::exp(w * T);
    EXPECT_NEAR(cap->point.x, xi, 1e-12 * std::max(1.0, std::fabs(xi))) << i;
    // The LIP's orbital energy is constant along the fall.
    EXPECT_NEAR(fall.energy(T), fall.energy(0.0), 1e-12 * (1.0 + std::fabs(fall.energy(0.0))));
    ++n;
  }
  EXPECT_EQ(n, 200);
}

TEST(Swing, ZeroTimeReproducesTheInstantaneousCandidatesBitForBit) {
  const TerrainIndex terrain(Terrain{{{-1.0, 0.0}, {0.5, 0.0}, {1.0, 0.1}, {1.0, 0.4}, {3.0, 0.4}},
                                     {{3.2, 0.0}, {5.0, 0.0}}});
  for (const State& s : {State{0.0, 1.0, 1.2, 0.0}, State{0.1, 0.9, 2.5, 0.0}}) {
    CaptureOptions plain;
    plain.limits = defaultRobotLimits();
    CaptureOptions lip = withSwing(SwingModel::kLip, 0.0);
    lip.limits = plain.limits;
    std::vector<Candidate> a, b;
    enumerateCandidates(terrain, s, plain, a);
    enumerateCandidates(terrain, s, lip, b);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_FALSE(a.empty());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].x, b[i].x);
      EXPECT_EQ(a[i].z, b[i].z);
      EXPECT_EQ(a[i].a, b[i].a);
      EXPECT_EQ(a[i].b, b[i].b);
      EXPECT_EQ(a[i].com_height, b[i].com_height);
      // The same checks; the swing adds its own (the swing foot's way over the riser).
      EXPECT_EQ(a[i].violations, b[i].violations & ~kSwingClearance) << a[i].x;
      EXPECT_EQ(b[i].violations & (kStanceForce | kStanceFriction), 0u);
      EXPECT_EQ(b[i].swing_time, 0.0);
    }
  }
}

/// An independent integration of the pendulum: the CoM in Cartesian coordinates under
/// gravity and the rigid leg's force (g cos theta - v^2 / L per unit mass along the leg).
State cartesianFall(State s, Point2 stance, double T, double dt) {
  auto acc = [&](const State& q, double& ax, double& az) {
    const double rx = q.x - stance.x, rz = q.z - stance.z, L = std::hypot(rx, rz);
    const double f = g * rz / L - (q.vx * q.vx + q.vz * q.vz) / L;
    ax = f * rx / L, az = f * rz / L - g;
  };
  // The rigid leg keeps only the tangential velocity.
  const double rx = s.x - stance.x, rz = s.z - stance.z, L = std::hypot(rx, rz);
  const double radial = (s.vx * rx + s.vz * rz) / L;
  s.vx -= radial * rx / L, s.vz -= radial * rz / L;
  const int n = static_cast<int>(std::ceil(T / dt));
  const double h = T / n;
  for (int i = 0; i < n; ++i) {
    double a1x, a1z, a2x, a2z, a3x, a3z, a4x, a4z;
    acc(s, a1x, a1z);
    const State s2{s.x + 0.5 * h * s.vx, s.z + 0.5 * h * s.vz, s.vx + 0.5 * h * a1x,
                   s.vz + 0.5 * h * a1z};
    acc(s2, a2x, a2z);
    const State s3{s.x + 0.5 * h * s2.vx, s.z + 0.5 * h * s2.vz, s.vx + 0.5 * h * a2x,
                   s.vz + 0.5 * h * a2z};
    acc(s3, a3x, a3z);
    const State s4{s.x + h * s3.vx, s.z + h * s3.vz, s.vx + h * a3x, s.vz + h * a3z};
    acc(s4, a4x, a4z);
    s = {s.x + h / 6 * (s.vx + 2 * s2.vx + 2 * s3.vx + s4.vx),
         s.z + h / 6 * (s.vz + 2 * s2.vz + 2 * s3.vz + s4.vz),
         s.vx + h / 6 * (a1x + 2 * a2x + 2 * a3x + a4x),
         s.vz + h / 6 * (a1z + 2 * a2z + 2 * a3z + a4z)};
  }
  return s;
}

TEST(Swing, PendulumKeepsItsEnergyAndMatchesAnIndependentIntegrator) {
  const Point2 stance{0.05, 0.1};
  for (const State& s :
       {State{0.1, 1.05, 1.0, 0.0}, State{-0.1, 0.95, 1.6, -0.2}, State{0.3, 0.9, 0.4, 0.3}}) {
    const Fall fall(s, stance, SwingModel::kPendulum, g, 0.6);
    const double e0 = fall.energy(0.0);
    for (double t = 0.0; t <= 0.6; t += 0.0137)
      EXPECT_NEAR(fall.energy(t), e0, 1e-10 * std::fabs(e0)) << t;
    for (double T : {0.05, 0.25, 0.4, 0.6}) {
      const State a = fall.at(T), b = cartesianFall(s, stance, T, 2e-5);
      EXPECT_NEAR(a.x, b.x, 1e-9) << T;
      EXPECT_NEAR(a.z, b.z, 1e-9) << T;
      EXPECT_NEAR(a.vx, b.vx, 1e-9) << T;
      EXPECT_NEAR(a.vz, b.vz, 1e-9) << T;
    }
    // What the rigid leg drops: the velocity along it at the push.
    const double rx = s.x - stance.x, rz = s.z - stance.z;
    EXPECT_NEAR(fall.droppedVelocity(), (s.vx * rx + s.vz * rz) / std::hypot(rx, rz), 1e-15);
  }
}

TEST(Swing, AStanceLegThatWouldPullFailsWhereItsForceChangesSign) {
  // Fast over a short leg: g cos theta - L theta'^2 turns negative during the fall.
  const State s{0.0, 0.8, 2.6, 0.0};
  const Point2 stance{0.0, 0.0};
  const Fall probe(s, stance, SwingModel::kPendulum, g, 1.0);
  const double t_lost = probe.forceLostAt();
  ASSERT_TRUE(std::isfinite(t_lost));
  EXPECT_GT(t_lost, 0.0);
  EXPECT_GE(probe.legForce(t_lost - 1e-9), 0.0);
  EXPECT_LT(probe.legForce(t_lost + 1e-9), 0.0);
  // The law makes farther steps later: those that land after the sign change fail, the
  // others do not.
  const TerrainIndex flat(Terrain{{{-1.0, 0.0}, {4.0, 0.0}}});
  CaptureOptions opt = withSwing(SwingModel::kPendulum, std::nullopt, 3.0);
  opt.swing.stance = stance;
  std::vector<Candidate> out;
  enumerateCandidates(flat, s, opt, out);
  int before = 0, after = 0;
  for (const Candidate& c : out) {
    const bool fails = (c.violations & kStanceForce) != 0;
    EXPECT_EQ(fails, c.swing_time > t_lost) << c.x << " T " << c.swing_time;
    (fails ? after : before) += 1;
  }
  EXPECT_GT(before, 0);
  EXPECT_GT(after, 0);
}

TEST(Swing, EachCandidateStartsFromItsOwnTouchdown) {
  const TerrainIndex terrain(
      Terrain{{{-1.0, 0.0}, {0.6, 0.0}, {0.6, 0.15}, {0.9, 0.15}, {0.9, 0.3}, {3.0, 0.3}}});
  for (SwingModel model : {SwingModel::kPendulum, SwingModel::kLip}) {
    const State s{0.0, 1.0, 1.5, 0.0};
    CaptureOptions opt = withSwing(model, std::nullopt, 4.0);
    opt.swing.min_time = 0.15;
    std::vector<Candidate> out;
    enumerateCandidates(terrain, s, opt, out);
    ASSERT_GT(out.size(), 20u);
    const auto rs = resolveSwing(terrain, s, opt);
    ASSERT_TRUE(rs);
    EXPECT_DOUBLE_EQ(rs->stance.z, 0.0);  // the terrain below the CoM
    double t_prev = -1.0;
    for (const Candidate& c : out) {
      const double T = 0.15 + std::fabs(c.x - rs->start.x) / 4.0;
      EXPECT_DOUBLE_EQ(c.swing_time, T);
      EXPECT_GE(c.swing_time, t_prev);  // farther, later
      t_prev = c.swing_time;
      // A fall of its own, from the push, to its own time.
      const Fall own(s, rs->stance, model, g, T);
      const State td = own.at(T);
      EXPECT_NEAR(c.touchdown.x, td.x, 1e-12);
      EXPECT_NEAR(c.touchdown.vx, td.vx, 1e-12);
      const ForwardFrame f = ForwardFrame::of(td, g);
      const auto cap = exactCurvature(f, f.distance(c.x), c.z);
      ASSERT_TRUE(cap);
      EXPECT_NEAR(c.a, cap->a, 1e-9 * std::max(1.0, std::fabs(cap->a)));
      EXPECT_NEAR(c.com_height, cap->gamma, 1e-12);
      EXPECT_GT(f.distance(c.x), 0.0);  // ahead of the CoM when the foot lands
    }
  }
}

// Every grid point where a capture exists is listed (none skipped): with the swing-time law
// most grid points lie behind the CoM at their touchdown or beyond its reach, and the
// enumeration leaves them out without evaluating the fall (Fall::forwardBound,
// Fall::beyondReach); a brute force over every grid point, each from its own fall, finds the
// same candidates.
TEST(Swing, TheLawListsEveryGridPointThatCaptures) {
  const std::vector<Terrain> terrains = {
      Terrain{{{1.0, 0.0}, {3.0, 0.0}}},
      Terrain{{{-1.0, 0.0}, {0.6, 0.0}, {0.6, 0.15}, {0.9, 0.15}, {0.9, 0.3}, {3.0, 0.3}}},
      Terrain{{{-3.0, 0.2}, {-0.2, 0.0}, {2.5, 0.4}}}};
  const std::vector<State> states = {
      {1.0, 0.8, 1.0, -0.4}, {0.0, 1.0, 1.5, 0.0}, {0.0, 0.9, -1.2, 0.1}, {0.3, 0.9, 0.4, 0.0}};
  int listed = 0, skipped_checked = 0, skippable = 0, beyond = 0;
  for (const Terrain& t : terrains) {
    const TerrainIndex terrain(t);
    for (const State& s : states) {
      for (double v : {0.8, 3.0, 8.0}) {
        CaptureOptions opt = withSwing(SwingModel::kPendulum, std::nullopt, v);
        opt.swing.min_time = 0.1;
        std::vector<Candidate> out;
        try {
          enumerateCandidates(terrain, s, opt, out);
        } catch (const Error&) {
          continue;  // no terrain below this CoM for the stance foot
        }
        const auto rs = resolveSwing(terrain, s, opt);
        ASSERT_TRUE(rs);
        std::size_t next = 0;
        const ForwardFrame push = ForwardFrame::of(s, g);
        for (const TerrainSegment& seg : terrain.segments()) {
          if (seg.vertical) continue;
          const GridRange r = gridRange(push.x0, push.sigma, opt.resolution, seg);
          for (long k = r.first; k <= r.last; ++k) {
            const double x = push.worldX(static_cast<double>(k) * opt.resolution);
            const double z = seg.zAt(std::clamp(x, seg.x_lo, seg.x_hi));
            const double T = opt.swing.timeFor(x, rs->start.x);
            if (T > rs->fall.horizon()) continue;
            // (The points the enumeration skips without a fall: checked here not to capture.)
            if (push.sigma * x < rs->fall.forwardBound(T, push.sigma) - 1e-9) ++skippable;
            if (rs->fall.beyondReach(T, push.sigma, x, z, g)) ++beyond;
            const State td = rs->fall.at(T);
            if (td.vx == 0.0) continue;
            const ForwardFrame f = ForwardFrame::of(td, g);
            if (!exactCurvature(f, f.distance(x), z)) continue;
            // This grid point captures: the enumeration lists it, in grid order.
            auto it = std::find_if(out.begin(), out.end(), [&](const Candidate& c) {
              return c.k == k && c.polyline == seg.polyline && c.segment == seg.segment;
            });
            ASSERT_NE(it, out.end()) << "x " << x << " v " << v;
            EXPECT_EQ(it->x, x);
            ++next;
          }
        }
        EXPECT_EQ(next, out.size());
        listed += static_cast<int>(out.size());
        ++skipped_checked;
      }
    }
  }
  EXPECT_GT(listed, 200);
  EXPECT_GT(skipped_checked, 10);
  EXPECT_GT(skippable, 100);  // the skips are exercised
  EXPECT_GT(beyond, 100);
}

TEST(Swing, TheSwingFootMustClearWhatLiesBetween) {
  // A 0.12 m block between the stance foot and the far footholds.
  const Terrain t{{{-1.0, 0.0}, {0.3, 0.0}, {0.3, 0.12}, {0.35, 0.12}, {0.35, 0.0}, {3.0, 0.0}}};
  const TerrainIndex index(t);
  EXPECT_TRUE(swingClears(index, {0.0, 0.0}, {0.25, 0.0}, 0.1, 0.02));  // before the block
  EXPECT_FALSE(swingClears(index, {0.0, 0.0}, {0.6, 0.0}, 0.1, 0.02));  // apex 0.1 < 0.12
  EXPECT_TRUE(swingClears(index, {0.0, 0.0}, {0.6, 0.0}, 0.2, 0.02));   // apex 0.2, margin
  EXPECT_FALSE(swingClears(index, {0.0, 0.0}, {0.6, 0.0}, 0.2, 0.15));  // margin too large
  // The law of the way: its peak `height` over the higher end.
  const TerrainIndex flat(Terrain{{{-1.0, 0.0}, {3.0, 0.0}}});
  EXPECT_TRUE(swingClears(flat, {0.0, 0.0}, {0.6, 0.3}, 0.05, 0.049));
}

TEST(StepChoice, ClosestAndMostRobustAgainstABruteForce) {
  // Two pieces of ground, a riser in the second: edges at -1, 0.6, 0.8, 1.5 and 3.
  const Terrain t{{{-1.0, 0.0}, {0.6, 0.0}}, {{0.8, 0.0}, {1.5, 0.0}, {1.5, 0.1}, {3.0, 0.1}}};
  const TerrainIndex index(t, VertexUncertainty{{0.0, 0.01}, {0.02, 0.0, 0.0, 0.0}});
  CaptureOptions opt;
  opt.limits.edge_margin = 0.03;
  opt.limits.com_height = Range{0.8, 1.2};
  for (const State& s : {State{0.0, 1.0, 1.4, 0.0}, State{0.0, 1.0, 3.2, 0.0}}) {
    std::vector<Candidate> out;
    enumerateCandidates(index, s, opt, out);
    const StepChoice ch = chooseSteps(out, index, s);
    std::size_t n_feasible = 0;
    double best_d = 1e300, best_m = -1e300;
    std::size_t closest = 0, robust = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (!out[i].feasible()) continue;
      ++n_feasible;
      if (std::fabs(out[i].x - s.x) < best_d) best_d = std::fabs(out[i].x - s.x), closest = i;
      double m = 1e300;
      for (const Candidate& o : out)
        if (!o.feasible()) m = std::min(m, std::fabs(o.x - out[i].x));
      for (const auto& [x, u] : std::vector<std::pair<double, double>>{
               {-1.0, 0.0}, {0.6, 0.01}, {0.8, 0.02}, {1.5, 0.0}, {1.5, 0.0}, {3.0, 0.0}})
        m = std::min(m, std::fabs(out[i].x - x) - u);
      if (m > best_m) best_m = m, robust = i;
    }
    ASSERT_GT(n_feasible, 3u);
    ASSERT_TRUE(ch.chosen && ch.most_robust);
    EXPECT_EQ(*ch.chosen, closest);
    EXPECT_EQ(*ch.most_robust, robust);
    EXPECT_DOUBLE_EQ(ch.margin, best_m);
    EXPECT_GT(ch.margin, 0.0);
  }
  // Nothing feasible: no choice.
  std::vector<Candidate> none(3);
  for (Candidate& c : none) c.violations = kEdge;
  const StepChoice ch = chooseSteps(none, index, State{0.0, 1.0, 1.0, 0.0});
  EXPECT_FALSE(ch.chosen);
  EXPECT_FALSE(ch.most_robust);
}

TEST(Swing, BadSwingOptionsNameTheField) {
  CaptureOptions both = withSwing(SwingModel::kLip, 0.3, 2.0);
  EXPECT_THROW(both.validate(), Error);
  CaptureOptions none = withSwing(SwingModel::kLip, std::nullopt);
  EXPECT_THROW(none.validate(), Error);
  CaptureOptions neg = withSwing(SwingModel::kLip, -0.1);
  try {
    neg.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("swing.time"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseSwingModel("spring"), Error);
  // The CoM below the stance foot.
  EXPECT_THROW(Fall(State{0.0, 0.1, 1.0, 0.0}, {0.0, 0.2}, SwingModel::kPendulum, g, 0.3), Error);
}

}  // namespace
}  // namespace footholds::capture
