// The PCD and PLY readers (perception/io/: PCD from the format's specification with
// liblzf, PLY with libpcl_io_ply's parser) against PCL's own PCDReader and PLYReader (libpcl_io,
// which the product no longer loads): the same points, bit for bit, the same layout and the
// same viewpoint, on every bundled cloud and on files written by PCL's writers in every data
// encoding, with extra fields of every type around x, y, z, organized layouts and NaNs.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "perception/point_cloud.h"

namespace footholds::perception {
namespace {

/// Same float, bit for bit (NaN payloads included).
bool same(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Our loader against PCL's reader for one file.
void expectSameAsPcl(const std::string& path) {
  SCOPED_TRACE(path);
  const LoadedInput ours = loadInput(path);
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  const bool ply = path.substr(path.size() - 4) == ".ply";
  int rc = -1;
  if (ply) {
    pcl::PLYReader r;
    rc = r.read(path, blob, origin, orientation, version);
  } else {
    pcl::PCDReader r;
    rc = r.read(path, blob, origin, orientation, version);
  }
  ASSERT_GE(rc, 0);
  pcl::PointCloud<pcl::PointXYZ> ref;
  pcl::fromPCLPointCloud2(blob, ref);
  ASSERT_TRUE(ours.cloud);
  ASSERT_EQ(ours.cloud->size(), ref.size());
  EXPECT_EQ(ours.points, ref.size());
  EXPECT_EQ(ours.cloud->width(), ref.width);
  EXPECT_EQ(ours.cloud->height(), ref.height);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const Point3f p = ours.cloud->at(i);
    differ += same(p.x, ref[i].x) && same(p.y, ref[i].y) && same(p.z, ref[i].z) ? 0 : 1;
  }
  EXPECT_EQ(differ, 0u) << "points that differ from PCL's reader";
  // Read a chunk at a time (where binary data lies in the file) and as a whole: the same.
  const std::vector<Point3f> all = ours.cloud->points();
  std::vector<Point3f> chunk(1000);
  std::size_t differ_all = 0, differ_chunk = 0;
  for (std::size_t from = 0, n; (n = ours.cloud->copy(from, chunk.size(), chunk.data())) > 0;
       from += n)
    for (std::size_t i = 0; i < n; ++i) {
      const auto& r = ref[from + i];
      differ_chunk +=
          same(chunk[i].x, r.x) && same(chunk[i].y, r.y) && same(chunk[i].z, r.z) ? 0 : 1;
      const Point3f& a = all[from + i];
      differ_all += same(a.x, r.x) && same(a.y, r.y) && same(a.z, r.z) ? 0 : 1;
    }
  EXPECT_EQ(all.size(), ref.size());
  EXPECT_EQ(differ_chunk, 0u) << "points read a chunk at a time that differ";
  EXPECT_EQ(differ_all, 0u) << "points read as a whole that differ";
  if (!ply) {
    ASSERT_TRUE(ours.viewpoint);
    const auto& v = *ours.viewpoint;
    EXPECT_EQ(v[0], origin[0]);
    EXPECT_EQ(v[1], origin[1]);
    EXPECT_EQ(v[2], origin[2]);
    EXPECT_EQ(v[3], orientation.x());
    EXPECT_EQ(v[4], orientation.y());
    EXPECT_EQ(v[5], orientation.z());
    EXPECT_EQ(v[6], orientation.w());
  }
}

TEST(ReaderEquivalence, EveryBundledCloud) {
  for (const char* f :
       {"ori_entrance_stairs_06.pcd", "drc_tilted_steps.pcd", "drc_cinder_blocks_close.pcd",
        "quadruped_grid_stairs.pcd", "kinect_stairs_0000.pcd"})
    expectSameAsPcl(std::string(FOOTHOLDS_REAL_DATA) + "/" + f);
}

class WrittenByPcl : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/footholds_readers_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string dir_;
};

/// Random points with some NaN ones, organized w x h.
template <typename Point>
pcl::PointCloud<Point> randomCloud(std::uint32_t w, std::uint32_t h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.f, 50.f);
  pcl::PointCloud<Point> c;
  c.width = w;
  c.height = h;
  c.is_dense = false;
  c.resize(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < c.size(); ++i) {
    Point& p = c[i];
    p.x = u(rng), p.y = u(rng), p.z = u(rng);
    if (i % 17 == 3) p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
  }
  c.sensor_origin_ = Eigen::Vector4f(0.25f, -1.5f, 0.75f, 0.f);
  c.sensor_orientation_ = Eigen::Quaternionf(0.9f, 0.1f, -0.3f, 0.2f).normalized();
  return c;
}

TEST_F(WrittenByPcl, PcdInEveryEncodingAndWithOtherFields) {
  int n = 0;
  auto all = [&](const auto& cloud) {
    pcl::PCDWriter w;
    const std::string base = dir_ + "/c" + std::to_string(n++);
    ASSERT_EQ(w.writeASCII(base + "a.pcd", cloud, 9), 0);
    ASSERT_EQ(w.writeBinary(base + "b.pcd", cloud), 0);
    ASSERT_EQ(w.writeBinaryCompressed(base + "c.pcd", cloud), 0);
    for (const char* e : {"a.pcd", "b.pcd", "c.pcd"}) expectSameAsPcl(base + e);
  };
  all(randomCloud<pcl::PointXYZ>(1000, 1, 1));
  all(randomCloud<pcl::PointXYZ>(64, 48, 2));           // organized
  all(randomCloud<pcl::PointXYZI>(500, 1, 3));          // x y z intensity (with padding)
  all(randomCloud<pcl::PointXYZRGBNormal>(40, 30, 4));  // rgb, normals, curvature
  all(randomCloud<pcl::PointNormal>(300, 1, 5));
  // Fields before x, y, z and of other types and counts: a PCLPointCloud2 written directly.
  pcl::PCLPointCloud2 blob;
  auto field = [&](const char* name, std::uint8_t type, std::uint32_t count, std::uint32_t off) {
    pcl::PCLPointField f;
    f.name = name, f.datatype = type, f.count = count, f.offset = off;
    blob.fields.push_back(f);
  };
  field("ring", pcl::PCLPointField::UINT16, 1, 0);
  field("t", pcl::PCLPointField::FLOAT64, 1, 2);
  field("x", pcl::PCLPointField::FLOAT32, 1, 10);
  field("flags", pcl::PCLPointField::INT8, 3, 14);
  field("y", pcl::PCLPointField::FLOAT32, 1, 17);
  field("z", pcl::PCLPointField::FLOAT32, 1, 21);
  field("id", pcl::PCLPointField::UINT32, 1, 25);
  blob.point_step = 29;
  blob.width = 777;
  blob.height = 1;
  blob.row_step = blob.point_step * blob.width;
  blob.data.resize(blob.row_step);
  std::mt19937 rng(6);
  for (auto& b : blob.data) b = static_cast<std::uint8_t>(rng());
  for (std::uint32_t i = 0; i < blob.width; ++i)
    for (std::uint32_t off : {10u, 17u, 21u}) {  // finite coordinates where x, y, z are
      const float v = static_cast<float>(i) * 0.37f - static_cast<float>(off);
      std::memcpy(&blob.data[i * blob.point_step + off], &v, 4);
    }
  pcl::PCDWriter w;
  const Eigen::Vector4f o(1.f, 2.f, 3.f, 0.f);
  const Eigen::Quaternionf q(0.5f, 0.5f, 0.5f, 0.5f);
  ASSERT_EQ(w.writeASCII(dir_ + "/mixed_a.pcd", blob, o, q, 9), 0);
  ASSERT_EQ(w.writeBinary(dir_ + "/mixed_b.pcd", blob, o, q), 0);
  ASSERT_EQ(w.writeBinaryCompressed(dir_ + "/mixed_c.pcd", blob, o, q), 0);
  for (const char* e : {"/mixed_a.pcd", "/mixed_b.pcd", "/mixed_c.pcd"}) expectSameAsPcl(dir_ + e);
}

TEST_F(WrittenByPcl, PlyAsciiAndBinary) {
  pcl::PLYWriter w;
  const auto xyz = randomCloud<pcl::PointXYZ>(800, 1, 7);
  const auto rich = randomCloud<pcl::PointXYZRGBNormal>(600, 1, 8);
  ASSERT_EQ(w.write(dir_ + "/a.ply", xyz, false), 0);
  ASSERT_EQ(w.write(dir_ + "/b.ply", xyz, true), 0);
  ASSERT_EQ(w.write(dir_ + "/ra.ply", rich, false), 0);
  ASSERT_EQ(w.write(dir_ + "/rb.ply", rich, true), 0);
  for (const char* e : {"/a.ply", "/b.ply", "/ra.ply", "/rb.ply"}) expectSameAsPcl(dir_ + e);
}

}  // namespace
}  // namespace footholds::perception
