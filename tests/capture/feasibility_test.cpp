#include "capture/feasibility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "capture/enumerate.h"
#include "capture/exact.h"
#include "common/error.h"

namespace footholds::capture {
namespace {

constexpr double g = kDefaultGravity;

// A gentle incline z = 0.02 x with a vertex at x = 0.35; the CoM at 1 m moving at 1 m/s.
// The candidate at x = 0.32 has gamma ~ 0.972, touchdown leg ~ 1.044, leg force in
// [1, ~1.005] g, friction ratio ~ 0.30 at touchdown, and is 0.03 m from the vertex.
class SingleViolation : public ::testing::Test {
 protected:
  const State state{0.0, 1.0, 1.0, 0.0};
  const TerrainIndex terrain{Terrain{{{-1.0, -0.02}, {0.35, 0.007}, {3.0, 0.06}}}};

  static Limits permissive() {
    Limits l;
    l.com_height = Range{0.5, 1.5};
    l.leg_length = Range{0.5, 1.5};
    l.leg_force_g = Range{0.0, 3.0};
    l.friction = 1.0;
    l.max_slope = 30.0;
    l.edge_margin = 0.01;
    l.clearance = 0.3;
    return l;
  }

  std::uint32_t violationsAt032(const Limits& limits) const {
    CaptureOptions opt;
    opt.limits = limits;
    std::vector<Candidate> out;
    enumerateCandidates(terrain, state, opt, out);
    for (const Candidate& c : out)
      if (c.k == 32) return c.violations;
    ADD_FAILURE() << "no candidate at k = 32";
    return ~0u;
  }
};

TEST_F(SingleViolation, PermissiveLimitsPass) { EXPECT_EQ(violationsAt032(permissive()), 0u); }

TEST_F(SingleViolation, ComHeight) {
  Limits l = permissive();
  l.com_height = Range{1.0, 1.5};
  EXPECT_EQ(violationsAt032(l), kComHeight);
}

TEST_F(SingleViolation, LegLength) {
  Limits l = permissive();
  l.leg_length = Range{0.5, 1.02};  // touchdown ~1.044 m, at rest ~0.972 m
  EXPECT_EQ(violationsAt032(l), kLegLength);
}

TEST_F(SingleViolation, LegForce) {
  Limits l = permissive();
  l.leg_force_g = Range{0.0, 1.001};
  EXPECT_EQ(violationsAt032(l), kLegForce);
  l.leg_force_g = Range{1.1, 3.0};  // the leg holds exactly 1 g at rest
  EXPECT_EQ(violationsAt032(l), kLegForce);
}

TEST_F(SingleViolation, Friction) {
  Limits l = permissive();
  l.friction = 0.25;
  EXPECT_EQ(violationsAt032(l), kFriction);
}

TEST_F(SingleViolation, Slope) {
  Limits l = permissive();
  l.max_slope = 1.0;  // the incline is atan(0.02) = 1.15 deg
  EXPECT_EQ(violationsAt032(l), kSlope);
}

TEST_F(SingleViolation, Edge) {
  Limits l = permissive();
  l.edge_margin = 0.05;
  EXPECT_EQ(violationsAt032(l), kEdge);
}

TEST_F(SingleViolation, Clearance) {
  Limits l = permissive();
  l.clearance = 0.99;
  EXPECT_EQ(violationsAt032(l), kClearance);
}

/// The smallest height of the CoM path above the terrain between x0 and xb, by dense sampling
/// (ground z = 0 everywhere, a block of height `top` on [b0, b1]).
double sampledClearance(const State& s, const Candidate& c, double b0, double b1, double top) {
  double worst = kInf;
  for (int i = 0; i <= 20000; ++i) {
    const double x = s.x + (c.x - s.x) * i / 20000.0;
    const double u = x - s.x;
    const double z = (c.a * u + c.b) * u + s.z;
    const double ground = (x >= b0 && x <= b1) ? top : 0.0;
    worst = std::min(worst, z - ground);
  }
  return worst;
}

TEST(Clearance, AnObstacleUnderThePathIsSeen) {
  // A 0.75 m block between the CoM and the far footholds.
  const State s{0.0, 1.0, 1.0, 0.0};
  const TerrainIndex terrain(
      Terrain{{{-1.0, 0.0}, {3.0, 0.0}}, {{0.10, 0.0}, {0.10, 0.75}, {0.14, 0.75}, {0.14, 0.0}}});
  CaptureOptions opt;
  opt.limits.clearance = 0.3;
  std::vector<Candidate> out;
  int blocked = 0, clear = 0, by_block = 0;
  for (double vx : {1.0, -1.0}) {  // backwards the block is behind the CoM
    enumerateCandidates(terrain, State{s.x, s.z, vx, s.vz}, opt, out);
    ASSERT_GT(out.size(), 10u);
    for (const Candidate& c : out) {
      if (c.polyline != 0) continue;
      const double m = sampledClearance(s, c, 0.10, 0.14, 0.75);
      if (std::fabs(m - 0.3) < 1e-3) continue;  // too close to call by sampling
      EXPECT_EQ(c.violations, m < 0.3 ? kClearance : 0u) << "vx " << vx << " x " << c.x;
      (m < 0.3 ? blocked : clear) += 1;
      // The path ends gamma above the foothold: a violation with gamma > 0.3 is the block's.
      if (m < 0.3 && c.com_height > 0.35) ++by_block;
    }
  }
  // Both verdicts occur, and some violations come from the block, not the ground.
  EXPECT_GT(blocked, 5);
  EXPECT_GT(clear, 5);
  EXPECT_GT(by_block, 0);
}

TEST(Clearance, GroundThatMayLieHigherRaisesTheTerrainForTheCheck) {
  // Inferred ground h above the terrain everywhere: the same verdicts as a margin h larger.
  const Terrain flat{{{-1.0, 0.0}, {3.0, 0.0}}};
  const double h = 0.03;
  const TerrainIndex raised(flat, {}, VertexHeightUncertainty{{h, h}});
  const TerrainIndex plain(flat);
  for (double margin : {0.5, 0.7, 0.9}) {
    CaptureOptions a, b;
    a.limits.clearance = margin;
    b.limits.clearance = margin + h;
    for (const State& s : {State{0.0, 1.0, 1.0, 0.0}, State{0.0, 1.0, 0.0, 0.0}}) {
      std::vector<Candidate> ra, rb;
      enumerateCandidates(raised, s, a, ra);
      enumerateCandidates(plain, s, b, rb);
      ASSERT_EQ(ra.size(), rb.size());
      ASSERT_FALSE(ra.empty());
      int flagged = 0;
      for (std::size_t i = 0; i < ra.size(); ++i) {
        EXPECT_EQ(ra[i].violations, rb[i].violations) << "margin " << margin << " x " << ra[i].x;
        flagged += (ra[i].violations & kClearance) ? 1 : 0;
      }
      if (margin == 0.9 && s.vx > 0.0) EXPECT_GT(flagged, 0);  // the check has teeth here
    }
  }
  // Only the segments next to a vertex that says so rise: ground that may lie 0.2 m higher
  // beyond x = 0.5, against the path sampled densely.
  const Terrain bent{{{-1.0, 0.0}, {0.5, 0.0}, {3.0, 0.0}}};
  const TerrainIndex part(bent, {}, VertexHeightUncertainty{{0.0, 0.0, 0.2}});
  CaptureOptions o;
  o.limits.clearance = 0.6;
  const State s{0.0, 1.0, 1.0, 0.0};
  std::vector<Candidate> out;
  enumerateCandidates(part, s, o, out);
  int blocked = 0;
  for (const Candidate& c : out) {
    double worst = kInf;
    for (int i = 0; i <= 20000; ++i) {
      const double x = s.x + (c.x - s.x) * i / 20000.0, u = x - s.x;
      worst = std::min(worst, (c.a * u + c.b) * u + s.z - (x > 0.5 ? 0.2 : 0.0));
    }
    if (std::fabs(worst - 0.6) < 1e-3) continue;  // too close to call by sampling
    EXPECT_EQ((c.violations & kClearance) != 0, worst < 0.6) << "x " << c.x;
    blocked += worst < 0.6 ? 1 : 0;
  }
  EXPECT_GT(blocked, 0);
  EXPECT_LT(blocked, static_cast<int>(out.size()));
  // A list of the wrong shape is refused, naming it.
  try {
    const TerrainIndex bad(bent, {}, VertexHeightUncertainty{{0.0, 0.1}});
    FAIL() << "accepted a list of the wrong shape";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex_height_uncertainty[0]"), std::string::npos)
        << e.what();
  }
}

TEST(LegForce, ClosedFormMatchesTheDefinition) {
  // |r - rb| (g + xd^2 z'') / (h g) with xd^2 from the orbital energy equals gamma^2 / h^3 |r -
  // rb|.
  const State s{0.0, 0.9, 1.4, -0.2};
  const auto cap = exactCurvature(s, {0.35, 0.1}, g);
  ASSERT_TRUE(cap);
  const double D = 0.35;
  const CapturedMotion m{cap->a, 2.0 * cap->a * D + s.vz / s.vx, cap->gamma, D};
  for (int i = 0; i <= 20; ++i) {
    const double X = -D + D * i / 20.0;
    const double xd2 = capturedSpeedSquared(m.a, m.gamma, X, g);
    const double def = std::hypot(X, m.f(X)) * (g + xd2 * 2.0 * m.a) / (m.h(X) * g);
    EXPECT_NEAR(legForceG(m, X), def, 1e-12);
  }
  EXPECT_NEAR(legForceG(m, 0.0), 1.0, 1e-15);
}

TEST(LegForce, ExactRangeBoundsDenseSampling) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int n = 0;
  for (int trial = 0; trial < 5000 && n < 1000; ++trial) {
    const State s{0.0, 0.5 + u(rng), 0.3 + 3.0 * u(rng), -1.0 + 2.0 * u(rng)};
    const double D = 0.05 + u(rng);
    const auto cap = exactCurvature(s, {D, -0.3 + 0.6 * u(rng)}, g);
    if (!cap) continue;
    const CapturedMotion m{cap->a, 2.0 * cap->a * D + s.vz / s.vx, cap->gamma, D};
    const Range r = legForceRange(m);
    double lo = kInf, hi = -kInf;
    for (int i = 0; i <= 4000; ++i) {
      const double v = legForceG(m, -D + D * i / 4000.0);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    // The exact extremes enclose every sample and are attained to sampling accuracy.
    EXPECT_LE(r.lo, lo * (1 + 1e-12));
    EXPECT_GE(r.hi, hi * (1 - 1e-12));
    EXPECT_NEAR(r.lo, lo, 1e-5 * hi);
    EXPECT_NEAR(r.hi, hi, 1e-5 * hi);
    // The fast path gives the same verdict as the exact range.
    for (double cap_g : {1.0, 1.05, 1.3, 2.0, 3.0}) {
      EXPECT_EQ(legForceWithin(m, Range{0.0, cap_g}), r.hi <= cap_g);
      EXPECT_EQ(legForceWithin(m, Range{cap_g - 0.2, kInf}), r.lo >= cap_g - 0.2);
    }
    ++n;
  }
  EXPECT_EQ(n, 1000);
}

TEST(Friction, RatioIsTheMaximumOverTheMotion) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int n = 0;
  for (int trial = 0; trial < 5000 && n < 500; ++trial) {
    const State s{0.0, 0.5 + u(rng), 0.3 + 3.0 * u(rng), -1.0 + 2.0 * u(rng)};
    const double D = 0.05 + u(rng);
    const auto cap = exactCurvature(s, {D, -0.3 + 0.6 * u(rng)}, g);
    if (!cap) continue;
    const CapturedMotion m{cap->a, 2.0 * cap->a * D + s.vz / s.vx, cap->gamma, D};
    const double slope = -0.8 + 1.6 * u(rng);
    double worst = 0.0;
    for (int i = 0; i <= 2000; ++i) {
      const double X = -D + D * i / 2000.0;
      const double normal = m.f(X) - slope * X;
      worst = normal > 0.0 ? std::max(worst, std::fabs((X + slope * m.f(X)) / normal)) : kInf;
      if (worst == kInf) break;
    }
    const double r = frictionRatio(m, slope);
    if (worst == kInf) {
      EXPECT_EQ(r, kInf);
    } else {
      EXPECT_NEAR(r, worst, 1e-9 * (1.0 + worst));
    }
    ++n;
  }
  EXPECT_EQ(n, 500);
}

TEST(Limits, ValidationNamesTheField) {
  Limits l;
  l.com_height = Range{1.0, 0.5};
  try {
    l.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_STREQ(e.what(), "limits.com_height has min 1 > max 0.5");
  }
  l = Limits{};
  l.max_slope = 120.0;
  EXPECT_THROW(l.validate(), Error);
  l = Limits{};
  l.friction = -0.1;
  EXPECT_THROW(l.validate(), Error);
  l = Limits{};
  l.com_height = Range{0.5, kInf};  // an open end is fine
  EXPECT_NO_THROW(l.validate());
}

}  // namespace
}  // namespace footholds::capture
