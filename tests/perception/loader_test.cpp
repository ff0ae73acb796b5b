// Loading recorded files: the formats, and every kind of bad file as one clear input error.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "common/error.h"
#include "perception/point_cloud.h"
#include "perception/stages.h"

namespace footholds::perception {
namespace {

class Loader : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/footholds_loader_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string write(const std::string& name, const std::string& bytes) {
    const std::string p = dir_ + "/" + name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  void expectInputError(const std::string& path, const std::string& fragment) {
    try {
      loadInput(path);
      FAIL() << "expected an error for " << path;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;  // names the file
      EXPECT_NE(what.find(fragment), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  std::string dir_;
};

const char* kAsciiHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
    "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n";

TEST_F(Loader, MapsLoadedInParallelLeaveTheStandardStreamsAsTheyWere) {
  // The OctoMap readers are silenced while they run: two threads reading maps (good and
  // corrupt ones, as batch workers do) must not leave std::cerr or std::cout without their
  // buffers, or with another thread's.
  std::string good = std::string(FOOTHOLDS_REAL_DATA) + "/freiburg_geb079.bt";
  std::string text = "# Octomap OcTree binary file\n#\nid OcTree\nsize 9\nres 0.1\ndata\n";
  text += std::string("\x00\x00", 2);  // a root without children, where 9 nodes are declared
  const std::string corrupt = write("corrupt.bt", text);
  std::streambuf* err = std::cerr.rdbuf();
  std::streambuf* out = std::cout.rdbuf();
  std::vector<std::thread> workers;
  std::atomic<int> loaded{0}, refused{0};
  for (int w = 0; w < 2; ++w)
    workers.emplace_back([&, w] {
      for (int i = 0; i < 30; ++i) try {
          (void)loadInput((i + w) % 2 ? corrupt : good);
          ++loaded;
        } catch (const Error&) {
          ++refused;
        }
    });
  for (std::thread& t : workers) t.join();
  EXPECT_EQ(loaded.load(), 30);
  EXPECT_EQ(refused.load(), 30);
  EXPECT_EQ(std::cerr.rdbuf(), err);
  EXPECT_EQ(std::cout.rdbuf(), out);
  EXPECT_TRUE(std::cerr.good());
}

TEST_F(Loader, AsciiPcdWithExtraFields) {
  const LoadedInput in =
      loadInput(write("a.pcd", std::string(kAsciiHeader) + "1 2 3 9\n4 5 6 9\n7 8 9.5 9\n"));
  EXPECT_EQ(in.format, "pcd");
  ASSERT_TRUE(in.cloud);
  ASSERT_EQ(in.cloud->size(), 3u);
  EXPECT_FLOAT_EQ(in.cloud->at(2).z, 9.5f);
  EXPECT_FLOAT_EQ(in.cloud->at(1).x, 4.f);
}

TEST_F(Loader, BinaryDataThatStartsWithTheBytesDataIsData) {
  // The header ends at the first DATA line: point data whose first bytes spell "DATA" (PCL's
  // own reader throws on it) is read as the floats it holds.
  std::string bytes =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA binary\n";
  const float pts[6] = {0.f, 1.5f, -2.f, 3.f, 4.f, 5.f};
  std::string data(reinterpret_cast<const char*>(pts), sizeof pts);
  data.replace(0, 4, "DATA");
  float x0 = 0.f;
  std::memcpy(&x0, data.data(), 4);
  const LoadedInput in = loadInput(write("data.pcd", bytes + data));
  ASSERT_TRUE(in.cloud);
  ASSERT_EQ(in.cloud->size(), 2u);
  EXPECT_EQ(in.cloud->at(0).x, x0);
  EXPECT_EQ(in.cloud->at(0).y, 1.5f);
  EXPECT_EQ(in.cloud->at(1).z, 5.f);
}

TEST_F(Loader, ACountWithTrailingLettersIsRefused) {
  // "1x" is no count (found by the differential fuzzer: it was read as 1, PCL reads it as 0).
  std::string h = kAsciiHeader;
  h.replace(h.find("COUNT 1 1 1 1"), 13, "COUNT 1 1 1x 1");
  expectInputError(write("c.pcd", h + "1 2 3 9\n4 5 6 9\n7 8 9.5 9\n"), "bad SIZE, TYPE or COUNT");
}

TEST_F(Loader, AnAsciiLineWithANulByteIsRefused) {
  // Found by the differential fuzzer: the line was taken for a blank one and skipped.
  expectInputError(write("n.pcd", std::string(kAsciiHeader) + "1 2 3 9\n" + std::string(1, '\0') +
                                      "4 5 6 9\n7 8 9.5 9\n"),
                   "holds binary bytes");
}

TEST_F(Loader, BinaryPcdRoundTrip) {
  std::vector<Point3f> pts;
  for (int i = 0; i < 1000; ++i) pts.push_back({0.01f * i, -0.5f, 0.001f * i});
  const std::string p = dir_ + "/b.pcd";
  savePcd(PointCloud(pts), p);
  const LoadedInput in = loadInput(p);
  ASSERT_EQ(in.cloud->size(), 1000u);
  EXPECT_FLOAT_EQ(in.cloud->at(999).x, 9.99f);
}

TEST_F(Loader, AsciiPly) {
  const LoadedInput in = loadInput(
      write("c.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 0 0\n1 0 0.5\n0 1 0\n"));
  EXPECT_EQ(in.format, "ply");
  ASSERT_EQ(in.cloud->size(), 3u);
  EXPECT_FLOAT_EQ(in.cloud->at(1).z, 0.5f);
}

TEST_F(Loader, BinaryPlyReadDirectlyEqualsPclsParser) {
  // The same vertices, properties in an odd order among others, an element before them and
  // faces after: binary little-endian (read directly), ascii and a vertex element with a list
  // (both read by PCL's parser).
  const int n = 300;
  std::vector<std::array<float, 3>> xyz;
  for (int i = 0; i < n; ++i)
    xyz.push_back({0.01f * i - 1.3f, std::sin(0.1f * i), 1e-3f * i * i - 7.0f});
  auto header = [&](const std::string& format, bool list) {
    return "ply\nformat " + format + " 1.0\ncomment made by the loader test\nelement camera 1\n" +
           "property float fx\nproperty uchar id\nelement vertex " + std::to_string(n) +
           "\nproperty uchar red\nproperty float z\nproperty double t\nproperty float x\n" +
           (list ? "property list uchar int idx\n" : "") +
           "property float y\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  };
  auto binary = [&](bool list) {
    std::string b = header("binary_little_endian", list);
    auto put = [&b](const auto& v) { b.append(reinterpret_cast<const char*>(&v), sizeof v); };
    put(525.0f), put(static_cast<unsigned char>(3));
    for (int i = 0; i < n; ++i) {
      put(static_cast<unsigned char>(i % 256)), put(xyz[i][2]), put(0.5 * i), put(xyz[i][0]);
      if (list) put(static_cast<unsigned char>(1)), put(i);
      put(xyz[i][1]);
    }
    put(static_cast<unsigned char>(3)), put(0), put(1), put(2);
    return b;
  };
  std::ostringstream a;
  a << header("ascii", false) << "525 3\n";
  a.precision(9);
  for (int i = 0; i < n; ++i)
    a << i % 256 << ' ' << xyz[i][2] << ' ' << 0.5 * i << ' ' << xyz[i][0] << ' ' << xyz[i][1]
      << '\n';
  a << "3 0 1 2\n";
  const LoadedInput direct = loadInput(write("direct.ply", binary(false)));
  const LoadedInput listed = loadInput(write("listed.ply", binary(true)));
  const LoadedInput text = loadInput(write("text.ply", a.str()));
  for (const LoadedInput* in : {&direct, &listed, &text}) {
    ASSERT_EQ(in->cloud->size(), static_cast<std::size_t>(n));
    EXPECT_EQ(in->format, "ply");
    for (int i = 0; i < n; ++i) {
      const Point3f p = in->cloud->at(static_cast<std::size_t>(i));
      ASSERT_EQ(p.x, xyz[i][0]) << i;
      ASSERT_EQ(p.y, xyz[i][1]) << i;
      ASSERT_EQ(p.z, xyz[i][2]) << i;
    }
  }
  // Truncated inside the vertices: an input error either way.
  const std::string b = binary(false);
  expectInputError(write("cut.ply", b.substr(0, b.size() - 2000)), "truncated");
}

TEST_F(Loader, TruncatedBinaryPcd) {
  std::vector<Point3f> pts(5000, Point3f{1.f, 2.f, 3.f});
  const std::string p = dir_ + "/t.pcd";
  savePcd(PointCloud(pts), p);
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  ASSERT_EQ(::truncate(p.c_str(), st.st_size / 2), 0);
  expectInputError(p, "");
}

TEST_F(Loader, TruncatedAndAbsurdPly) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex ";
  const std::string props = "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  expectInputError(write("s.ply", head + "10" + props + "0 0 0\n1 1 1\n"),
                   "declares 10 elements but the file has 2 data lines");
  // An absurd count must fail at once, not allocate for it.
  expectInputError(write("h.ply", head + "99999999999" + props + "0 0 0\n"), "truncated");
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 1000" + props;
  bin += std::string(1200, '\0');
  expectInputError(write("b.ply", bin), "12000 bytes");
  expectInputError(write("x.ply",
                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float a\n"
                         "end_header\n1\n"),
                   "no 'x' field");
}

TEST_F(Loader, WrongPointsCount) {
  std::string h = kAsciiHeader;
  h.replace(h.find("POINTS 3"), 8, "POINTS 9");
  h.replace(h.find("WIDTH 3"), 7, "WIDTH 9");
  expectInputError(write("w.pcd", h + "1 2 3 9\n4 5 6 9\n7 8 9 9\n"), "declares 9 points");
}

TEST_F(Loader, GarbageBytes) {
  std::string junk;
  for (int i = 0; i < 4096; ++i) junk.push_back(static_cast<char>((i * 7919) % 251));
  expectInputError(write("g.pcd", junk), "");
  expectInputError(write("g.ply", junk), "");
  expectInputError(write("g.bt", junk), "OctoMap");
  expectInputError(write("g.ot", junk), "OctoMap");
}

TEST_F(Loader, EmptyCloudAndEmptyFile) {
  std::string h = kAsciiHeader;
  h.replace(h.find("POINTS 3"), 8, "POINTS 0");
  h.replace(h.find("WIDTH 3"), 7, "WIDTH 0");
  expectInputError(write("e.pcd", h), "");
  expectInputError(write("z.pcd", ""), "empty (0 bytes)");
}

TEST_F(Loader, NoXyzFields) {
  expectInputError(write("f.pcd",
                         "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                         "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"),
                   "no 'x' field");
}

TEST_F(Loader, MissingDirectoryAndUnsupported) {
  expectInputError(dir_ + "/missing.pcd", "No such file");
  expectInputError(dir_, "directory");
  expectInputError(write("cloud.xyz", "1 2 3\n"), "unsupported format '.xyz'");
}

TEST_F(Loader, NanOnlyCloudHasNoUsablePoint) {
  const LoadedInput in = loadInput(
      write("n.pcd", std::string(kAsciiHeader) + "nan nan nan 1\nnan 1 2 1\ninf 0 0 1\n"));
  const PushPlane plane = PushPlane::make({0, 0, 1}, {1, 0, 0});
  try {
    filterCloud(*in.cloud, plane, FilterOptions{}, SliceOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_STREQ(e.what(), "the cloud has no finite point");
  }
}

TEST(PushPlaneTest, FramesAndZeroVelocity) {
  const PushPlane p = PushPlane::make({1.0, 2.0, 1.5}, {0.0, 2.0, 0.3});
  EXPECT_DOUBLE_EQ(p.dx(), 0.0);
  EXPECT_DOUBLE_EQ(p.dy(), 1.0);
  EXPECT_DOUBLE_EQ(p.s(1.0, 3.5), 1.5);
  EXPECT_DOUBLE_EQ(p.lateral(0.0, 2.0), 1.0);  // to the left of +y is -x
  EXPECT_DOUBLE_EQ(p.vx(), 2.0);
  const Vec3 w = p.toWorld(0.5, 0.2);
  EXPECT_DOUBLE_EQ(w.y, 2.5);
  try {
    PushPlane::make({0, 0, 1}, {0, 0, -1});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("--direction"), std::string::npos);
  }
  const PushPlane d = PushPlane::make({0, 0, 1}, {0, 0, 0}, std::make_pair(3.0, 4.0));
  EXPECT_DOUBLE_EQ(d.dx(), 0.6);
  EXPECT_DOUBLE_EQ(d.vx(), 0.0);
}

}  // namespace
}  // namespace footholds::perception
