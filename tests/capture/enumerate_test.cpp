#include "capture/enumerate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "capture/exact.h"
#include "common/error.h"

namespace footholds::capture {
namespace {

constexpr double g = kDefaultGravity;

TEST(Enumerate, GridFollowsTheVelocityAndEveryCandidateIsACapture) {
  const State s{1.0, 0.8, 1.0, -0.4};  // paper Fig. 9
  const TerrainIndex terrain(Terrain{{{0.0, 0.0}, {3.0, 0.0}}});
  CaptureOptions opt;
  std::vector<Candidate> out;
  enumerateCandidates(terrain, s, opt, out);
  ASSERT_FALSE(out.empty());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const Candidate& c = out[i];
    EXPECT_NEAR(c.x, s.x + c.k * opt.resolution, 1e-12);
    EXPECT_GE(c.k, 1);
    if (i > 0) EXPECT_EQ(c.k, out[i - 1].k + 1);  // a contiguous run from the first
    const auto cap = exactCurvature(s, {c.x, c.z}, g);
    ASSERT_TRUE(cap);
    // (exactCurvature recomputes D = x - x0, which differs from k * resolution in the last bit.)
    EXPECT_NEAR(c.a, cap->a, 1e-12 * std::fabs(cap->a));
    EXPECT_NEAR(c.com_height, cap->gamma, 1e-12 * cap->gamma);
    EXPECT_DOUBLE_EQ(c.b, -0.4);
    EXPECT_TRUE(c.feasible());  // no limits set: nothing is checked
  }
  EXPECT_EQ(out.front().k, 1);
  // The last grid point with 2 vx^2 H > g D^2.
  const double Dn = (out.back().k + 1) * opt.resolution;
  EXPECT_LE(2.0 * (0.8 - 0.4 * Dn), g * Dn * Dn);
}

TEST(Enumerate, SharedVertexCountsOnceOnTheEarlierSegment) {
  // Vertices on grid points (x0 = 0, resolution 0.25 is exact in binary).
  const State s{0.0, 1.0, 4.0, 0.0};
  const TerrainIndex terrain(Terrain{{{0.0, 0.0}, {0.5, 0.0}, {1.0, 0.1}, {1.0, 0.4}, {1.5, 0.4}}});
  CaptureOptions opt;
  opt.resolution = 0.25;
  std::vector<Candidate> out;
  enumerateCandidates(terrain, s, opt, out);
  std::map<long, std::vector<int>> by_k;
  for (const Candidate& c : out) by_k[c.k].push_back(c.segment);
  // x = 0.5 is shared by segments 0 and 1: only segment 0. x = 1.0 ends segment 1 and starts
  // the riser (segment 2, never a foothold) whose top starts segment 3: the x counts once, on
  // the earlier segment 1 (INTERFACES.md, "Candidate grid").
  ASSERT_EQ(by_k[2].size(), 1u);
  EXPECT_EQ(by_k[2][0], 0);
  ASSERT_EQ(by_k[4].size(), 1u);
  EXPECT_EQ(by_k[4][0], 1);
  ASSERT_EQ(by_k[5].size(), 1u);  // the next grid point is on the top
  EXPECT_EQ(by_k[5][0], 3);
  for (const Candidate& c : out) EXPECT_NE(c.segment, 2);
}

TEST(Enumerate, OneCandidatePerSegmentSpanningAGridPoint) {
  // Two overlapping polylines (an overhang): both give candidates at the same x.
  const State s{0.0, 1.2, 2.0, 0.0};
  const TerrainIndex terrain(Terrain{{{-1.0, 0.0}, {2.0, 0.0}}, {{0.3, 0.2}, {0.5, 0.2}}});
  CaptureOptions opt;
  std::vector<Candidate> out;
  enumerateCandidates(terrain, s, opt, out);
  int both = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].k == out[i - 1].k) {
      ++both;
      EXPECT_EQ(out[i - 1].polyline, 0);  // sorted by polyline within a grid point
      EXPECT_EQ(out[i].polyline, 1);
    }
  }
  EXPECT_GE(both, 15);
}

TEST(Enumerate, AtRestTheOnlyCandidateIsBelowTheCom) {
  const State s{0.4, 0.9, 0.0, 0.0};
  const TerrainIndex terrain(Terrain{{{-1.0, 0.0}, {2.0, 0.0}},
                                     {{0.3, 0.3}, {0.5, 0.3}},
                                     {{0.3, 1.5}, {0.5, 1.5}}});  // a ceiling above: not support
  CaptureOptions opt;
  opt.limits.com_height = Range{0.7, 1.0};
  std::vector<Candidate> out;
  enumerateCandidates(terrain, s, opt, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].x, 0.4);
  EXPECT_DOUBLE_EQ(out[0].z, 0.3);
  EXPECT_EQ(out[0].polyline, 1);
  EXPECT_EQ(out[0].k, 0);
  EXPECT_NEAR(out[0].com_height, 0.6, 1e-15);
  EXPECT_EQ(out[0].violations, kComHeight);
  // The straight-path capture point at rest is the same point.
  const auto cp = firstCapturePoint(terrain, s, 0.0, opt);
  ASSERT_TRUE(cp);
  EXPECT_DOUBLE_EQ(cp->point.z, 0.3);
}

TEST(Enumerate, RefusesAGridThatWouldRunForever) {
  const State s{0.0, 1.0, 1.0, 0.0};
  const TerrainIndex terrain(Terrain{{{-1.0, 0.0}, {1e6, 0.0}}});
  CaptureOptions opt;
  opt.resolution = 1e-4;
  std::vector<Candidate> out;
  try {
    enumerateCandidates(terrain, s, opt, out);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("resolution"), std::string::npos) << e.what();
  }
}

TEST(Enumerate, ValidatesOptionsStateAndTerrain) {
  const TerrainIndex terrain(Terrain{{{-1.0, 0.0}, {1.0, 0.0}}});
  std::vector<Candidate> out;
  CaptureOptions opt;
  opt.resolution = -0.01;
  EXPECT_THROW(enumerateCandidates(terrain, State{0, 1, 1, 0}, opt, out), Error);
  opt = CaptureOptions{};
  opt.gravity = 0.0;
  EXPECT_THROW(enumerateCandidates(terrain, State{0, 1, 1, 0}, opt, out), Error);
  EXPECT_THROW(enumerateCandidates(terrain, State{0, NAN, 1, 0}, CaptureOptions{}, out), Error);
  EXPECT_THROW(TerrainIndex(Terrain{{{0.0, 0.0}}}), Error);
  EXPECT_THROW(TerrainIndex(Terrain{{{0.0, 0.0}, {INFINITY, 0.0}}}), Error);
  EXPECT_THROW(parseMethod("euler"), Error);
}

TEST(Enumerate, ShootingAgreesWithExactOnCommonCandidates) {
  const State s{1.0, 0.8, 1.0, -0.4};
  const TerrainIndex terrain(
      Terrain{{{0.6, 0.0}, {1.16, 0.0}, {1.16, 0.08}, {1.27, 0.08}, {1.33, 0.02}}});
  CaptureOptions opt;
  opt.limits.com_height = Range{0.3, 1.5};
  opt.limits.leg_length = Range{0.3, 1.1};
  opt.limits.friction = 0.8;
  std::vector<Candidate> exact, shoot;
  enumerateCandidates(terrain, s, opt, exact);
  opt.method = Method::kShooting;
  enumerateCandidates(terrain, s, opt, shoot);
  ASSERT_GE(shoot.size(), 5u);
  std::map<std::pair<long, int>, Candidate> ex;
  for (const Candidate& c : exact) ex[{c.k, c.segment}] = c;
  for (const Candidate& c : shoot) {
    auto it = ex.find({c.k, c.segment});
    ASSERT_NE(it, ex.end()) << "shooting-only candidate at k " << c.k;
    EXPECT_NEAR(c.com_height, it->second.com_height, 2e-3) << c.k;
    EXPECT_GT(c.iterations, 0);
    EXPECT_EQ(it->second.iterations, 0);
    EXPECT_EQ(c.x, it->second.x);
  }
  // Shooting searches only com_height [0.3, 1.5] (the paper's a_min, a_max): exact candidates
  // inside that window are found by shooting too.
  std::map<long, bool> sh;
  for (const Candidate& c : shoot) sh[c.k] = true;
  for (const Candidate& c : exact)
    if (c.com_height > 0.32 && c.com_height < 1.45) EXPECT_TRUE(sh.count(c.k)) << c.k;
}

TEST(FirstCapturePoint, TakesTheNearestAlongTheMotion) {
  const State s{0.0, 1.0, 1.0, 0.0};
  // A low ledge ahead first, then the ground: the straight path captures on whichever comes
  // first along x.
  const TerrainIndex terrain(Terrain{{{-1.0, 0.0}, {0.25, 0.0}}, {{0.25, 0.0}, {3.0, 0.0}}});
  const auto cp = firstCapturePoint(terrain, s, 0.0, CaptureOptions{});
  ASSERT_TRUE(cp);
  EXPECT_NEAR(cp->point.x, std::sqrt(1.0 / g), 1e-12);
  EXPECT_EQ(cp->polyline, 1);
  CaptureOptions sh;
  sh.method = Method::kShooting;
  const auto cs = firstCapturePoint(terrain, s, 0.0, sh);
  ASSERT_TRUE(cs);
  EXPECT_NEAR(cs->point.x, cp->point.x, 5e-3);
  EXPECT_GT(cs->iterations, 0);
}

}  // namespace
}  // namespace footholds::capture
