// A recorded walk processed in one command with the robot's own state: each cloud placed in
// the fixed frame by the TF tree at its stamp, the CoM from the base frame, its velocity from
// odometry or from the base's motion (perception/recording_state.h). On the ROS 2 recordings
// of datasets/ros2 (written by independent writers) and on the same walk as a ROS 1 bag
// (written with rosbag), checked against the truth the writer recorded (walk_truth.json).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_support.h"

namespace {

using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;
using nlohmann::json;

const std::string kDir = std::string(FOOTHOLDS_DATASETS) + "/ros2/";
// The CoM 5 cm ahead of and 0.5 m above the base's origin; a 1 m/s push along the heading.
const double kOffset[3] = {0.05, 0.0, 0.5};
const double kPushSpeed = 1.0;
const std::string kState =
    " --topic /camera/points --fixed-frame odom --base-frame base_link "
    "--com-offset 0.05,0,0.5 --push-speed 1.0 --no-images";

json truth() { return json::parse(slurp(kDir + "walk_truth.json")); }

class Walk : public ::testing::TestWithParam<const char*> {
 protected:
  static void SetUpTestSuite() {
    dir_ = makeTempDir("footholds_walk_");
#ifdef FOOTHOLDS_WRITE_BAG
    // The same walk as a ROS 1 bag, and one whose /tf stops after 1.0 s (the last cloud, at
    // 1.2 s, then has no transform).
    ASSERT_EQ(std::system((std::string(FOOTHOLDS_WRITE_BAG) + " --from-ros2 " + kDir +
                           "walk_zstd.mcap " + dir_ + "/walk.bag")
                              .c_str()),
              0);
    ASSERT_EQ(std::system((std::string(FOOTHOLDS_WRITE_BAG) + " --from-ros2 " + kDir +
                           "walk_zstd.mcap " + dir_ + "/walk_short_tf.bag 1.0")
                              .c_str()),
              0);
    // ... and one whose last cloud sees only 1.3 m far: the upper stairs are then in the
    // earlier clouds only.
    ASSERT_EQ(std::system((std::string(FOOTHOLDS_WRITE_BAG) + " --from-ros2 " + kDir +
                           "walk_zstd.mcap " + dir_ + "/walk_short_sight.bag 1e9 1.3")
                              .c_str()),
              0);
#endif
  }
  static void TearDownTestSuite() { removeTree(dir_); }
  static std::string recording(const std::string& name) {
    return name.find(".bag") != std::string::npos ? dir_ + "/" + name : kDir + name;
  }
  static int cli(const std::string& args, std::string* err = nullptr) {
    const footholds::testing::CliRun r = runFootholds(args, dir_);
    if (err) *err = r.err;
    return r.code;
  }
  static std::string dir_;
};
std::string Walk::dir_;

/// The truth's CoM and CoM velocity at cloud c: the base's pose applied to the offset, and
/// the base's velocity plus (0, 0, yaw rate) x (the rotated offset).
void expectedState(const json& c, double com[3], double vel[3]) {
  const double yaw = c["base_yaw"].get<double>(), w = c["yaw_rate"].get<double>();
  const double r[3] = {std::cos(yaw) * kOffset[0] - std::sin(yaw) * kOffset[1],
                       std::sin(yaw) * kOffset[0] + std::cos(yaw) * kOffset[1], kOffset[2]};
  for (int k = 0; k < 3; ++k) com[k] = c["base_position"][k].get<double>() + r[k];
  vel[0] = c["base_velocity"][0].get<double>() - w * r[1];
  vel[1] = c["base_velocity"][1].get<double>() + w * r[0];
  vel[2] = c["base_velocity"][2].get<double>();
}

/// The stairs' risers in the terrain: each vertical jump of about a rise, mapped back to the
/// fixed frame's x along the push line. Checks each against the truth's risers.
void expectStairs(const json& m, const json& stairs) {
  const double cx = m["push_plane"]["com"][0].get<double>();
  const double dx = m["push_plane"]["direction"][0].get<double>();
  const double rise = stairs["rise"].get<double>(), run = stairs["run"].get<double>();
  const double x0 = stairs["x0"].get<double>();
  int risers = 0;
  for (const json& line : m["terrain"])
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
      const double s = line[k][0].get<double>(), z = line[k][1].get<double>();
      const double dz = line[k + 1][1].get<double>() - z;
      if (std::fabs(dz) < 0.5 * rise) {
        // A tread: its height is a whole number of rises.
        EXPECT_NEAR(z / rise, std::round(z / rise), 0.01 / rise) << "vertex at s = " << s;
        continue;
      }
      const double x = cx + dx * s;  // the riser's x in the fixed frame
      const double n = std::round((x - x0) / run);
      EXPECT_NEAR(x, x0 + n * run, 0.01) << "riser at s = " << s;
      EXPECT_NEAR(dz, rise, 0.01);
      ++risers;
    }
  EXPECT_EQ(risers, stairs["steps"].get<int>());
}

TEST_P(Walk, EachMessageTakesTheRobotsStateAndTheTerrainIsTheScenes) {
  const json t = truth();
  for (const bool odom : {true, false}) {
    SCOPED_TRACE(odom ? "odometry" : "tf differenced");
    const std::string out = dir_ + "/" + GetParam() + (odom ? "-odom" : "-tf");
    std::string err;
    ASSERT_EQ(cli("run " + recording(GetParam()) + kState + (odom ? " --odom-topic /odom" : "") +
                      " --out " + out,
                  &err),
              0)
        << err;
    for (std::size_t i = 0; i < t["clouds"].size(); ++i) {
      SCOPED_TRACE(i);
      const json& c = t["clouds"][i];
      const json m = json::parse(slurp(out + "/msg-000" + std::to_string(i) + "/footholds.json"));
      const json& rec = m["input"]["recorded"];
      double com[3], vel[3];
      expectedState(c, com, vel);
      const double yaw = c["base_yaw"].get<double>();
      const double push[3] = {kPushSpeed * std::cos(yaw), kPushSpeed * std::sin(yaw), 0.0};
      // Odometry is the truth itself; differencing 50 Hz poses over +-20 ms is second order.
      const double vtol = odom ? 1e-9 : 2e-6;
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(rec["com"][k].get<double>(), com[k], 1e-9);
        EXPECT_NEAR(m["push_plane"]["com"][k].get<double>(), com[k], 1e-9);
        EXPECT_NEAR(rec["recorded_velocity"][k].get<double>(), vel[k], vtol);
        EXPECT_NEAR(rec["push"][k].get<double>(), push[k], 1e-12);
        EXPECT_NEAR(m["push_plane"]["velocity"][k].get<double>(), vel[k] + push[k], vtol);
      }
      EXPECT_EQ(rec["velocity_source"], odom ? "odometry" : "tf");
      EXPECT_EQ(m["input"]["frame"]["source"], "pose");
      EXPECT_NEAR(m["input"]["bag"]["stamp"].get<double>(), c["stamp"].get<double>(), 1e-6);
      expectStairs(m, t["stairs"]);
      EXPECT_GT(m["capture"]["summary"]["feasible"].get<int>(), 0);
    }
    // The messages' summary, as a batch's: one row per message, with its stamp.
    std::ifstream csv(out + "/summary.csv");
    std::vector<std::string> rows;
    for (std::string line; std::getline(csv, line);) rows.push_back(line);
    ASSERT_EQ(rows.size(), 4u);
    for (std::size_t i = 0; i < 3; ++i) {
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "%.6f", t["clouds"][i]["stamp"].get<double>());
      EXPECT_EQ(rows[i + 1].rfind("msg-000" + std::to_string(i) + ",ok,", 0), 0u) << rows[i + 1];
      EXPECT_NE(rows[i + 1].find(stamp), std::string::npos) << rows[i + 1];
    }
    EXPECT_NE(slurp(out + "/index.html").find("Feasible footholds over time"), std::string::npos);
  }
}

TEST_P(Walk, FusedMapsPlaceEachCloudAtItsOwnStamp) {
  // Each message's map fuses the last three clouds, each placed by the TF tree at its own
  // stamp: a cloud placed with another's pose would double or smear every riser (the base
  // moves 0.2 m between clouds).
  const json t = truth();
  const std::string out = dir_ + "/" + GetParam() + "-fuse";
  std::string err;
  ASSERT_EQ(cli("run " + recording(GetParam()) + kState + " --fuse 3 --out " + out, &err), 0)
      << err;
  for (std::size_t i = 0; i < 3; ++i) {
    SCOPED_TRACE(i);
    const json m = json::parse(slurp(out + "/msg-000" + std::to_string(i) + "/footholds.json"));
    const json& rec = m["input"]["recorded"];
    EXPECT_EQ(rec["fuse"], 3);
    std::vector<std::size_t> want;
    for (std::size_t j = 0; j < i; ++j) want.push_back(j);
    if (want.empty())
      EXPECT_FALSE(rec.contains("fused_messages"));
    else
      EXPECT_EQ(rec["fused_messages"].get<std::vector<std::size_t>>(), want);
    expectStairs(m, t["stairs"]);
  }
}

TEST_P(Walk, BatchRowsReadTheStateAndTheSummaryHasIt) {
  const std::string m = dir_ + "/" + GetParam() + ".csv";
  std::ofstream(m) << "name,cloud,topic,fixed_frame,base_frame,com_offset_x,com_offset_y,"
                      "com_offset_z,odom_topic,push_speed,fuse\n"
                   << "walk," << recording(GetParam())
                   << ",/camera/points,odom,base_link,0.05,0,0.5,/odom,1.0,2\n";
  const std::string out = dir_ + "/" + GetParam() + "-batch";
  std::string err;
  ASSERT_EQ(cli("batch " + m + " --no-images --out " + out + " -q", &err), 0) << err;
  const json t = truth();
  std::ifstream csv(out + "/summary.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(
      line,
      "run,status,error,feasible,candidates,time_ms,stamp,com_x,com_y,com_z,vel_x,vel_y,vel_z");
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(std::getline(csv, line));
    std::vector<std::string> f;
    std::size_t a = 0;
    for (std::size_t b; (b = line.find(',', a)) != std::string::npos; a = b + 1)
      f.push_back(line.substr(a, b - a));
    f.push_back(line.substr(a));
    ASSERT_EQ(f.size(), 13u) << line;
    EXPECT_EQ(f[0], "walk-msg-000" + std::to_string(i));
    EXPECT_EQ(f[1], "ok");
    double com[3], vel[3];
    expectedState(t["clouds"][i], com, vel);
    EXPECT_NEAR(std::stod(f[6]), t["clouds"][i]["stamp"].get<double>(), 1e-6);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::stod(f[7 + k]), com[k], 1e-6);
    const double yaw = t["clouds"][i]["base_yaw"].get<double>();
    EXPECT_NEAR(std::stod(f[10]), vel[0] + std::cos(yaw), 1e-6);
    EXPECT_NEAR(std::stod(f[11]), vel[1] + std::sin(yaw), 1e-6);
  }
  const json last = json::parse(slurp(out + "/walk-msg-0002/footholds.json"));
  EXPECT_EQ(last["input"]["recorded"]["fused_messages"], json::array({1}));
  // index.html plots the feasible footholds over time, one point per message.
  const std::string html = slurp(out + "/index.html");
  EXPECT_NE(html.find("Feasible footholds over time"), std::string::npos);
  std::size_t points = 0;
  for (std::size_t p = 0; (p = html.find("<circle", p)) != std::string::npos; ++p) ++points;
  EXPECT_EQ(points, 3u);
}

INSTANTIATE_TEST_SUITE_P(Recordings, Walk,
                         ::testing::Values("walk_zstd.mcap", "walk_db3"
#ifdef FOOTHOLDS_WRITE_BAG
                                           ,
                                           "walk.bag"
#endif
                                           ),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

class WalkErrors : public Walk {};

#ifdef FOOTHOLDS_WRITE_BAG
TEST_F(WalkErrors, ANonFiniteOdometryTwistNamesItsMessageNotVel) {
  const std::string bag = dir_ + "/walk_nan_twist.bag";
  ASSERT_EQ(std::system(("FOOTHOLDS_NAN_TWIST=1 " + std::string(FOOTHOLDS_WRITE_BAG) +
                         " --from-ros2 " + kDir + "walk_zstd.mcap " + bag)
                            .c_str()),
            0);
  std::string err;
  EXPECT_EQ(
      cli("run " + bag + kState + " --odom-topic /odom --time 0.7 --out " + dir_ + "/nan", &err),
      3);
  EXPECT_NE(err.find("the odometry message on '/odom'"), std::string::npos) << err;
  EXPECT_NE(err.find("non-finite twist.linear"), std::string::npos) << err;
  EXPECT_EQ(err.find("--vel"), std::string::npos) << err;
  EXPECT_FALSE(exists(dir_ + "/nan/footholds.json"));
}

TEST_F(WalkErrors, AMessageWithoutTransformsFailsAloneTheOthersRun) {
  const std::string out = dir_ + "/short_tf";
  std::string err;
  EXPECT_EQ(cli("run " + dir_ + "/walk_short_tf.bag" + kState + " --out " + out, &err), 4);
  EXPECT_TRUE(exists(out + "/msg-0000/footholds.json"));
  EXPECT_TRUE(exists(out + "/msg-0001/footholds.json"));
  EXPECT_FALSE(exists(out + "/msg-0002"));
  EXPECT_NE(err.find("footholds: error: msg-0002: cannot place '" + dir_ +
                     "/walk_short_tf.bag' message 2: "),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("no transform from 'camera_link' to 'odom'"), std::string::npos) << err;
  EXPECT_NE(err.find("1 of 3 message(s) failed"), std::string::npos) << err;
  const std::string csv = slurp(out + "/summary.csv");
  EXPECT_NE(csv.find("msg-0001,ok,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("msg-0002,failed,\"cannot place"), std::string::npos) << csv;
}
#endif

#ifdef FOOTHOLDS_WRITE_BAG
TEST_F(WalkErrors, FusingRecoversWhatOnlyEarlierCloudsSaw) {
  const json t = truth();
  auto lastMap = [&](int fuse) {
    const std::string out = dir_ + "/short_sight_" + std::to_string(fuse);
    std::string err;
    EXPECT_EQ(cli("run " + dir_ + "/walk_short_sight.bag" + kState + " --fuse " +
                      std::to_string(fuse) + " --out " + out,
                  &err),
              0)
        << err;
    return json::parse(slurp(out + "/msg-0002/footholds.json"));
  };
  // Alone, the last cloud sees the first risers only.
  const json alone = lastMap(1);
  int risers = 0;
  for (const json& line : alone["terrain"])
    for (std::size_t k = 0; k + 1 < line.size(); ++k)
      risers += line[k + 1][1].get<double>() - line[k][1].get<double>() > 0.1 ? 1 : 0;
  EXPECT_LT(risers, t["stairs"]["steps"].get<int>());
  // Fused with the two before it, each placed at its own stamp: every riser, where it stands.
  expectStairs(lastMap(3), t["stairs"]);
}
#endif

TEST_F(WalkErrors, TheConfigSectionDoesWhatTheFlagsDo) {
  const std::string cfg = dir_ + "/recording.yaml";
  std::ofstream(cfg) << "recording:\n  fixed_frame: odom\n  base_frame: base_link\n"
                        "  com_offset: [0.05, 0, 0.5]\n  odom_topic: /odom\n  push_speed: 1.0\n";
  std::string err;
  const std::string mcap = kDir + "walk_zstd.mcap";
  ASSERT_EQ(cli("run " + mcap + " --topic /camera/points --time 0.7 --no-images --config " + cfg +
                    " --out " + dir_ + "/by_config",
                &err),
            0)
      << err;
  ASSERT_EQ(
      cli("run " + mcap + kState + " --odom-topic /odom --time 0.7 --out " + dir_ + "/by_flags",
          &err),
      0)
      << err;
  json a = json::parse(slurp(dir_ + "/by_config/footholds.json"));
  json b = json::parse(slurp(dir_ + "/by_flags/footholds.json"));
  EXPECT_EQ(a["input"]["recorded"], b["input"]["recorded"]);
  EXPECT_EQ(a["capture"], b["capture"]);
  EXPECT_EQ(a["input"]["bag"]["message"], 1);
}

TEST_F(WalkErrors, BadStateRequestsAreClearErrors) {
  const std::string mcap = kDir + "walk_zstd.mcap";
  const std::string out = dir_ + "/never";
  std::string err;
  // A base frame the tree does not hold: every message says so (and the summary records it).
  EXPECT_EQ(cli("run " + mcap +
                    " --topic /camera/points --fixed-frame odom --base-frame base "
                    "--push-speed 1 --out " +
                    dir_ + "/no_base",
                &err),
            4);
  EXPECT_NE(slurp(dir_ + "/no_base/summary.csv").find("msg-0002,failed,"), std::string::npos);
  EXPECT_NE(err.find("message 0: no transform from 'base' to 'odom'"), std::string::npos) << err;
  EXPECT_NE(err.find("no transform from 'base' to 'odom'"), std::string::npos) << err;
  // An odometry topic of another type.
  EXPECT_EQ(cli("run " + mcap + kState + " --odom-topic /tf --time 0 --out " + out, &err), 3);
  EXPECT_NE(err.find("holds tf2_msgs/msg/TFMessage, not nav_msgs/msg/Odometry"), std::string::npos)
      << err;
  // Usage errors, before any work.
  const std::string state = " --topic /camera/points --fixed-frame odom --base-frame base_link";
  for (const auto& [flags, what] : std::vector<std::pair<std::string, std::string>>{
           {" --topic /camera/points --fixed-frame odom --push-speed 1", "go together"},
           {state + " --com 0,0,1", "the CoM comes from the base frame"},
           {state + " --push-speed 1 --vel 1,0,0", "not both"},
           {state + " --pose 0,0,0,0,0,0,1", "drop --pose"},
           {" --topic /camera/points --com 0,0,1 --vel 1,0,0 --odom-topic /odom",
            "need --fixed-frame"},
           {state + " --push-speed 1 --fuse 0", "--fuse must be in [1, 1000]"},
           {state + " --push-speed 1 --com-offset 1e300,0,0", "--com-offset must be within"},
       }) {
    EXPECT_EQ(cli("run " + mcap + flags + " --out " + out, &err), 2) << flags;
    EXPECT_NE(err.find(what), std::string::npos) << flags << ": " << err;
  }
  // The same bound from the configuration (checked where the recording request is).
  std::ofstream(dir_ + "/far.yaml") << "recording: {com_offset: [1.0e300, 0, 0]}\n";
  EXPECT_EQ(
      cli("run " + mcap + state + " --push-speed 1 --config " + dir_ + "/far.yaml --out " + out,
          &err),
      2);
  EXPECT_NE(err.find("--com-offset must be within"), std::string::npos) << err;
  EXPECT_EQ(
      cli("run " + kDir + "walk_cloud0.pcd --fixed-frame odom --base-frame base_link --out " + out,
          &err),
      2);
  EXPECT_NE(err.find("is not one"), std::string::npos) << err;
  EXPECT_FALSE(exists(out));
}

}  // namespace
