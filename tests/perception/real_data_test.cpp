// Perception on the real recorded clouds of shared/datasets/real (facts from SOURCES.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "perception/perception.h"

namespace footholds::perception {
namespace {

const std::string kReal = FOOTHOLDS_REAL_DATA;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

TEST(RealData, OriEntranceStairsShowTheTreadHeights) {
  // Pushed along +x in the strip y = 0.85: landing 0.60 up to x = 2.45, treads 0.77, 0.94,
  // 1.10 (about 0.3 m deep), top landing 1.28 from x = 3.4 (SOURCES.md).
  const PushPlane plane = PushPlane::make({1.6, 0.85, 1.5}, {1.0, 0.0, 0.0});
  const PerceptionResult r = runPerception(kReal + "/ori_entrance_stairs_06.pcd", plane,
                                           Vec3{-0.029, -0.006, 0.988}, PerceptionOptions{});
  EXPECT_EQ(r.points, 107772u);
  EXPECT_TRUE(r.ray_casting);
  struct Tread {
    double x0, x1, z;
  };
  for (const Tread& t : {Tread{1.8, 2.35, 0.60}, Tread{2.52, 2.68, 0.77}, Tread{2.82, 2.98, 0.94},
                         Tread{3.12, 3.28, 1.10}, Tread{3.5, 3.9, 1.28}}) {
    std::vector<double> z;
    for (const auto& run : r.profile.runs)
      for (const capture::Point2& p : run)
        if (p.x + 1.6 >= t.x0 && p.x + 1.6 <= t.x1) z.push_back(p.z);
    ASSERT_GE(z.size(), 5u) << "tread at " << t.z;
    EXPECT_NEAR(median(z), t.z, 0.02) << "tread from x = " << t.x0;
  }
}

/// Median distance of the cloud's strip points to the profile (as a polyline in (s, z)),
/// over the points whose s lies within a run.
double medianDistanceToProfile(const PerceptionResult& r, const PushPlane& plane,
                               double half_width) {
  std::vector<double> d;
  for (const Point3f& q : r.filtered->points()) {
    if (std::fabs(plane.lateral(q.x, q.y)) > half_width) continue;
    const double s = plane.s(q.x, q.y);
    double best = 1e9;
    for (const auto& run : r.profile.runs) {
      if (s < run.front().x || s > run.back().x) continue;
      for (std::size_t i = 0; i + 1 < run.size(); ++i) {
        const capture::Point2 a = run[i], b = run[i + 1];
        const double ex = b.x - a.x, ez = b.z - a.z;
        const double t =
            std::clamp(((s - a.x) * ex + (q.z - a.z) * ez) / (ex * ex + ez * ez), 0.0, 1.0);
        best = std::min(best, std::hypot(s - (a.x + t * ex), q.z - (a.z + t * ez)));
      }
    }
    if (best < 1e9) d.push_back(best);
  }
  EXPECT_GT(d.size(), 100u);
  return median(d);
}

struct DrcCase {
  const char* file;
  Vec3 com, origin;
};

class DrcTerrain : public ::testing::TestWithParam<DrcCase> {};

TEST_P(DrcTerrain, ProfileIsFiniteAndLiesOnTheCloud) {
  const DrcCase c = GetParam();
  const PushPlane plane = PushPlane::make(c.com, {1.0, 0.0, 0.0});
  const PerceptionOptions opt;
  const PerceptionResult r = runPerception(kReal + "/" + c.file, plane, c.origin, opt);
  ASSERT_FALSE(r.profile.runs.empty());
  EXPECT_GT(r.profile.sampleCount(), 40u);
  for (const auto& run : r.profile.runs)
    for (const capture::Point2& p : run) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.z));
  EXPECT_LT(medianDistanceToProfile(r, plane, opt.slice.half_width), 0.02) << c.file;
}

INSTANTIATE_TEST_SUITE_P(
    Clouds, DrcTerrain,
    ::testing::Values(
        DrcCase{"drc_tilted_steps.pcd", {0.8, 0.0, 1.0}, {0.248, 0.012, 1.806}},
        DrcCase{"drc_cinder_blocks_close.pcd", {0.5, 0.0, 1.0}, {-0.029, -0.006, 0.088}}));

TEST(RealData, AnOctomapFileIsUsedDirectly) {
  // The Freiburg corridor map (0.08 m): the floor along the corridor.
  const PushPlane plane = PushPlane::make({0.0, 0.0, 1.0}, {1.0, 0.0, 0.0});
  const PerceptionResult r =
      runPerception(kReal + "/freiburg_geb079.bt", plane, std::nullopt, PerceptionOptions{});
  EXPECT_EQ(r.format, "bt");
  EXPECT_FALSE(r.filtered.has_value());
  EXPECT_DOUBLE_EQ(r.map->resolution(), 0.08);
  ASSERT_EQ(r.profile.runs.size(), 1u);
  std::vector<double> z;
  for (const capture::Point2& p : r.profile.runs[0]) z.push_back(p.z);
  EXPECT_NEAR(median(z), -0.04, 0.041);  // the floor voxel layer
}

}  // namespace
}  // namespace footholds::perception
