// ROS 1 bags through the CLI: bags written with the rosbag C++ API from synthetic scenes,
// read back by `footholds run`, `slice` and `batch`.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "test_support.h"

namespace {

using footholds::testing::absentOrEmpty;
using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;

using nlohmann::json;

const char* kPush = " --com 0,0,1.0 --vel 1.5,0,0 --sensor-origin -0.2,0,1.3";

class Bag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = makeTempDir("footholds_bag_");
    std::string clouds;
    for (const char* scene : {"flat", "stairs_up", "blocks"}) {
      const std::string pcd = dir_ + "/" + scene + ".pcd";
      ASSERT_EQ(std::system((std::string(FOOTHOLDS_SCENE) + " " + scene + " --out " + pcd +
                             " --truth " + dir_ + "/" + scene + ".json 2>/dev/null")
                                .c_str()),
                0);
      clouds += " " + pcd;
    }
    bag_ = dir_ + "/scenes.bag";
    ASSERT_EQ(
        std::system((std::string(FOOTHOLDS_WRITE_BAG) + " " + bag_ + " /points" + clouds).c_str()),
        0);
  }
  static void TearDownTestSuite() { removeTree(dir_); }

  int cli(const std::string& args, std::string* err = nullptr, const std::string& env = "") {
    const footholds::testing::CliRun r = runFootholds(args, dir_, env);
    if (err) *err = r.err;
    return r.code;
  }

  static int points(const char* scene) {
    return json::parse(slurp(dir_ + "/" + scene + ".json"))["points"].get<int>();
  }
  static std::string dir_, bag_;
};
std::string Bag::dir_, Bag::bag_;

TEST_F(Bag, RunMakesOneRunPerMessage) {
  const std::string out = dir_ + "/per_message";
  std::string err;
  ASSERT_EQ(cli("run " + bag_ + " --topic /points" + kPush + " --out " + out, &err), 0) << err;
  const char* scenes[] = {"flat", "stairs_up", "blocks"};
  for (int i = 0; i < 3; ++i) {
    const std::string run = out + "/msg-000" + std::to_string(i);
    const json m = json::parse(slurp(run + "/footholds.json"));
    EXPECT_EQ(m["input"]["format"], "bag");
    EXPECT_EQ(m["input"]["bag"]["topic"], "/points");
    EXPECT_EQ(m["input"]["bag"]["message"], i);
    EXPECT_NEAR(m["input"]["bag"]["time"].get<double>(), 0.5 * i, 1e-6);
    // The message's header, as written (write_test_bag.cpp).
    EXPECT_EQ(m["input"]["bag"]["frame_id"], "map");
    EXPECT_NEAR(m["input"]["bag"]["stamp"].get<double>(), 1700000000.0 + 0.5 * i, 1e-6);
    EXPECT_EQ(m["input"]["points"].get<int>(), points(scenes[i])) << scenes[i];
    EXPECT_TRUE(exists(run + "/report.png"));
  }
  EXPECT_FALSE(exists(out + "/msg-0003"));
}

TEST_F(Bag, AMessageThatFailsFailsAloneAndTheOthersRun) {
  // The second of three messages holds no point: it fails, named, and the third still runs.
  const std::string bag = dir_ + "/gap.bag";
  ASSERT_EQ(std::system((std::string(FOOTHOLDS_WRITE_BAG) + " " + bag + " /points " + dir_ +
                         "/flat.pcd --empty " + dir_ + "/stairs_up.pcd")
                            .c_str()),
            0);
  const std::string out = dir_ + "/gap";
  std::string err;
  EXPECT_EQ(cli("run " + bag + " --topic /points" + kPush + " --out " + out, &err), 4) << err;
  EXPECT_NE(err.find("footholds: error: "), std::string::npos) << err;
  EXPECT_NE(err.find("1 of 3 message(s) failed"), std::string::npos) << err;
  EXPECT_NE(err.find("footholds: error: msg-0001: cannot load"), std::string::npos) << err;
  EXPECT_TRUE(exists(out + "/msg-0000/footholds.json"));
  EXPECT_FALSE(exists(out + "/msg-0001/footholds.json"));
  EXPECT_TRUE(exists(out + "/msg-0002/footholds.json"));
  const std::string summary = slurp(out + "/summary.csv");
  EXPECT_NE(summary.find("msg-0001,failed,"), std::string::npos) << summary;
  EXPECT_NE(summary.find("msg-0002,ok,"), std::string::npos) << summary;
}

TEST_F(Bag, TimePicksTheNearestMessage) {
  const std::string out = dir_ + "/at_time";
  std::string err;
  ASSERT_EQ(cli("run " + bag_ + " --topic /points --time 0.6" + kPush + " --out " + out, &err), 0)
      << err;
  const json m = json::parse(slurp(out + "/footholds.json"));
  EXPECT_EQ(m["input"]["bag"]["message"], 1);
  EXPECT_EQ(m["input"]["points"].get<int>(), points("stairs_up"));
  // The stairs' first riser (0.15 m at x = 1.5) is in the terrain.
  bool riser = false;
  for (const json& line : m["terrain"])
    for (std::size_t k = 0; k + 1 < line.size(); ++k)
      riser = riser || (std::abs(line[k][0].get<double>() - 1.5) < 0.05 &&
                        line[k + 1][1].get<double>() - line[k][1].get<double>() > 0.1);
  EXPECT_TRUE(riser);
  ASSERT_EQ(
      cli("slice " + bag_ + " --topic /points --time 5" + kPush + " --out " + dir_ + "/p.json",
          &err),
      0)
      << err;
  EXPECT_EQ(json::parse(slurp(dir_ + "/p.json"))["input"]["bag"]["message"], 2);  // the last
}

TEST_F(Bag, AnUpperCaseExtensionIsABagToo) {
  // The loader reads extensions in any case; so do the flag checks and the module choice.
  const std::string upper = dir_ + "/SCENES.BAG";
  std::ofstream(upper, std::ios::binary) << slurp(bag_);
  std::string err;
  ASSERT_EQ(
      cli("run " + upper + " --topic /points --time 0.6" + kPush + " --out " + dir_ + "/u", &err),
      0)
      << err;
  EXPECT_EQ(json::parse(slurp(dir_ + "/u/footholds.json"))["input"]["bag"]["message"], 1);
  ASSERT_EQ(cli("run " + upper + " --topic /points" + kPush + " --out " + dir_ + "/all", &err), 0)
      << err;
  EXPECT_TRUE(exists(dir_ + "/all/msg-0002/footholds.json"));  // one run per message
}

TEST_F(Bag, ManifestRows) {
  const std::string m = dir_ + "/manifest.csv";
  std::ofstream(m) << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,topic,time\n"
                   << "all," << bag_ << ",0,0,1,1.5,0,0,/points,\n"
                   << "one," << bag_ << ",0,0,1,1.5,0,0,/points,1.0\n";
  std::string err;
  ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/batch -q", &err), 0) << err;
  for (const char* run : {"all-msg-0000", "all-msg-0001", "all-msg-0002", "one"})
    EXPECT_TRUE(exists(dir_ + "/batch/" + std::string(run) + "/footholds.json")) << run;
  EXPECT_EQ(json::parse(slurp(dir_ + "/batch/one/footholds.json"))["input"]["bag"]["message"], 2);
}

TEST_F(Bag, BadBagsAreClearErrors) {
  std::string err;
  const std::string out = dir_ + "/never";
  EXPECT_EQ(cli("run " + bag_ + kPush + " --out " + out, &err), 2);
  EXPECT_NE(err.find("needs --topic"), std::string::npos) << err;
  EXPECT_EQ(cli("run " + bag_ + " --topic /velodyne" + kPush + " --out " + out, &err), 3);
  EXPECT_NE(err.find("no message on topic '/velodyne' (the bag has: /chatter, /points)"),
            std::string::npos)
      << err;
  EXPECT_EQ(cli("run " + bag_ + " --topic /chatter --time 0" + kPush + " --out " + out, &err), 3);
  EXPECT_NE(err.find("std_msgs/String, not sensor_msgs/PointCloud2"), std::string::npos) << err;
  // Truncated and garbage bags.
  const std::string full = slurp(bag_);
  std::ofstream(dir_ + "/half.bag", std::ios::binary) << full.substr(0, full.size() / 2);
  EXPECT_EQ(
      cli("run " + dir_ + "/half.bag --topic /points --time 1" + kPush + " --out " + out, &err), 3);
  EXPECT_EQ(err.rfind("footholds: error: cannot load", 0), 0u) << err;
  std::ofstream(dir_ + "/junk.bag", std::ios::binary) << std::string(5000, 'x');
  EXPECT_EQ(
      cli("run " + dir_ + "/junk.bag --topic /points --time 0" + kPush + " --out " + out, &err), 3);
  EXPECT_NE(err.find("not a readable ROS bag"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1);
  EXPECT_FALSE(exists(out));
}

TEST_F(Bag, HostileCloudLayoutsAreRefusedBeforeAnyRead) {
  // Each layout field is checked against the message's data (a row step of 2e9, a point step
  // of 0 for 65536 x 65536 points, a field at byte 1e9 used to crash the reader), and x, y, z
  // of another type than float32 are refused, never read as zeros.
  struct Layout {
    const char* kind;
    const char* fragment;
  };
  for (const Layout& l :
       {Layout{"row_step", "the row step 2000000000 does not fit 2 rows of 5 points in 120 bytes"},
        Layout{"zero_step", "field 'x' lies beyond the point's 0 bytes"},
        Layout{"zero_step_wide", "field 'x' lies beyond the point's 0 bytes"},
        Layout{"far_offset", "field 'x' lies beyond the point's 12 bytes"},
        Layout{"short_data", "truncated: 60 bytes of point data for 10 points"},
        Layout{"float64", "field 'x' is not a single 32-bit float"},
        Layout{"int32", "field 'x' is not a single 32-bit float"}}) {
    const std::string bag = dir_ + "/layout_" + l.kind + ".bag";
    ASSERT_EQ(std::system((std::string(FOOTHOLDS_WRITE_BAG) + " --layout " + l.kind + " " + bag +
                           " /points")
                              .c_str()),
              0);
    const std::string out = dir_ + "/layout_" + l.kind;
    std::string err;
    EXPECT_EQ(cli("run " + bag + " --topic /points --time 0" + kPush + " --out " + out, &err), 3)
        << l.kind << ": " << err;
    EXPECT_EQ(err.rfind("footholds: error: cannot load '" + bag + "': " + l.fragment, 0), 0u)
        << l.kind << ": " << err;
    EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
    EXPECT_TRUE(absentOrEmpty(out)) << l.kind;
    // Over every message (no --time), the message fails alone and is named.
    EXPECT_EQ(cli("run " + bag + " --topic /points" + kPush + " --out " + out, &err), 4) << err;
    EXPECT_NE(err.find("footholds: error: msg-0000: cannot load '" + bag + "': " + l.fragment),
              std::string::npos)
        << err;
  }
}

TEST_F(Bag, AMessageWhoseLengthsLieIsRefusedBeforeItIsRead) {
  // ROS's deserializer sizes a vector from its length field before it checks the bytes: a data
  // length of 4e9 in a 200-byte message would allocate 4 GB. The lengths are checked first.
  const std::string bag = dir_ + "/lying.bag";
  ASSERT_EQ(std::system(
                (std::string(FOOTHOLDS_WRITE_BAG) + " --layout plain " + bag + " /points").c_str()),
            0);
  std::string err;
  ASSERT_EQ(cli("run " + bag +
                    " --topic /points --time 0 --com 0.5,0,1 --vel 1,0,0 --no-images "
                    "-q --out " +
                    dir_ + "/plain",
                &err),
            0)
      << err;
  std::string bytes = slurp(bag);
  // point_step 12, row_step 120, then the data's length 120: made 0xF0000000.
  const std::string steps("\x0c\0\0\0\x78\0\0\0\x78\0\0\0", 12);
  const std::size_t at = bytes.find(steps);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(bytes.find(steps, at + 1), std::string::npos);
  bytes.replace(at + 8, 4, std::string("\0\0\0\xf0", 4));
  std::ofstream(bag, std::ios::binary) << bytes;
  EXPECT_EQ(cli("run " + bag + " --topic /points --time 0 --com 0.5,0,1 --vel 1,0,0 --out " + dir_ +
                    "/lying",
                &err),
            3);
  EXPECT_EQ(err.rfind("footholds: error: cannot load '" + bag +
                          "': message 0 is not a valid "
                          "sensor_msgs/PointCloud2: its data runs past its ",
                      0),
            0u)
      << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
  EXPECT_TRUE(absentOrEmpty(dir_ + "/lying"));
}

TEST_F(Bag, ALibrarysConsoleOutputIsFoldedIntoTheErrorLine) {
  // rosbag prints three lines of its own for a connection header without '=': they join the
  // one error line.
  std::string full = slurp(bag_);
  for (std::size_t at = 0; (at = full.find("md5sum=", at)) != std::string::npos; at += 7)
    full[at + 6] = 'X';
  std::ofstream(dir_ + "/header.bag", std::ios::binary) << full;
  std::string err;
  EXPECT_EQ(cli("run " + dir_ + "/header.bag --topic /points --time 0" + kPush + " --out " + dir_ +
                    "/header",
                &err),
            3);
  EXPECT_EQ(err.rfind("footholds: error: cannot load '" + dir_ +
                          "/header.bag': not a readable "
                          "ROS bag: Error reading connection header (library output: ",
                      0),
            0u)
      << err;
  EXPECT_NE(err.find("invalid TCPROS header"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
  EXPECT_TRUE(absentOrEmpty(dir_ + "/header"));
  // --verbose lists the lines themselves, before the error line.
  EXPECT_EQ(cli("run " + dir_ + "/header.bag --topic /points --time 0 --verbose" + kPush +
                    " --out " + dir_ + "/header",
                &err),
            3);
  EXPECT_NE(err.find("footholds: the libraries printed 2 line(s):\n  Error:   Received an invalid "
                     "TCPROS header."),
            std::string::npos)
      << err;
  EXPECT_LT(err.find("footholds: the libraries printed"), err.find("footholds: error: ")) << err;
  // FOOTHOLDS_LIBRARY_OUTPUT=stderr lets them through as the library wrote them.
  EXPECT_EQ(cli("run " + dir_ + "/header.bag --topic /points --time 0" + kPush + " --out " + dir_ +
                    "/header",
                &err, "FOOTHOLDS_LIBRARY_OUTPUT=stderr "),
            3);
  EXPECT_NE(err.find("invalid TCPROS header"), std::string::npos) << err;
  EXPECT_LT(err.find("invalid TCPROS header"), err.find("footholds: error: ")) << err;
  EXPECT_EQ(err.find("(library output:"), std::string::npos) << err;
}

}  // namespace
