// The frame options, warnings and edge fields through the binary: --pose / --up / --level,
// their errors, the tilt and sensor-origin warnings, the batch manifest's frame columns,
// and the vertex uncertainty of footholds.json.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "test_support.h"

namespace {

using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;
using nlohmann::json;

const std::string kKinect =
    std::string(FOOTHOLDS_SOURCE_DIR) + "/datasets/real/kinect_stairs_0000.pcd";
const std::string kStairs = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";
const std::string kKinectPush = " --com 0.1,-0.35,0.0 --vel 0,1.2,0";

class Frames : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds_frames_"); }
  void TearDown() override { removeTree(dir_); }
  footholds::testing::CliRun cli(const std::string& args) { return runFootholds(args, dir_); }
  std::string dir_;
};

/// One error line, starting as the contract says.
void expectOneErrorLine(const std::string& err) {
  EXPECT_EQ(err.rfind("footholds: error: ", 0), 0u) << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
}

TEST_F(Frames, LevelPutsTheKinectFrameZUpAndRecordsIt) {
  const auto r = cli("run " + kKinect + kKinectPush + " --level --out " + dir_ + "/o");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const json m = json::parse(slurp(dir_ + "/o/footholds.json"));
  const json& in = m["input"];
  EXPECT_EQ(in["frame"]["source"], "level");
  EXPECT_EQ(in["filter"]["zero_points"], 109);
  EXPECT_GE(m["terrain_stats"]["steps"].get<int>(), 2);
  EXPECT_TRUE(m["warnings"].empty());
  // vertex_uncertainty has the terrain's shape; step vertices carry a positive one.
  ASSERT_EQ(m["vertex_uncertainty"].size(), m["terrain"].size());
  int positive = 0;
  for (std::size_t p = 0; p < m["terrain"].size(); ++p) {
    ASSERT_EQ(m["vertex_uncertainty"][p].size(), m["terrain"][p].size());
    for (const json& u : m["vertex_uncertainty"][p]) positive += u.get<double>() > 0.0 ? 1 : 0;
  }
  EXPECT_GE(positive, 4);
  // A rotation: orthonormal rows.
  const json& R = in["frame"]["rotation"];
  for (int i = 0; i < 3; ++i) {
    double n = 0.0;
    for (int j = 0; j < 3; ++j) n += R[3 * i + j].get<double>() * R[3 * i + j].get<double>();
    EXPECT_NEAR(n, 1.0, 1e-9);
  }
}

TEST_F(Frames, ACameraFrameCloudWithoutAFrameSaysWhy) {
  const auto r = cli("run " + kKinect + kKinectPush + " --out " + dir_ + "/o");
  EXPECT_EQ(r.code, 3) << r.err;
  expectOneErrorLine(r.err);
  EXPECT_NE(r.err.find("from horizontal"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--level"), std::string::npos) << r.err;
}

TEST_F(Frames, BadFrameFlagsAreUsageErrorsNamingTheFlag) {
  struct Case {
    std::string flags, what;
  };
  for (const Case& c : {Case{"--pose 1,2,3,0,0,0,2", "--pose"}, Case{"--pose 1,2,3", "--pose"},
                        Case{"--up 0,0,0", "--up"}, Case{"--up 1,2", "--up"},
                        Case{"--up 0,0,1 --level", "at most one"},
                        Case{"--pose 0,0,0,0,0,0,1 --up 0,0,1", "at most one"}}) {
    const auto r = cli("run " + kKinect + kKinectPush + " " + c.flags + " --out " + dir_ + "/o");
    EXPECT_EQ(r.code, 2) << c.flags << ": " << r.err;
    expectOneErrorLine(r.err);
    EXPECT_NE(r.err.find(c.what), std::string::npos) << c.flags << ": " << r.err;
  }
  // The config's frame section is checked the same way.
  std::ofstream(dir_ + "/f.yaml") << "frame: {up: [0, 0, 1], level: true}\n";
  const auto r = cli("config --check " + dir_ + "/f.yaml");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("at most one"), std::string::npos) << r.err;
  std::ofstream(dir_ + "/g.yaml") << "frame: {pose: [0, 0, 0, 1]}\n";
  const auto g = cli("config --check " + dir_ + "/g.yaml");
  EXPECT_EQ(g.code, 2) << g.err;
  EXPECT_NE(g.err.find("frame.pose"), std::string::npos) << g.err;
}

TEST_F(Frames, APoseGivesTheSensorOriginAndTheWorldTerrain) {
  // The same synthetic scene, once in the world frame and once in the camera's frame.
  const std::string scene = std::string(FOOTHOLDS_SCENE) + " stairs_up --yaw 25 --seed 5 ";
  ASSERT_EQ(
      std::system(
          (scene + "--out " + dir_ + "/w.pcd --truth " + dir_ + "/w.json 2>/dev/null").c_str()),
      0);
  ASSERT_EQ(std::system((scene + "--camera-frame --organized --out " + dir_ + "/c.pcd --truth " +
                         dir_ + "/c.json 2>/dev/null")
                            .c_str()),
            0);
  const json t = json::parse(slurp(dir_ + "/c.json"));
  std::string pose;
  for (const json& v : t["camera_pose"]) pose += (pose.empty() ? "" : ",") + v.dump();
  auto three = [](const json& v) { return v[0].dump() + "," + v[1].dump() + "," + v[2].dump(); };
  const std::string push = " --com " + three(t["com"]) + " --vel " +
                           std::to_string(1.2 * t["direction"][0].get<double>()) + "," +
                           std::to_string(1.2 * t["direction"][1].get<double>()) + ",0";
  const auto w = cli("run " + dir_ + "/w.pcd" + push + " --sensor-origin " +
                     three(t["sensor_origin"]) + " --out " + dir_ + "/ow");
  ASSERT_EQ(w.code, 0) << w.err;
  const auto c =
      cli("run " + dir_ + "/c.pcd" + push + " --pose " + pose + " --out " + dir_ + "/oc");
  ASSERT_EQ(c.code, 0) << c.err;
  const json mw = json::parse(slurp(dir_ + "/ow/footholds.json"));
  const json mc = json::parse(slurp(dir_ + "/oc/footholds.json"));
  EXPECT_EQ(mc["input"]["frame"]["source"], "pose");
  EXPECT_TRUE(mc["input"]["ray_casting"].get<bool>());  // the sensor at the pose's origin
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(mc["input"]["sensor_origin"][i].get<double>(), t["sensor_origin"][i].get<double>(),
                1e-9);
  // The same terrain: every vertex of one within 1 cm of the other (sampled at 1 cm).
  auto height = [](const json& terrain, double x, double* z) {
    for (const json& line : terrain)
      for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const double x0 = line[i][0], x1 = line[i + 1][0];
        if (x0 < x1 && x >= x0 && x <= x1) {
          *z = line[i][1].get<double>() +
               (x - x0) / (x1 - x0) * (line[i + 1][1].get<double>() - line[i][1].get<double>());
          return true;
        }
      }
    return false;
  };
  int compared = 0;
  for (double x = 0.5; x < 2.6; x += 0.01) {
    double a = 0, b = 0;
    if (!height(mw["terrain"], x, &a) || !height(mc["terrain"], x, &b)) continue;
    if (std::fabs(a - b) > 0.01) {
      bool near_riser = false;  // within 1 cm of a riser, one may be on either side
      for (const json& s : t["steps_s"])
        near_riser = near_riser || std::fabs(s.get<double>() - x) < 0.01;
      EXPECT_TRUE(near_riser) << "at s = " << x << ": " << a << " vs " << b;
    }
    ++compared;
  }
  EXPECT_GT(compared, 150);

  // The same pose as the PCD's VIEWPOINT (tx ty tz qw qx qy qz): used without a frame flag.
  std::string pcd = slurp(dir_ + "/c.pcd");
  const auto at = pcd.find("VIEWPOINT");
  ASSERT_NE(at, std::string::npos);
  const auto eol = pcd.find('\n', at);
  const json& q = t["camera_pose"];
  const std::string vp = "VIEWPOINT " + q[0].dump() + " " + q[1].dump() + " " + q[2].dump() + " " +
                         q[6].dump() + " " + q[3].dump() + " " + q[4].dump() + " " + q[5].dump();
  pcd.replace(at, eol - at, vp);
  std::ofstream(dir_ + "/v.pcd", std::ios::binary) << pcd;
  const auto v = cli("run " + dir_ + "/v.pcd" + push + " --out " + dir_ + "/ov");
  ASSERT_EQ(v.code, 0) << v.err;
  const json mv = json::parse(slurp(dir_ + "/ov/footholds.json"));
  EXPECT_EQ(mv["input"]["frame"]["source"], "viewpoint");
  // The --pose run's terrain and sensor origin (PCD stores the viewpoint as float).
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(mv["input"]["sensor_origin"][i].get<double>(),
                mc["input"]["sensor_origin"][i].get<double>(), 1e-6);
  int agree = 0;
  for (double x = 0.5; x < 2.6; x += 0.01) {
    double a = 0, b = 0;
    if (!height(mv["terrain"], x, &a) || !height(mc["terrain"], x, &b)) continue;
    agree += std::fabs(a - b) <= 0.01 ? 1 : 0;
  }
  EXPECT_GE(agree, compared * 95 / 100);
}

TEST_F(Frames, ASensorOriginBelowTheTerrainIsAWarning) {
  const auto r =
      cli("run " + kStairs +
          " --com 1.6,0.85,1.5 --vel 1.2,0,0 --sensor-origin 1.9,0.85,0.2 --out " + dir_ + "/o");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("footholds: warning: the sensor origin"), std::string::npos) << r.err;
  const json m = json::parse(slurp(dir_ + "/o/footholds.json"));
  ASSERT_EQ(m["warnings"].size(), 1u);
  EXPECT_NE(m["warnings"][0].get<std::string>().find("below the terrain"), std::string::npos);
}

TEST_F(Frames, BatchManifestFrameColumns) {
  std::ofstream(dir_ + "/m.csv") << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,level\n"
                                 << "levelled," << kKinect << ",0.1,-0.35,0.0,0,1.2,0,true\n";
  const auto r = cli("batch " + dir_ + "/m.csv --out " + dir_ + "/b --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(slurp(dir_ + "/b/levelled/footholds.json"));
  EXPECT_EQ(m["input"]["frame"]["source"], "level");
  std::ofstream(dir_ + "/bad.csv") << "cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,pose_x,pose_qw\n"
                                   << kKinect << ",0,0,1,1,0,0,1,1\n";
  const auto b = cli("batch " + dir_ + "/bad.csv --out " + dir_ + "/c");
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_NE(b.err.find("bad.csv:2: a pose needs all seven columns"), std::string::npos) << b.err;
}

}  // namespace
