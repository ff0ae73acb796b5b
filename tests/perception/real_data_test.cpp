// Perception on the real recorded clouds of datasets/real (facts from datasets/README.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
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
  // 1.10 (about 0.3 m deep), top landing 1.28 from x = 3.4 (datasets/README.md).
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

/// The s that best separates a step's two levels in the strip's own points: the fewest
/// points of the upper level on the lower side plus of the lower level on the upper side
/// (an independent placement of the edge, exhaustive over the points' s).
double separatingS(const PerceptionResult& r, const PushPlane& plane, double hw,
                   const terrain2d::ProfileStep& st) {
  std::vector<std::pair<double, int>> pts;  // s, +1 upper level, -1 lower level
  const bool up = st.z_after > st.z_before;
  const double tol = 0.3 * std::fabs(st.z_after - st.z_before);
  for (const Point3f& q : r.cropped->points()) {
    if (std::fabs(plane.lateral(q.x, q.y)) > hw) continue;
    const double s = plane.s(q.x, q.y);
    if (std::fabs(s - st.s) > 0.08) continue;
    if (std::fabs(q.z - st.z_before) < tol) pts.emplace_back(s, up ? -1 : +1);
    if (std::fabs(q.z - st.z_after) < tol) pts.emplace_back(s, up ? +1 : -1);
  }
  std::sort(pts.begin(), pts.end());
  // Upper after (step up) or before (step down) the edge: count the misplaced for each cut.
  double best_s = st.s;
  long best = 1L << 40;
  for (std::size_t i = 0; i <= pts.size(); ++i) {
    long bad = 0;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      const bool after = j >= i;
      const bool upper = pts[j].second > 0;
      bad += (up ? (upper != after) : (upper == after)) ? 1 : 0;
    }
    if (bad < best) {
      best = bad;
      best_s = i == 0
                   ? pts.front().first
                   : (i == pts.size() ? pts.back().first : 0.5 * (pts[i - 1].first + pts[i].first));
    }
  }
  return best_s;
}

TEST(RealData, RealStairsRisersStandWhereThePointsChangeLevel) {
  struct Cloud {
    const char* file;
    Vec3 com;
    std::optional<Vec3> origin;
    std::vector<double> treads;  // datasets/README.md
  };
  for (const Cloud& c : {Cloud{"ori_entrance_stairs_06.pcd",
                               {1.6, 0.85, 1.5},
                               Vec3{-0.029, -0.006, 0.988},
                               {0.60, 0.77, 0.94, 1.10, 1.28}}}) {
    const PushPlane plane = PushPlane::make(c.com, {1.0, 0.0, 0.0});
    const PerceptionOptions opt;
    const PerceptionResult r = runPerception(kReal + "/" + c.file, plane, c.origin, opt);
    std::vector<terrain2d::ProfileStep> steps;
    for (const auto& list : r.profile.steps) steps.insert(steps.end(), list.begin(), list.end());
    // Ahead of the CoM the four risers of datasets/README.md, each a vertical segment, 0.3 m apart.
    std::vector<terrain2d::ProfileStep> ahead;
    for (const terrain2d::ProfileStep& st : steps)
      if (st.s > 0.0) ahead.push_back(st);
    ASSERT_EQ(ahead.size(), 4u) << c.file;
    for (std::size_t i = 1; i < ahead.size(); ++i)
      EXPECT_NEAR(ahead[i].s - ahead[i - 1].s, 0.30, 0.03) << c.file;
    for (const terrain2d::ProfileStep& st : steps) {
      const double s_points = separatingS(r, plane, r.half_width, st);
      EXPECT_NEAR(st.s, s_points, 0.01) << c.file << " step at s = " << st.s;
      if (st.s <= 0.0) continue;  // behind the CoM datasets/README.md records no heights
      if (st.s <= 0.0) continue;  // behind the CoM datasets/README.md records no heights
      // Each side of a step is one of the recorded tread heights.
      double da = 1e9, db = 1e9;
      for (double z : c.treads) {
        da = std::min(da, std::fabs(st.z_before - z));
        db = std::min(db, std::fabs(st.z_after - z));
      }
      EXPECT_LE(da, 0.025) << c.file << " step at s = " << st.s << " from " << st.z_before;
      EXPECT_LE(db, 0.025) << c.file << " step at s = " << st.s << " to " << st.z_after;
    }
  }
}

TEST(RealData, GridStairsShowTheirTreadHeights) {
  // A grating seen from above (datasets/README.md: treads near -0.80, -0.56, -0.385, -0.195,
  // -0.02): each height holds a stretch of at least 3 consecutive samples within 2 cm.
  const PushPlane plane = PushPlane::make({-0.2, 0.0, 0.3}, {1.0, 0.0, 0.0});
  const PerceptionResult r =
      runPerception(kReal + "/quadruped_grid_stairs.pcd", plane, std::nullopt, PerceptionOptions{});
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();  // a z-up cloud
  for (double z : {-0.80, -0.56, -0.385, -0.195, -0.02}) {
    std::size_t best = 0;
    for (const auto& run : r.profile.runs) {
      std::size_t n = 0;
      for (const capture::Point2& p : run) {
        n = std::fabs(p.z - z) <= 0.02 ? n + 1 : 0;
        best = std::max(best, n);
      }
    }
    EXPECT_GE(best, 3u) << "tread at " << z;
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

TEST(RealData, DrcWallStandsWholeInTheSlice) {
  // drc_tilted_steps: a wall across the push line at x = 2.613 (the median x of its returns
  // 0.2-1.9 m up within 5 cm of y = 0; 80% of them within x 2.602-2.622), from the ground past
  // 1.8 m (datasets/README.md). A wall is no height field: the surface rules judge it by its
  // vertical plane, and keep it.
  const PushPlane plane = PushPlane::make({1.5, 0.0, 1.0}, {1.0, 0.0, 0.0});
  const PerceptionResult r = runPerception(kReal + "/drc_tilted_steps.pcd", plane,
                                           Vec3{0.248, 0.012, 1.806}, PerceptionOptions{});
  // The profile rises at the wall to the top of the slice (the CoM's height).
  double highest = -1e9;
  for (const auto& run : r.profile.runs)
    for (const capture::Point2& p : run)
      if (std::fabs(p.x + 1.5 - 2.613) < 0.03) highest = std::max(highest, p.z);
  EXPECT_GT(highest, 0.98);
  bool riser = false;
  for (const auto& list : r.profile.steps)
    for (const terrain2d::ProfileStep& st : list)
      riser = riser || (std::fabs(st.s + 1.5 - 2.613) < 0.02 && st.z_after > 0.95);
  EXPECT_TRUE(riser);
  // Of the wall's returns in the corridor below the CoM, few are dropped.
  auto wallCount = [&](const PointCloud& c) {
    std::size_t n = 0;
    for (const Point3f& q : c.points())
      n += std::fabs(q.x - 2.613) < 0.03 && std::fabs(plane.lateral(q.x, q.y)) < 0.1 && q.z > 0.2 &&
           q.z < 1.0;
    return n;
  };
  ASSERT_TRUE(r.cropped && r.dropped);
  const std::size_t kept = wallCount(*r.cropped), dropped = wallCount(*r.dropped);
  EXPECT_GT(kept, 500u);
  EXPECT_LT(dropped, kept / 10) << kept << " kept";
}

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
