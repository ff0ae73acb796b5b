// Profiles of synthetic scenes (datasets/scenes.h) against their exact profile, at several
// yaws of the push direction; gaps where the camera saw no ground.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "datasets/scenes.h"
#include "perception/stages.h"

namespace footholds::perception {
namespace {

using datasets::DepthCamera;
using datasets::Placement;
using datasets::Scene;

struct Sliced {
  terrain2d::HeightProfile profile;
  FilterCounts counts;
  bool ray_cast = false;
};

Sliced slice(const Scene& scene, const DepthCamera& cam, const Placement& place,
             const PerceptionOptions& opt = {}) {
  const PointCloud cloud(datasets::renderDepth(scene, cam, place));
  const Vec3 com = place.toWorld(0.0, 0.0, scene.com_height);
  const auto dir = place.direction();
  const PushPlane plane = PushPlane::make(com, {dir.first, dir.second, 0.0});
  Sliced out;
  const PointCloud f = filterCloud(cloud, plane, opt.filter, opt.slice, &out.counts);
  const Vec3 origin = place.toWorld(cam.x, cam.y, cam.z);
  const RayClip clip{&plane, &opt.filter, &opt.slice};
  const OccupancyMap map =
      buildOccupancyMap(f, origin, opt.octomap, &out.ray_cast, opt.filter.crop ? &clip : nullptr);
  out.profile = sliceProfile(map, &f, plane, opt.filter, opt.slice);
  return out;
}

double nearestStep(const Scene& scene, double s) {
  double d = 1e9;
  for (double x : scene.steps_x) d = std::min(d, std::fabs(s - x));
  return d;
}

/// Errors of samples against h(s, 0), away from steps (where a bin mixes two heights).
std::vector<double> errors(const Scene& scene, const terrain2d::HeightProfile& p, double skip) {
  std::vector<double> e;
  for (const auto& run : p.runs) {
    for (const capture::Point2& q : run) {
      EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.z));
      const double h = scene.height(q.x, 0.0);
      if (std::isnan(h) || nearestStep(scene, q.x) < skip) continue;
      e.push_back(std::fabs(q.z - h));
    }
  }
  return e;
}

class SyntheticProfile : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(SyntheticProfile, MatchesTheExactProfileWithinOneVoxelPlusNoise) {
  const auto [name, yaw] = GetParam();
  const Scene scene = datasets::makeScene(name);
  DepthCamera cam;
  cam.seed = 17;
  const Placement place{yaw, 0.4, -0.3};
  const PerceptionOptions opt;
  const Sliced r = slice(scene, cam, place, opt);
  EXPECT_TRUE(r.ray_cast);
  ASSERT_FALSE(r.profile.runs.empty());
  const double res = opt.octomap.resolution;
  const double tol = res + 3.0 * cam.range_noise;
  const std::vector<double> e = errors(scene, r.profile, opt.slice.step + res);
  ASSERT_GT(e.size(), 40u);
  for (double v : e) EXPECT_LE(v, tol) << name << " yaw " << yaw;
  // Samples increase in s within a run; a wider gap than max_gap inside a run only spans a
  // measured step.
  ASSERT_EQ(r.profile.steps.size(), r.profile.runs.size());
  for (std::size_t i = 0; i < r.profile.runs.size(); ++i) {
    const auto& run = r.profile.runs[i];
    for (std::size_t j = 1; j < run.size(); ++j) {
      EXPECT_GT(run[j].x, run[j - 1].x);
      bool across_step = false;
      for (const auto& st : r.profile.steps[i])
        across_step = across_step || (st.s > run[j - 1].x && st.s < run[j].x);
      // A run's ends placed from the points (a riser it ends at, a measured edge) may lie
      // farther from its last bin.
      const bool measured_end = (j == 1 && r.profile.end_uncertainty[i][0] > 0.0) ||
                                (j + 1 == run.size() && r.profile.end_uncertainty[i][1] > 0.0);
      across_step = across_step || measured_end;
      if (!across_step)
        EXPECT_LE(run[j].x - run[j - 1].x, opt.slice.max_gap + 1e-9)
            << name << " yaw " << yaw << ": samples at " << run[j - 1].x << " and " << run[j].x
            << " (z " << run[j - 1].z << ", " << run[j].z << "), " << r.profile.steps[i].size()
            << " steps in the run";
    }
    // Runs split where observed bins are more than max_gap apart (their ends then placed
    // from the points, up to halfway into the gap) or at a step with a hidden far side: they
    // never overlap.
    if (i > 0) EXPECT_GT(run.front().x, r.profile.runs[i - 1].back().x) << name << " run " << i;
  }
  // Where the camera sees the ground well (0.4 to 2.4 m ahead), it is covered, in the
  // scenes without shadows (stairs down, the ditch and the blocks hide ground behind edges).
  if (name == "flat" || name == "stairs_up" || name == "ramp") {
    int covered = 0, total = 0;
    for (double s = 0.45; s < 2.4; s += 0.02, ++total) {
      bool hit = false;
      for (const auto& run : r.profile.runs)
        for (const capture::Point2& q : run) hit = hit || std::fabs(q.x - s) <= 0.011;
      for (const auto& steps : r.profile.steps)  // a step's s is terrain too
        for (const auto& st : steps) hit = hit || std::fabs(st.s - s) <= 0.011;
      covered += hit;
    }
    // (The bin next to a riser is dropped when no point lies a centimetre clear of it.)
    EXPECT_GE(covered, total * 92 / 100) << name << " yaw " << yaw;
  }
}

INSTANTIATE_TEST_SUITE_P(ScenesAndYaws, SyntheticProfile,
                         ::testing::Combine(::testing::Values("flat", "stairs_up", "stairs_down",
                                                              "ramp", "ditch", "blocks"),
                                            ::testing::Values(0.0, 30.0, 137.0, -100.0)),
                         [](const auto& info) {
                           std::string yaw =
                               std::to_string(static_cast<int>(std::get<1>(info.param)));
                           for (char& c : yaw)
                             if (c == '-') c = 'm';
                           return std::get<0>(info.param) + "_yaw" + yaw;
                         });

TEST(SyntheticGaps, TheDitchBottomIsNeverSeen) {
  // The camera (1.3 m high) sees the far wall of the 0.4 m deep ditch, not its bottom.
  const Scene scene = datasets::makeScene("ditch");
  const Sliced r = slice(scene, DepthCamera{}, Placement{25.0, 0.0, 0.0});
  bool split = false;
  for (std::size_t i = 0; i < r.profile.runs.size(); ++i) {
    for (const capture::Point2& q : r.profile.runs[i]) {
      EXPECT_FALSE(q.x > 2.04 && q.x < 2.46) << "a sample inside the ditch at " << q.x;
    }
    if (i > 0 && r.profile.runs[i - 1].back().x <= 2.04 && r.profile.runs[i].front().x >= 2.46)
      split = true;
  }
  EXPECT_TRUE(split) << "the profile must split at the ditch";
}

TEST(SyntheticGaps, StairsDownHideTheNearPartOfEachTread) {
  const Scene scene = datasets::makeScene("stairs_down");
  const DepthCamera cam;
  const Sliced r = slice(scene, cam, Placement{-60.0, 1.0, 2.0});
  for (int i = 0; i < 3; ++i) {
    const double edge = 1.2 + 0.3 * i;
    const double h_edge = -0.15 * i;
    // The edge's shadow on the next tread, 0.15 m lower.
    const double shadow = 0.15 * (edge - cam.x) / (cam.z - h_edge);
    ASSERT_GT(shadow, 0.1);
    bool gap = false;
    for (std::size_t k = 1; k < r.profile.runs.size(); ++k) {
      const double a = r.profile.runs[k - 1].back().x, b = r.profile.runs[k].front().x;
      gap = gap || (a <= edge + 0.03 && b >= edge + 0.8 * shadow);
    }
    EXPECT_TRUE(gap) << "no gap after the edge at " << edge;
  }
}

TEST(SyntheticOutliers, OutlierRemovalKeepsTheProfileOnTheGround) {
  const Scene scene = datasets::makeScene("stairs_up");
  DepthCamera cam;
  cam.outlier_fraction = 0.01;
  cam.seed = 5;
  const PerceptionOptions opt;
  const Sliced r = slice(scene, cam, Placement{10.0, 0.0, 0.0}, opt);
  EXPECT_LT(r.counts.inliers, r.counts.voxelized);  // statistical outlier removal removed some
  const std::vector<double> e = errors(scene, r.profile, opt.slice.step + opt.octomap.resolution);
  ASSERT_GT(e.size(), 60u);
  const double tol = opt.octomap.resolution + 3.0 * cam.range_noise;
  std::size_t within = 0;
  for (double v : e) {
    within += v <= tol;
    EXPECT_LE(v, 0.1);
  }
  EXPECT_GE(within, e.size() * 99 / 100);
}

TEST(SyntheticCrop, CroppingLeavesTheProfileUnchanged) {
  // Within one scan OctoMap lets endpoints win over free space, so the occupied voxels of the
  // strip are the same whether or not the points far from it are fused: the profile is
  // the same. (Statistical outlier removal and the surface rules are off here: the former's
  // threshold and the latter's estimate of the sensor's angular resolution come from the
  // statistics of the whole population, which the crop changes.)
  for (const char* name : {"blocks", "stairs_up"}) {
    const Scene scene = datasets::makeScene(name);
    const Placement place{45.0, 0.0, 0.0};
    PerceptionOptions cropped, whole;
    cropped.filter.outlier_neighbors = 0;
    whole.filter.outlier_neighbors = 0;
    cropped.filter.surfaces.enabled = whole.filter.surfaces.enabled = false;
    whole.filter.crop = false;
    const Sliced a = slice(scene, DepthCamera{}, place, cropped);
    const Sliced b = slice(scene, DepthCamera{}, place, whole);
    EXPECT_LT(a.counts.cropped * 5, b.counts.cropped);
    ASSERT_EQ(a.profile.runs.size(), b.profile.runs.size()) << name;
    std::size_t compared = 0;
    for (std::size_t i = 0; i < a.profile.runs.size(); ++i) {
      ASSERT_EQ(a.profile.runs[i].size(), b.profile.runs[i].size());
      for (std::size_t j = 0; j < a.profile.runs[i].size(); ++j) {
        EXPECT_EQ(a.profile.runs[i][j].x, b.profile.runs[i][j].x);
        // (float rounding: PCL's voxel grid sums a leaf's points in a cloud-dependent order)
        EXPECT_NEAR(a.profile.runs[i][j].z, b.profile.runs[i][j].z, 1e-5);
        ++compared;
      }
    }
    EXPECT_GT(compared, 60u);
  }
}

TEST(SyntheticCrop, WithOutlierRemovalSharedSamplesAgree) {
  const Scene scene = datasets::makeScene("stairs_up");
  const Placement place{-30.0, 0.0, 0.0};
  // (The surface rules off: their estimate of the sensor's angular resolution comes from
  // the population, which the crop changes, as the outlier removal's threshold does.)
  PerceptionOptions cropped, whole;
  cropped.filter.surfaces.enabled = whole.filter.surfaces.enabled = false;
  whole.filter.crop = false;
  const Sliced a = slice(scene, DepthCamera{}, place, cropped);
  const Sliced b = slice(scene, DepthCamera{}, place, whole);
  std::map<long, double> zb;
  for (const auto& run : b.profile.runs)
    for (const capture::Point2& q : run) zb[std::lround(q.x / 0.02)] = q.z;
  std::size_t shared = 0, total = 0;
  for (const auto& run : a.profile.runs)
    for (const capture::Point2& q : run) {
      ++total;
      const auto it = zb.find(std::lround(q.x / 0.02));
      if (it == zb.end()) continue;
      ++shared;
      EXPECT_NEAR(q.z, it->second, 0.02) << q.x;
    }
  EXPECT_GE(shared, total * 9 / 10);
}

}  // namespace
}  // namespace footholds::perception

namespace footholds::perception {
namespace {

TEST(FreeSpace, CountedIsTheCarvedMapWithoutItsFreeCells) {
  // The free space a run only slices is counted, not kept: the same leaves (free and
  // occupied) as the carved map, the same occupied voxels in the same order, the same
  // profile; and a scan fused after another is carved (it changes what the first saw).
  const Scene scene = datasets::makeScene("stairs_up");
  DepthCamera cam;
  cam.seed = 5;
  for (double yaw : {0.0, 25.0, 130.0}) {
    SCOPED_TRACE(yaw);
    const Placement place{yaw, 0.2, -0.1};
    const PointCloud cloud(datasets::renderDepth(scene, cam, place));
    const Vec3 com = place.toWorld(0.0, 0.0, scene.com_height);
    const auto dir = place.direction();
    const PushPlane plane = PushPlane::make(com, {dir.first, dir.second, 0.0});
    const PerceptionOptions opt;
    const PointCloud f = filterCloud(cloud, plane, opt.filter, opt.slice);
    const Vec3 origin = place.toWorld(cam.x, cam.y, cam.z);
    const RayClip clip{&plane, &opt.filter, &opt.slice};
    bool ray_a = false, ray_b = false;
    std::size_t leaves_a = 0, leaves_b = 0;
    const OccupancyMap carved =
        buildOccupancyMap(f, origin, opt.octomap, &ray_a, &clip, FreeSpace::kCarve, &leaves_a);
    const OccupancyMap counted =
        buildOccupancyMap(f, origin, opt.octomap, &ray_b, &clip, FreeSpace::kCount, &leaves_b);
    EXPECT_TRUE(ray_a && ray_b);
    EXPECT_EQ(leaves_a, carved.leafCount());
    EXPECT_EQ(leaves_b, leaves_a);
    EXPECT_LT(counted.leafCount(), leaves_a / 2);  // the free cells are most of the map
    const OccupiedLeaves la = occupiedLeaves(carved), lb = occupiedLeaves(counted);
    ASSERT_EQ(la.leaves.size(), lb.leaves.size());
    ASSERT_EQ(lb.leaves.size(), counted.leafCount());  // nothing but occupied voxels
    for (std::size_t i = 0; i < la.leaves.size(); ++i) {
      EXPECT_EQ(la.leaves[i].x, lb.leaves[i].x);
      EXPECT_EQ(la.leaves[i].y, lb.leaves[i].y);
      EXPECT_EQ(la.leaves[i].z, lb.leaves[i].z);
    }
    const terrain2d::HeightProfile pa = sliceProfile(carved, &f, plane, opt.filter, opt.slice);
    const terrain2d::HeightProfile pb = sliceProfile(counted, &f, plane, opt.filter, opt.slice);
    ASSERT_EQ(pa.runs.size(), pb.runs.size());
    for (std::size_t r = 0; r < pa.runs.size(); ++r) {
      ASSERT_EQ(pa.runs[r].size(), pb.runs[r].size());
      for (std::size_t k = 0; k < pa.runs[r].size(); ++k) {
        EXPECT_EQ(pa.runs[r][k].x, pb.runs[r][k].x);
        EXPECT_EQ(pa.runs[r][k].z, pb.runs[r][k].z);
      }
    }
    // Two scans: carved whatever is asked.
    std::size_t two_a = 0, two_b = 0;
    const std::vector<Scan> scans{{&f, origin}, {&f, Vec3{origin.x, origin.y, origin.z + 0.3}}};
    const OccupancyMap fa =
        buildOccupancyMap(scans, opt.octomap, nullptr, &clip, FreeSpace::kCarve, &two_a);
    const OccupancyMap fb =
        buildOccupancyMap(scans, opt.octomap, nullptr, &clip, FreeSpace::kCount, &two_b);
    EXPECT_EQ(two_a, two_b);
    EXPECT_EQ(fb.leafCount(), fa.leafCount());
  }
}

}  // namespace
}  // namespace footholds::perception
