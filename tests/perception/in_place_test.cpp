// Clouds read where they lie (perception/io/): binary PCD and the common binary PLY are walked
// in the mapped file, compressed PCD in its decompressed buffer, a frame's transform applied
// as points are read. The first pass (scanCloud), the frame's transform, the dominant plane
// and the whole cloud built on demand must give exactly what the same cloud held in memory
// gives.
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "perception/detail/impl.h"
#include "perception/frames.h"
#include "perception/point_cloud.h"
#include "perception/push_plane.h"
#include "perception/stages.h"

namespace footholds::perception {
namespace {

bool same(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool samePoints(const PointCloud& a, const PointCloud& b) {
  if (a.size() != b.size() || a.width() != b.width() || a.height() != b.height()) return false;
  const std::vector<Point3f> pa = a.points(), pb = b.points();
  for (std::size_t i = 0; i < pa.size(); ++i)
    if (!same(pa[i].x, pb[i].x) || !same(pa[i].y, pb[i].y) || !same(pa[i].z, pb[i].z)) return false;
  return true;
}

/// The same points held in memory (a copy of the whole cloud, built from the source).
PointCloud inMemory(const PointCloud& c) {
  PclCloud::Ptr copy(new PclCloud(c.impl().pcl()));
  return wrap(copy);
}

class InPlace : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/footholds_in_place_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    // An organized scene of a floor and a step in front of a CoM at (0, 0, 1), with NaN
    // pixels, invalid (0, 0, 0) returns and far points, as a depth camera records it.
    cloud_.width = 160, cloud_.height = 120;
    cloud_.is_dense = false;
    cloud_.resize(160 * 120);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    for (std::size_t i = 0; i < cloud_.size(); ++i) {
      const float x = -0.5f + 4.f * static_cast<float>(i % 160) / 160.f;
      const float y = -1.f + 2.f * static_cast<float>(i / 160) / 120.f;
      pcl::PointXYZI& p = cloud_[i];
      p.x = x, p.y = y, p.z = (x > 1.2f ? 0.15f : 0.f) + 0.003f * u(rng);
      p.intensity = static_cast<float>(i);
      if (i % 37 == 5) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
      if (i % 53 == 7) p.x = p.y = p.z = 0.f;
    }
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string dir_;
  pcl::PointCloud<pcl::PointXYZI> cloud_;
};

TEST_F(InPlace, BinaryFilesAreReadWhereTheyLie) {
  pcl::PCDWriter w;
  ASSERT_EQ(w.writeBinary(dir_ + "/b.pcd", cloud_), 0);
  ASSERT_EQ(w.writeBinaryCompressed(dir_ + "/c.pcd", cloud_), 0);
  ASSERT_EQ(w.writeASCII(dir_ + "/a.pcd", cloud_, 9), 0);
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::copyPointCloud(cloud_, xyz);
  pcl::PLYWriter pw;
  ASSERT_EQ(pw.write(dir_ + "/b.ply", xyz, true), 0);
  for (const char* f : {"/b.pcd", "/c.pcd", "/b.ply"}) {
    SCOPED_TRACE(f);
    const LoadedInput in = loadInput(dir_ + f);
    EXPECT_FALSE(in.cloud->impl().cloud) << "the whole cloud was built at load";
    ASSERT_TRUE(in.cloud->impl().source);
  }
  // ASCII is parsed into memory; every form holds the same points.
  const LoadedInput a = loadInput(dir_ + "/a.pcd");
  EXPECT_TRUE(a.cloud->impl().cloud);
  EXPECT_TRUE(samePoints(*a.cloud, *loadInput(dir_ + "/b.pcd").cloud));
  EXPECT_TRUE(samePoints(*a.cloud, *loadInput(dir_ + "/c.pcd").cloud));
}

TEST_F(InPlace, TheCloudOutlivesItsFileAndItsInput) {
  pcl::PCDWriter w;
  const std::string path = dir_ + "/b.pcd";
  ASSERT_EQ(w.writeBinary(path, cloud_), 0);
  std::optional<PointCloud> kept;
  {
    const LoadedInput in = loadInput(path);
    kept = *in.cloud;
  }
  ASSERT_EQ(::unlink(path.c_str()), 0);  // the mapping holds the file's pages
  ASSERT_EQ(kept->size(), cloud_.size());
  for (std::size_t i : {std::size_t{0}, std::size_t{999}, cloud_.size() - 1}) {
    const Point3f p = kept->at(i);
    EXPECT_TRUE(same(p.x, cloud_[i].x) && same(p.y, cloud_[i].y) && same(p.z, cloud_[i].z));
  }
}

TEST_F(InPlace, TheFirstPassAndTheFrameMatchTheCloudInMemory) {
  pcl::PCDWriter w;
  ASSERT_EQ(w.writeBinary(dir_ + "/b.pcd", cloud_), 0);
  const LoadedInput in = loadInput(dir_ + "/b.pcd");
  const PointCloud mapped = *in.cloud, memory = inMemory(mapped);
  ASSERT_FALSE(mapped.impl().cloud);
  ASSERT_TRUE(memory.impl().cloud);
  FilterOptions f;
  f.drop_zero_points = true;
  const PushPlane plane = PushPlane::make({0.0, 0.0, 1.0}, {1.0, 0.2});
  const std::vector<PushPlane> planes{plane, PushPlane::make({0.0, 0.0, 1.0}, {0.3, 1.0})};
  for (const auto& ps : {std::vector<PushPlane>{plane}, planes}) {
    const CloudScan a = scanCloud(mapped, ps, f, 0.25), b = scanCloud(memory, ps, f, 0.25);
    EXPECT_EQ(a.candidates, b.candidates);
    ASSERT_EQ(a.points.size(), b.points.size());
    ASSERT_EQ(a.points.size(), a.candidates.size());
    for (std::size_t i = 0; i < a.points.size(); ++i) {
      const Point3f& p = a.points[i];
      const Point3f q = memory.at(static_cast<std::size_t>(a.candidates[i]));
      EXPECT_TRUE(same(p.x, q.x) && same(p.y, q.y) && same(p.z, q.z));
    }
    EXPECT_GT(a.candidates.size(), 100u);
    EXPECT_EQ(a.finite, b.finite);
    EXPECT_EQ(a.zero_points, b.zero_points);
    EXPECT_GT(a.zero_points, 0u);
    EXPECT_EQ(a.above, b.above);
    EXPECT_EQ(a.below, b.below);
    // The whole filter over the scan: the same corridor, the same points.
    CropRegion region{ps, std::vector<double>(ps.size(), 0.05)};
    FilterCounts ca, cb;
    const PointCloud fa = filterCloud(mapped, region, f, a, &ca, {-1.0, 0.0, 1.5});
    const PointCloud fb = filterCloud(memory, region, f, b, &cb, {-1.0, 0.0, 1.5});
    EXPECT_TRUE(samePoints(fa, fb));
    EXPECT_EQ(ca.flying_pixels, cb.flying_pixels);
    EXPECT_GT(ca.flying_pixels + ca.cropped, 0u);
  }
  // A pose: each point moved as it is read, exactly as R p + t in double rounded to float.
  FrameOptions fr;
  fr.pose = std::array<double, 7>{0.1, -0.2, 0.3, 0.0, 0.0, std::sin(0.2), std::cos(0.2)};
  FrameInfo ia, ib;
  const PointCloud wa = cloudToWorld(mapped, fr, std::nullopt, true, &ia);
  const PointCloud wb = cloudToWorld(memory, fr, std::nullopt, true, &ib);
  EXPECT_EQ(ia.zero_points, ib.zero_points);
  EXPECT_GT(ia.zero_points, 0u);
  EXPECT_TRUE(samePoints(wa, wb));
  EXPECT_EQ(wa.width(), 160u);
  EXPECT_EQ(wa.height(), 120u);
  const auto& R = ia.rotation;
  const auto& t = ia.translation;
  std::size_t nan = 0, wrong = 0;
  for (std::size_t i = 0; i < cloud_.size(); ++i) {
    const pcl::PointXYZI& q = cloud_[i];
    const Point3f p = wa.at(i);
    if (q.x == 0.f && q.y == 0.f && q.z == 0.f) {
      nan += std::isnan(p.x) && std::isnan(p.y) && std::isnan(p.z) ? 1 : 0;
      continue;
    }
    const double x = q.x, y = q.y, z = q.z;
    const auto ex = static_cast<float>(R[0] * x + R[1] * y + R[2] * z + t[0]);
    const auto ey = static_cast<float>(R[3] * x + R[4] * y + R[5] * z + t[1]);
    const auto ez = static_cast<float>(R[6] * x + R[7] * y + R[8] * z + t[2]);
    wrong += same(p.x, ex) && same(p.y, ey) && same(p.z, ez) ? 0 : 1;
  }
  EXPECT_EQ(nan, ia.zero_points);
  EXPECT_EQ(wrong, 0u);
  // The dominant plane from the points where they lie, and from memory; by rank from the
  // first pass's runs of invalid points, the same.
  EXPECT_EQ(dominantPlaneTilt(mapped), dominantPlaneTilt(memory));
  ASSERT_TRUE(dominantPlaneTilt(mapped));
  EXPECT_LT(*dominantPlaneTilt(mapped), 2.0);
  const CloudScan s = scanCloud(mapped, {plane}, f, 0.25);
  ASSERT_TRUE(s.valid.complete);
  EXPECT_EQ(s.valid.count, s.finite);
  EXPECT_GT(s.valid.invalid_runs.size(), 500u);
  EXPECT_EQ(dominantPlaneTilt(mapped, &s.valid), dominantPlaneTilt(mapped));
}

TEST_F(InPlace, TheDominantPlaneByRankPicksTheSamePoints) {
  // Tilted floors and steps with invalid points in runs of every length, few and many: the
  // tilt found from the runs equals the tilt from a pass of its own, which changes with any
  // point picked differently.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  int kept = 0, dropped = 0;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    std::vector<Point3f> pts;
    const float slope = 0.05f * static_cast<float>(trial);
    const std::size_t n = 20000 + 7919 * static_cast<std::size_t>(trial);
    for (std::size_t i = 0; i < n; ++i) {
      const float x = 3.f * u(rng), y = 3.f * u(rng);
      pts.push_back({x, y, slope * x + (x > 1.f ? 0.2f : 0.f) + 0.004f * u(rng)});
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < n;) {  // runs of 1 to 40 invalid points
      const std::size_t len = 1 + rng() % (trial % 2 ? 40 : 3);
      for (std::size_t k = i; k < std::min(n, i + len); ++k)
        pts[k] = rng() % 3 ? Point3f{nan, nan, nan} : Point3f{0.f, 0.f, 0.f};
      i += len + rng() % (trial < 3 ? 400 : 6);
    }
    const PointCloud c(pts);
    FilterOptions f;
    const CloudScan s = scanCloud(c, {PushPlane::make({0.0, 0.0, 1.0}, {1.0, 0.0})}, f, 0.25);
    const std::optional<double> own = dominantPlaneTilt(c);
    ASSERT_TRUE(own);
    EXPECT_NEAR(*own, std::atan(slope) * 180.0 / 3.14159265358979323846, 1.5);
    (s.valid.complete ? kept : dropped) += 1;  // too many runs: a pass of its own
    EXPECT_EQ(dominantPlaneTilt(c, &s.valid), own);
  }
  EXPECT_GE(kept, 3);
  EXPECT_GE(dropped, 1);
}

}  // namespace
}  // namespace footholds::perception
