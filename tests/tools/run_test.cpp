// `footholds run` end to end, through the binary: the foothold map against the schema, the
// cloud and the capture command; the images against the map; bad input.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "perception/point_cloud.h"
#include "test_support.h"

namespace {

using footholds::testing::absentOrEmpty;
using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;

using nlohmann::json;

const std::string kReal = FOOTHOLDS_REAL_DATA;

class Run : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds_run_"); }
  void TearDown() override { removeTree(dir_); }

  using Outcome = footholds::testing::CliRun;
  Outcome cli(const std::string& args) { return runFootholds(args, dir_); }

  /// Runs and checks everything a map must satisfy; returns it.
  json runAndCheck(const std::string& cloud, const std::string& flags, int width = 1280,
                   int height = 720) {
    const std::string out = dir_ + "/out";
    std::string cfg;
    if (width != 1280 || height != 720) {
      cfg = dir_ + "/report.yaml";
      std::ofstream(cfg) << "report: {width: " << width << ", height: " << height << "}\n";
      cfg = " --config " + cfg;
    }
    const Outcome r = cli("run " + cloud + " " + flags + cfg + " --out " + out);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.err.rfind("footholds: run: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one summary line: " << r.err;
    const json m = json::parse(slurp(out + "/footholds.json"));
    checkSchema(m);
    checkAgainstCaptureCommand(m);
    checkImages(m, out, width, height);
    return m;
  }

  static void checkSchema(const json& m) {
    EXPECT_EQ(m["schema"], "footholds.map/1");
    for (const char* k : {"input", "push_plane", "terrain", "capture", "timings_ms"})
      ASSERT_TRUE(m.contains(k)) << k;
    EXPECT_TRUE(m["input"]["cloud"].is_string());
    EXPECT_TRUE(m["input"]["points"].is_number_unsigned());
    EXPECT_TRUE(m["input"]["points_used"].is_number_unsigned());
    for (const char* k : {"com", "velocity", "direction"}) EXPECT_EQ(m["push_plane"][k].size(), 3u);
    for (const char* k : {"load", "filter", "octomap", "slice", "simplify", "capture", "report"})
      EXPECT_GE(m["timings_ms"][k].get<double>(), 0.0) << k;
    const json& c = m["capture"];
    EXPECT_EQ(c["schema"], "footholds.capture/1");
    int feasible = 0;
    for (const json& cand : c["candidates"]) {
      for (const char* k : {"x", "z", "a", "b", "com_height"})
        EXPECT_TRUE(cand[k].is_number()) << k;
      EXPECT_EQ(cand["world"].size(), 3u);
      EXPECT_EQ(cand["feasible"].get<bool>(), cand["violations"].empty());
      feasible += cand["feasible"].get<bool>();
    }
    EXPECT_EQ(c["summary"]["candidates"], c["candidates"].size());
    EXPECT_EQ(c["summary"]["feasible"], feasible);
    // Plane and world agree: world = com + s d, z.
    const json& p = m["push_plane"];
    for (const json& cand : c["candidates"]) {
      const double s = cand["x"];
      EXPECT_NEAR(cand["world"][0].get<double>(),
                  p["com"][0].get<double>() + s * p["direction"][0].get<double>(), 1e-9);
      EXPECT_NEAR(cand["world"][1].get<double>(),
                  p["com"][1].get<double>() + s * p["direction"][1].get<double>(), 1e-9);
      EXPECT_DOUBLE_EQ(cand["world"][2].get<double>(), cand["z"].get<double>());
    }
  }

  /// The same candidates come out of `footholds capture` on the map's terrain and state.
  void checkAgainstCaptureCommand(const json& m) {
    const json& c = m["capture"];
    json problem = {
        {"gravity", c["gravity"]},       {"state", c["state"]},
        {"terrain", m["terrain"]},       {"vertex_uncertainty", m["vertex_uncertainty"]},
        {"resolution", c["resolution"]}, {"limits", c["limits"]},
        {"method", c["method"]}};
    const std::string path = dir_ + "/problem.json";
    std::ofstream(path) << problem.dump();
    const Outcome r = cli("capture " + path);
    ASSERT_EQ(r.code, 0) << r.err;
    const json d = json::parse(r.out);
    ASSERT_EQ(d["candidates"].size(), c["candidates"].size());
    for (std::size_t i = 0; i < d["candidates"].size(); ++i) {
      const json& a = d["candidates"][i];
      const json& b = c["candidates"][i];
      for (const char* k :
           {"x", "z", "a", "b", "com_height", "polyline", "segment", "feasible", "violations"})
        EXPECT_EQ(a[k], b[k]) << k << " of candidate " << i;
    }
    EXPECT_EQ(d["straight_path"], c["straight_path"]);
  }

  static void checkImages(const json& m, const std::string& out, int width, int height) {
    const cv::Mat side = cv::imread(out + "/report.png", cv::IMREAD_COLOR);
    const cv::Mat top = cv::imread(out + "/topdown.png", cv::IMREAD_COLOR);
    ASSERT_FALSE(side.empty());
    ASSERT_FALSE(top.empty());
    EXPECT_EQ(side.cols, width);
    EXPECT_EQ(side.rows, height);
    EXPECT_EQ(top.cols, width);
    EXPECT_EQ(top.rows, height);
    const json& sv = m["report"]["side_view"];
    const json& tv = m["report"]["top_view"];
    const json& cands = m["capture"]["candidates"];
    auto pixel = [](const json& view, double a, double b) {
      const double k = view["px_per_m"];
      return cv::Point(static_cast<int>(std::lround(view["origin_px"][0].get<double>() + k * a)),
                       static_cast<int>(std::lround(view["origin_px"][1].get<double>() - k * b)));
    };
    auto colour = [](const cv::Mat& img, cv::Point p) {
      const cv::Vec3b c = img.at<cv::Vec3b>(p.y, p.x);
      return std::string(
          c == cv::Vec3b(0, 0, 255) ? "red" : (c == cv::Vec3b(255, 0, 0) ? "blue" : "other"));
    };
    int red = 0, blue = 0;
    for (const json& c : cands) {
      const bool feasible = c["feasible"];
      const cv::Point ps = pixel(sv, c["x"], c["z"]);
      const cv::Point pt = pixel(tv, c["world"][0], c["world"][1]);
      if (feasible) {
        EXPECT_EQ(colour(side, ps), "red") << "feasible foothold at s = " << c["x"];
        EXPECT_EQ(colour(top, pt), "red");
        ++red;
        continue;
      }
      // An infeasible dot may lie under a feasible neighbour's (drawn on top): check it
      // wherever no feasible dot is within two radii.
      auto nearFeasible = [&](const json& view, cv::Point p, bool world, double radius) {
        for (const json& o : cands) {
          if (!o["feasible"].get<bool>()) continue;
          const cv::Point q =
              world ? pixel(view, o["world"][0], o["world"][1]) : pixel(view, o["x"], o["z"]);
          if (cv::norm(q - p) < radius) return true;
        }
        return false;
      };
      if (!nearFeasible(sv, ps, false, 9))
        EXPECT_EQ(colour(side, ps), "blue") << "infeasible at s = " << c["x"];
      if (!nearFeasible(tv, pt, true, 7)) EXPECT_EQ(colour(top, pt), "blue");
      ++blue;
    }
    EXPECT_GT(red + blue, 0);
  }

  /// Footholds lie on the recorded surface: every feasible one within 2 cm of a cloud point,
  /// and 90% of all candidates (capture points on the steep segments the profile draws
  /// across a riser, or between a lidar's rows, can lie a little further).
  static void checkOnTheCloud(const json& m, const std::string& cloud) {
    const auto in = footholds::perception::loadInput(cloud);
    const auto pts = in.cloud->points();
    std::size_t near = 0, n = 0;
    std::vector<double> d;
    for (const json& c : m["capture"]["candidates"]) {
      const double x = c["world"][0], y = c["world"][1], z = c["world"][2];
      double best = 1e9;
      for (const auto& p : pts) best = std::min(best, std::hypot(p.x - x, p.y - y, p.z - z));
      if (c["feasible"].get<bool>())
        EXPECT_LT(best, 0.02) << "feasible foothold at (" << x << ", " << y << ", " << z << ")";
      near += best < 0.02;
      ++n;
      d.push_back(best);
    }
    ASSERT_GT(n, 0u);
    EXPECT_GE(near, n * 9 / 10);
    std::sort(d.begin(), d.end());
    EXPECT_LT(d[d.size() / 2], 0.01);  // the median candidate
  }

  std::string dir_;
};

TEST_F(Run, RealStairs) {
  const std::string cloud = kReal + "/ori_entrance_stairs_06.pcd";
  const json m =
      runAndCheck(cloud, "--com 1.6,0.85,1.5 --vel 1.2,0,0 --sensor-origin -0.029,-0.006,0.988");
  EXPECT_EQ(m["input"]["points"], 107772);
  EXPECT_GT(m["capture"]["summary"]["feasible"].get<int>(), 0);
  EXPECT_LT(m["capture"]["summary"]["feasible"].get<int>(),
            m["capture"]["summary"]["candidates"].get<int>());
  checkOnTheCloud(m, cloud);
}

TEST_F(Run, FarReturnsKeepTheTopViewReadableAndChangeNothingElse) {
  // The real stairs plus a few returns 1e10 to 1e21 m away (a glitch, a reflection): the run
  // takes its usual time (the axes once looped over every tick of 1e21 m), its footholds are
  // those without them, and the top view still maps the stairs at their usual scale.
  const std::string stairs = kReal + "/ori_entrance_stairs_06.pcd";
  const std::string flags = "--com 1.6,0.85,1.5 --vel 1.2,0,0 --sensor-origin -0.029,-0.006,0.988";
  const json plain = runAndCheck(stairs, flags);
  std::vector<footholds::perception::Point3f> pts =
      footholds::perception::loadInput(stairs).cloud->points();
  for (const footholds::perception::Point3f& p : {footholds::perception::Point3f{1e10f, 0.f, 0.f},
                                                  {1e21f, 0.f, 0.f},
                                                  {-1e15f, 3e12f, 2.f},
                                                  {0.f, -1e20f, -1e19f}})
    pts.push_back(p);
  const std::string far = dir_ + "/far.pcd";
  footholds::perception::savePcd(footholds::perception::PointCloud(pts), far);
  const auto t0 = std::chrono::steady_clock::now();
  const json m = runAndCheck(far, flags);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  EXPECT_EQ(m["capture"]["candidates"], plain["capture"]["candidates"]);
  EXPECT_EQ(m["terrain"], plain["terrain"]);
  const double k = m["report"]["top_view"]["px_per_m"],
               k0 = plain["report"]["top_view"]["px_per_m"];
  EXPECT_NEAR(k, k0, 0.02 * k0);
}

TEST_F(Run, TheReadersAndTheHeapChangeNoResult) {
  // A binary cloud read where it lies in the file, moved by a pose as it is read, with the
  // heap on huge pages or left alone: the same map and the same images, byte for byte.
  const std::string cloud = kReal + "/drc_tilted_steps.pcd";
  const std::string flags =
      " --com 0.8,0,1.0 --vel 1.5,0,0 --sensor-origin 0.248,0.012,1.806 --pose 0,0,0,0,0,0,1 ";
  auto mapOf = [&](const std::string& out) {
    json m = json::parse(slurp(out + "/footholds.json"));
    m.erase("timings_ms");
    return m;
  };
  const Outcome a = cli("run " + cloud + flags + "-q --out " + dir_ + "/a");
  ASSERT_EQ(a.code, 0) << a.err;
  const Outcome b = runFootholds("run " + cloud + flags + "-q --out " + dir_ + "/b", dir_,
                                 "FOOTHOLDS_HUGE_PAGES=0 ");
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(mapOf(dir_ + "/a"), mapOf(dir_ + "/b"));
  for (const char* png : {"/report.png", "/topdown.png"})
    EXPECT_EQ(slurp(dir_ + "/a" + png), slurp(dir_ + "/b" + png)) << png;
  // A run that saves its map carves the free space into it (a run that does not only counts
  // it): the same results, and the saved map has the leaves the map says.
  const Outcome s = cli("run " + cloud + flags + "-q --no-images --save-octomap " + dir_ +
                        "/map.bt --out " + dir_ + "/s");
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_EQ(mapOf(dir_ + "/s")["capture"], mapOf(dir_ + "/a")["capture"]);
  EXPECT_EQ(mapOf(dir_ + "/s")["input"], mapOf(dir_ + "/a")["input"]);
  const auto saved = footholds::perception::loadInput(dir_ + "/map.bt");
  ASSERT_TRUE(saved.map);
  EXPECT_EQ(saved.map->leafCount(), mapOf(dir_ + "/a")["input"]["map_leaves"].get<std::size_t>());
  EXPECT_GT(saved.map->leafCount(), 5000u);
  // The same cloud held in memory (ASCII) gives the same map.
  const std::string ascii = dir_ + "/ascii.pcd";
  {
    const std::vector<footholds::perception::Point3f> pts =
        footholds::perception::loadInput(cloud).cloud->points();
    std::ofstream f(ascii);
    f << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << pts.size()
      << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << pts.size() << "\nDATA ascii\n";
    f.precision(9);
    for (const auto& p : pts) f << p.x << ' ' << p.y << ' ' << p.z << '\n';
  }
  const Outcome c = cli("run " + ascii + flags + "-q --out " + dir_ + "/c");
  ASSERT_EQ(c.code, 0) << c.err;
  json mc = mapOf(dir_ + "/c"), ma = mapOf(dir_ + "/a");
  mc["input"].erase("cloud"), ma["input"].erase("cloud");
  EXPECT_EQ(mc, ma);
}

TEST_F(Run, CloudsReadInPlaceOrIntoMemoryGiveTheSameMaps) {
  // Each reader where the bytes lie in the mapped file, and as for a file that cannot be
  // mapped (FOOTHOLDS_NO_MMAP=1): binary, binary_compressed and ASCII PCD, binary PLY.
  const std::string ply = dir_ + "/drc.ply";
  {
    const std::vector<footholds::perception::Point3f> pts =
        footholds::perception::loadInput(kReal + "/drc_tilted_steps.pcd").cloud->points();
    std::ofstream f(ply, std::ios::binary);
    f << "ply\nformat binary_little_endian 1.0\nelement vertex " << pts.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    f.write(reinterpret_cast<const char*>(pts.data()),
            static_cast<std::streamsize>(pts.size() * sizeof pts[0]));
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {kReal + "/drc_tilted_steps.pcd",
       "--com 0.8,0,1.0 --vel 1.5,0,0 --sensor-origin 0.248,0.012,1.806"},
      {ply, "--com 0.8,0,1.0 --vel 1.5,0,0 --sensor-origin 0.248,0.012,1.806"},
      {kReal + "/ori_entrance_stairs_06.pcd",
       "--com 1.6,0.85,1.5 --vel 1.2,0,0 --sensor-origin -0.029,-0.006,0.988"},
      {kReal + "/quadruped_grid_stairs.pcd", "--com -0.2,0,0.3 --vel 1,0,0"}};
  int n = 0;
  for (const auto& [cloud, state] : cases) {
    SCOPED_TRACE(cloud);
    const std::string a = dir_ + "/m" + std::to_string(n), b = dir_ + "/r" + std::to_string(n);
    ++n;
    const Outcome ra = cli("run " + cloud + " " + state + " --no-images -q --out " + a);
    ASSERT_EQ(ra.code, 0) << ra.err;
    const Outcome rb = runFootholds("run " + cloud + " " + state + " --no-images -q --out " + b,
                                    dir_, "FOOTHOLDS_NO_MMAP=1 ");
    ASSERT_EQ(rb.code, 0) << rb.err;
    json ma = json::parse(slurp(a + "/footholds.json")),
         mb = json::parse(slurp(b + "/footholds.json"));
    ma.erase("timings_ms"), mb.erase("timings_ms");
    EXPECT_EQ(ma, mb);
    EXPECT_GT(ma["capture"]["summary"]["candidates"].get<int>(), 0);
  }
  // A malformed ASCII line is the same error either way.
  const std::string broken = dir_ + "/broken.pcd";
  std::ofstream(broken) << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                           "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n4 5\n7 8 9\n";
  const Outcome ea = cli("run " + broken + " --com 0,0,1 --vel 1,0,0 -q --out " + dir_ + "/e1");
  const Outcome eb =
      runFootholds("run " + broken + " --com 0,0,1 --vel 1,0,0 -q --out " + dir_ + "/e2", dir_,
                   "FOOTHOLDS_NO_MMAP=1 ");
  EXPECT_EQ(ea.code, 3);
  EXPECT_EQ(ea.err, eb.err);
  EXPECT_NE(ea.err.find("data line 2 has 2 values"), std::string::npos) << ea.err;
}

TEST_F(Run, TheTopViewShowsTheCloudInTheWorldFrame) {
  // The same stairs given turned by half a turn with --pose, and turned in the file: the same
  // footholds and the same pictures (the top view draws the world's points under the world's
  // push line, not the points as the sensor gave them).
  const std::string cloud = kReal + "/drc_tilted_steps.pcd";
  std::vector<footholds::perception::Point3f> pts =
      footholds::perception::loadInput(cloud).cloud->points();
  for (auto& p : pts) p.x = -p.x, p.y = -p.y;  // R = diag(-1, -1, 1) exactly
  const std::string turned = dir_ + "/turned.pcd";
  footholds::perception::savePcd(footholds::perception::PointCloud(pts), turned);
  const std::string state = " --com -0.8,0,1.0 --vel -1.5,0,0 --sensor-origin -0.248,-0.012,1.806 ";
  const Outcome a = cli("run " + cloud + state + "--pose 0,0,0,0,0,1,0 -q --out " + dir_ + "/a");
  ASSERT_EQ(a.code, 0) << a.err;
  const Outcome b = cli("run " + turned + state + "-q --out " + dir_ + "/b");
  ASSERT_EQ(b.code, 0) << b.err;
  json ma = json::parse(slurp(dir_ + "/a/footholds.json")),
       mb = json::parse(slurp(dir_ + "/b/footholds.json"));
  EXPECT_EQ(ma["capture"], mb["capture"]);
  EXPECT_GT(ma["capture"]["summary"]["candidates"].get<int>(), 0);
  EXPECT_EQ(ma["report"]["top_view"], mb["report"]["top_view"]);
  EXPECT_EQ(slurp(dir_ + "/a/topdown.png"), slurp(dir_ + "/b/topdown.png"));
  EXPECT_EQ(slurp(dir_ + "/a/report.png"), slurp(dir_ + "/b/report.png"));
}

TEST_F(Run, RealStairsAtAYawAndAnotherImageSize) {
  // Diagonally across the landing, a faster push: footholds up the stairs.
  const std::string cloud = kReal + "/ori_entrance_stairs_06.pcd";
  const json m = runAndCheck(
      cloud, "--com 1.8,0.6,1.55 --vel 2.2,0.6,0 --sensor-origin -0.029,-0.006,0.988", 800, 600);
  checkOnTheCloud(m, cloud);
}

TEST_F(Run, DrcCinderBlocks) {
  const std::string cloud = kReal + "/drc_cinder_blocks_close.pcd";
  const json m =
      runAndCheck(cloud, "--com 0.5,0,1.0 --vel 1.5,0,0 --sensor-origin -0.029,-0.006,0.088");
  EXPECT_GT(m["capture"]["summary"]["candidates"].get<int>(), 0);
  checkOnTheCloud(m, cloud);
}

TEST_F(Run, SyntheticBlocksFromTheGenerator) {
  const std::string pcd = dir_ + "/blocks.pcd";
  ASSERT_EQ(std::system((std::string(FOOTHOLDS_SCENE) + " blocks --yaw 20 --out " + pcd +
                         " --truth " + dir_ + "/t.json 2>/dev/null")
                            .c_str()),
            0);
  const json t = json::parse(slurp(dir_ + "/t.json"));
  const double dx = t["direction"][0], dy = t["direction"][1];
  const std::string flags = "--com 0,0,1.0 --vel " + std::to_string(1.8 * dx) + "," +
                            std::to_string(1.8 * dy) + ",0 --sensor-origin " +
                            std::to_string(t["sensor_origin"][0].get<double>()) + "," +
                            std::to_string(t["sensor_origin"][1].get<double>()) + "," +
                            std::to_string(t["sensor_origin"][2].get<double>());
  const json m = runAndCheck(pcd, flags);
  EXPECT_GT(m["capture"]["summary"]["candidates"].get<int>(), 10);
  checkOnTheCloud(m, pcd);
}

TEST_F(Run, AtRestWithADirection) {
  const json m = runAndCheck(kReal + "/ori_entrance_stairs_06.pcd",
                             "--com 1.6,0.85,1.5 --vel 0,0,0 --direction 1,0");
  ASSERT_EQ(m["capture"]["candidates"].size(), 1u);  // the point below the CoM
  EXPECT_NEAR(m["capture"]["candidates"][0]["z"].get<double>(), 0.60, 0.02);
}

TEST_F(Run, BadInputLeavesNothingBehind) {
  const std::string cloud = kReal + "/ori_entrance_stairs_06.pcd";
  const std::string out = dir_ + "/never";
  struct Case {
    std::string args;
    int code;
    std::string what;
  };
  std::ofstream(dir_ + "/bad.yaml") << "octomap: {resolutoin: 0.05}\n";
  std::ofstream(dir_ + "/junk.pcd") << "junk";
  for (const Case& c :
       {Case{"run " + dir_ + "/missing.pcd --com 0,0,1 --vel 1,0,0", 3, "missing.pcd"},
        Case{"run " + dir_ + "/junk.pcd --com 0,0,1 --vel 1,0,0", 3, "not a PCD file"},
        Case{"run " + cloud + " --com 1.6,0.85,1.5 --vel 0,0,0", 2, "--direction"},
        Case{"run " + cloud + " --com 1.6,0.85,0.3 --vel 1,0,0", 2, "--com is below the terrain"},
        Case{"run " + cloud + " --com 1.6,0.85,1.5 --vel 1,0,0 --config " + dir_ + "/bad.yaml", 2,
             "octomap.resolutoin is not a known key"}}) {
    const Outcome r = cli(c.args + " --out " + out);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("footholds: error: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_NE(r.err.find(c.what), std::string::npos) << r.err;
    EXPECT_TRUE(absentOrEmpty(out)) << c.args;
  }
}

TEST_F(Run, NoImagesWritesTheMapOnly) {
  const std::string cloud = kReal + "/ori_entrance_stairs_06.pcd";
  const std::string flags = " --com 1.6,0.85,1.5 --vel 1.2,0,0 --sensor-origin -0.029,-0.006,0.988";
  const Outcome r = cli("run " + cloud + flags + " --no-images --out " + dir_ + "/a");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("-> " + dir_ + "/a/footholds.json"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir_ + "/a/report.png"));
  EXPECT_FALSE(exists(dir_ + "/a/topdown.png"));
  const json a = json::parse(slurp(dir_ + "/a/footholds.json"));
  EXPECT_EQ(a["report"]["images"], false);
  EXPECT_EQ(a["timings_ms"]["report"], 0.0);
  // The config key does the same, and the footholds are those of a run with images.
  std::ofstream(dir_ + "/c.yaml") << "report: {images: false}\n";
  ASSERT_EQ(
      cli("run " + cloud + flags + " --config " + dir_ + "/c.yaml -q --out " + dir_ + "/b").code,
      0);
  EXPECT_FALSE(exists(dir_ + "/b/report.png"));
  ASSERT_EQ(cli("run " + cloud + flags + " -q --out " + dir_ + "/c").code, 0);
  const json c = json::parse(slurp(dir_ + "/c/footholds.json"));
  EXPECT_EQ(c["report"]["images"], true);
  // The side view's title: the push in plane coordinates, the CoM's z and its height above
  // the terrain below it (the landing at 0.60: 0.90 m).
  EXPECT_EQ(c["report"]["side_view"]["title"],
            "push v = (1.20, 0.00) m/s along (s, z), CoM z = 1.50 m (0.90 m above the terrain "
            "below it)");
  EXPECT_EQ(a["capture"]["candidates"], c["capture"]["candidates"]);
  // A batch without images: complete on --resume, and its index says so.
  std::ofstream(dir_ + "/m.csv") << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z\none," << cloud
                                 << ",1.6,0.85,1.5,1.2,0,0\n";
  ASSERT_EQ(cli("batch " + dir_ + "/m.csv --no-images -q --out " + dir_ + "/batch").code, 0);
  EXPECT_FALSE(exists(dir_ + "/batch/one/report.png"));
  EXPECT_NE(slurp(dir_ + "/batch/index.html").find("no images"), std::string::npos);
  const Outcome again =
      cli("batch " + dir_ + "/m.csv --no-images --resume --out " + dir_ + "/batch");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.err.find("1 already complete"), std::string::npos) << again.err;
}

TEST_F(Run, ConfigDefaultsAndCheck) {
  const Outcome r = cli("config --defaults");
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("leg_force_g: [0.0, 3.0]"), std::string::npos);
  std::ofstream(dir_ + "/d.yaml") << r.out;
  const Outcome c = cli("config --check " + dir_ + "/d.yaml");
  EXPECT_EQ(c.code, 0) << c.err;
  std::ofstream(dir_ + "/e.yaml") << "capture: {limits: {friction: -1}}\n";
  const Outcome e = cli("config --check " + dir_ + "/e.yaml");
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("capture.limits.friction"), std::string::npos) << e.err;
}

}  // namespace
