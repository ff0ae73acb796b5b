// Ground between the rings (perception/bridge.h) on plain data: each rule on its own, with
// rays placed by hand over a gap of known geometry.
#include "perception/bridge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace footholds::perception {
namespace {

using capture::Point2;
using terrain2d::HeightProfile;

/// Samples every 2 cm on z = z0 + slope s over [s0, s1].
std::vector<Point2> line(double s0, double s1, double z0, double slope = 0.0) {
  std::vector<Point2> r;
  for (long k = std::lround(s0 / 0.02); k <= std::lround(s1 / 0.02); ++k)
    r.push_back({0.02 * k, z0 + slope * 0.02 * k});
  return r;
}

/// Two runs with a gap (0.5, 0.8) between them, flat at z = 0 unless told.
HeightProfile twoRuns(double far_z = 0.0, double slope = 0.0) {
  HeightProfile p;
  p.runs = {line(0.0, 0.5, 0.0, slope), line(0.8, 1.3, far_z, slope)};
  if (slope == 0.0)
    for (Point2& q : p.runs[1]) q.z = far_z;
  p.steps = {{}, {}};
  p.end_uncertainty = {{0.0, 0.01}, {0.02, 0.0}};
  return p;
}

/// A sensor at (s, z) = (-2, 1.8): rays to every sample of the far run (they pass over the
/// gap), and to the near run's.
std::vector<RaySegment> raysTo(const HeightProfile& p) {
  std::vector<RaySegment> rays;
  for (const auto& run : p.runs)
    for (const Point2& q : run) rays.push_back({-2.0, 1.8, q.x, q.z});
  return rays;
}

/// A ray that passes `h` over the gap at every bin: from far behind, grazing.
RaySegment grazing(double h) { return {0.4, h, 0.9, h}; }

TEST(Bridge, AGapTheRaysBoundLowIsInferredGroundOnTheLine) {
  HeightProfile p = twoRuns();
  BridgeParams bp;
  bp.max_height = 0.03;
  std::vector<RaySegment> rays = raysTo(p);
  rays.push_back(grazing(0.015));
  BridgeStats st;
  bridgeGaps(p, rays, bp, &st);
  EXPECT_EQ(st.bridged, 1);
  ASSERT_EQ(p.runs.size(), 1u);
  // Samples on the line for every bin strictly inside the gap, none doubled.
  for (std::size_t i = 1; i < p.runs[0].size(); ++i)
    EXPECT_NEAR(p.runs[0][i].x - p.runs[0][i - 1].x, 0.02, 1e-9);
  for (const Point2& q : p.runs[0]) EXPECT_DOUBLE_EQ(q.z, 0.0);
  ASSERT_EQ(p.inferred.size(), 1u);
  ASSERT_EQ(p.inferred[0].size(), 1u);
  EXPECT_DOUBLE_EQ(p.inferred[0][0].s0, 0.5);
  EXPECT_DOUBLE_EQ(p.inferred[0][0].s1, 0.8);
  // The lowest ray over the gap's first bin is the grazing one, 1.5 cm up.
  EXPECT_NEAR(p.inferred[0][0].height, 0.015, 1e-12);
  // The joined run keeps the outer ends' uncertainties and its steps list.
  ASSERT_EQ(p.end_uncertainty.size(), 1u);
  EXPECT_EQ(p.end_uncertainty[0][0], 0.0);
  EXPECT_EQ(p.end_uncertainty[0][1], 0.0);
  EXPECT_EQ(p.steps.size(), 1u);
}

TEST(Bridge, RaysTooHighOverTheLineLeaveTheGap) {
  HeightProfile p = twoRuns();
  BridgeParams bp;
  bp.max_height = 0.03;
  // Without the grazing ray the lowest ray over 0.52 is the one from (-2, 1.8) to (0.8, 0):
  // 1.8 (0.8 - 0.52) / 2.8 = 0.18 m up.
  BridgeStats st;
  bridgeGaps(p, raysTo(p), bp, &st);
  EXPECT_EQ(st.bridged, 0);
  EXPECT_EQ(st.unbounded, 1);
  EXPECT_EQ(p.runs.size(), 2u);
  EXPECT_TRUE(p.inferred.empty());
  // A ray 3.5 cm up everywhere: still more than max_height.
  std::vector<RaySegment> rays = raysTo(p);
  rays.push_back(grazing(0.035));
  bridgeGaps(p, rays, bp, &st);
  EXPECT_EQ(st.unbounded, 1);
  EXPECT_EQ(p.runs.size(), 2u);
}

TEST(Bridge, ABinNoRayCrossedLeavesTheGap) {
  HeightProfile p = twoRuns();
  BridgeParams bp;
  bp.max_height = 0.03;
  // Low rays over all but the bin at 0.70.
  const std::vector<RaySegment> rays = {{0.4, 0.01, 0.69, 0.01}, {0.71, 0.01, 0.9, 0.01}};
  BridgeStats st;
  bridgeGaps(p, rays, bp, &st);
  EXPECT_EQ(st.unbounded, 1);
  EXPECT_EQ(p.runs.size(), 2u);
}

TEST(Bridge, ARayUnderTheLineIsAHole) {
  HeightProfile p = twoRuns();
  BridgeParams bp;
  bp.max_height = 0.03;
  std::vector<RaySegment> rays = raysTo(p);
  rays.push_back(grazing(0.01));
  rays.push_back({0.45, 0.1, 0.6, -0.3});  // into a ditch: 0.3 m under the line at 0.6
  BridgeStats st;
  bridgeGaps(p, rays, bp, &st);
  EXPECT_EQ(st.holes, 1);
  EXPECT_EQ(p.runs.size(), 2u);
  // Within `below` of the line (the returns' noise) it is no hole.
  HeightProfile q = twoRuns();
  rays.back() = {0.45, 0.1, 0.6, -0.009};
  bridgeGaps(q, rays, bp, &st);
  EXPECT_EQ(st.bridged, 1);
  EXPECT_EQ(q.runs.size(), 1u);
}

TEST(Bridge, AFarSideOffTheSlopeIsAStepNotARamp) {
  // A curb down: the far side 0.15 m lower, rays over the gap just above the line.
  HeightProfile p = twoRuns(-0.15);
  BridgeParams bp;
  bp.max_height = 0.03;
  std::vector<RaySegment> rays;
  for (long k = 26; k <= 39; ++k) {
    const double s = 0.02 * k, z = -0.15 * (s - 0.5) / 0.3 + 0.005;
    rays.push_back({s - 0.011, z, s + 0.011, z});
  }
  BridgeStats st;
  bridgeGaps(p, rays, bp, &st);
  EXPECT_EQ(st.steps, 1);
  EXPECT_EQ(p.runs.size(), 2u);
  // 3 cm lower: below the step height, bridged, its departure in the uncertainty.
  HeightProfile q = twoRuns(-0.03);
  rays.clear();
  for (long k = 26; k <= 39; ++k) {
    const double s = 0.02 * k, z = -0.03 * (s - 0.5) / 0.3 + 0.005;
    rays.push_back({s - 0.011, z, s + 0.011, z});
  }
  bridgeGaps(q, rays, bp, &st);
  EXPECT_EQ(st.bridged, 1);
  ASSERT_EQ(q.inferred.size(), 1u);
  EXPECT_NEAR(q.inferred[0][0].height, 0.03, 1e-9);
}

TEST(Bridge, AGapOnARampFollowsTheSidesSlope) {
  // 15 deg up on both sides: the far side is where the slope leads.
  const double t = std::tan(15.0 * M_PI / 180.0);
  HeightProfile p = twoRuns(0.0, t);
  BridgeParams bp;
  bp.max_height = 0.03;
  std::vector<RaySegment> rays;
  for (long k = 26; k <= 39; ++k) {
    const double s = 0.02 * k, z = t * s + 0.01;
    rays.push_back({s - 0.011, z, s + 0.011, z});
  }
  BridgeStats st;
  bridgeGaps(p, rays, bp, &st);
  EXPECT_EQ(st.bridged, 1);
  ASSERT_EQ(p.runs.size(), 1u);
  for (const Point2& q : p.runs[0]) EXPECT_NEAR(q.z, t * q.x, 1e-9);
  // Level on the near side, the same rise over the gap: 8 cm off the near side's slope.
  HeightProfile q;
  q.runs = {line(0.0, 0.5, 0.0), line(0.8, 1.3, 0.3 * t)};
  for (Point2& v : q.runs[1]) v.z = 0.3 * t;
  rays.clear();
  for (long k = 26; k <= 39; ++k) {
    const double s = 0.02 * k, z = 0.3 * t * (s - 0.5) / 0.3 + 0.01;
    rays.push_back({s - 0.011, z, s + 0.011, z});
  }
  bridgeGaps(q, rays, bp, &st);
  EXPECT_EQ(st.steps, 1);
}

TEST(Bridge, OffLongAndShapesKept) {
  HeightProfile p = twoRuns();
  std::vector<RaySegment> rays = raysTo(p);
  rays.push_back(grazing(0.01));
  BridgeParams off;
  off.max_height = 0.0;
  bridgeGaps(p, rays, off);
  EXPECT_EQ(p.runs.size(), 2u);
  BridgeParams short_only;
  short_only.max_height = 0.03;
  short_only.max_length = 0.2;  // the gap is 0.3 m
  bridgeGaps(p, rays, short_only);
  EXPECT_EQ(p.runs.size(), 2u);
  // Three runs, the second gap bridged: the first run untouched, the steps of the joined
  // runs together.
  HeightProfile q;
  q.runs = {line(-1.0, -0.6, 0.0), line(0.0, 0.5, 0.0), line(0.8, 1.3, 0.0)};
  q.steps = {{}, {{0.2, 0.0, 0.0, 0.01}}, {{1.0, 0.0, 0.0, 0.02}}};
  BridgeParams bp;
  bp.max_height = 0.03;
  rays.push_back({-0.7, 0.5, -0.1, 0.5});  // high over the first gap
  bridgeGaps(q, rays, bp);
  ASSERT_EQ(q.runs.size(), 2u);
  ASSERT_EQ(q.steps.size(), 2u);
  EXPECT_TRUE(q.steps[0].empty());
  ASSERT_EQ(q.steps[1].size(), 2u);
  EXPECT_DOUBLE_EQ(q.steps[1][1].s, 1.0);
  ASSERT_EQ(q.inferred.size(), 2u);
  EXPECT_TRUE(q.inferred[0].empty());
  EXPECT_EQ(q.inferred[1].size(), 1u);
  EXPECT_TRUE(q.end_uncertainty.empty());
}

}  // namespace
}  // namespace footholds::perception
