// ROS 2 recordings: the readers (perception/rosbag2.h, perception/ros2_msgs.h) and the CLI on
// recordings written by independent implementations (datasets/ros2, written by
// tools/ros2_fixtures/make_fixtures.js with the MCAP reference library, the ROS 2 CDR
// serializer and SQLite), checked against what the writer recorded (walk_truth.json) and
// against the same cloud from a PCD.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/error.h"
#include "perception/mcap_writer.h"
#include "perception/point_cloud.h"
#include "perception/ros2_msgs.h"
#include "perception/rosbag2.h"
#include "test_support.h"

namespace {

namespace ros2 = footholds::perception::ros2;
using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;
using nlohmann::json;

const std::string kDir = std::string(FOOTHOLDS_DATASETS) + "/ros2/";
/// Every form of the same recording.
const char* kForms[] = {"walk_zstd.mcap",        "walk_lz4.mcap", "walk_uncompressed.mcap",
                        "walk_mcap_folder",      "walk_db3",      "walk_db3/walk_db3_0.db3",
                        "walk_db3/metadata.yaml"};
const char* kCloudTopic = "/camera/points";
/// The camera looks down 0.5 rad: --up levels its frame (up = (-sin 0.5, 0, cos 0.5)).
const char* kPush = " --up -0.479426,0,0.877583 --com 0.6,0,-0.25 --vel 1.6,0,0";

json truth() { return json::parse(slurp(kDir + "walk_truth.json")); }

double yawOf(const std::array<double, 4>& q) {
  return std::atan2(2.0 * (q[3] * q[2] + q[0] * q[1]), 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]));
}

/// The one message of `topic` whose header stamp is `stamp` [s].
template <typename Decode>
auto messageAt(const ros2::Recording& rec, const std::string& topic, double stamp, Decode decode) {
  for (const ros2::Entry& e : rec.entries(topic)) {
    const std::vector<std::uint8_t> b = rec.read(e);
    auto m = decode(b);
    if (std::fabs(m.header.seconds() - stamp) < 1e-6) return m;
  }
  ADD_FAILURE() << "no " << topic << " message at " << stamp;
  return decltype(decode(std::vector<std::uint8_t>{})){};
}

TEST(Ros2Reader, EveryStorageHoldsTheSameMessagesByteForByte) {
  const ros2::Recording ref(kDir + kForms[0]);
  ASSERT_EQ(ref.topics().size(), 4u);
  // 71 poses and velocities at 50 Hz, 3 clouds, one static transform (make_fixtures.js).
  std::map<std::string, std::size_t> want = {
      {"/tf", 71}, {"/odom", 71}, {kCloudTopic, 3}, {"/tf_static", 1}};
  for (const ros2::Topic& t : ref.topics()) {
    EXPECT_EQ(t.messages, want[t.name]) << t.name;
    EXPECT_EQ(t.encoding, "cdr");
  }
  for (const char* form : kForms) {
    SCOPED_TRACE(form);
    const ros2::Recording rec(kDir + form);
    EXPECT_EQ(rec.storage(), std::string(form).find("db3") != std::string::npos ? "db3" : "mcap");
    ASSERT_EQ(rec.entries().size(), ref.entries().size());
    EXPECT_EQ(rec.startTime(), ref.startTime());
    for (std::size_t i = 0; i < ref.entries().size(); ++i) {
      const ros2::Entry& a = ref.entries()[i];
      const ros2::Entry& b = rec.entries()[i];
      ASSERT_EQ(a.log_time, b.log_time) << i;
      ASSERT_EQ(ref.topics()[a.topic].name, rec.topics()[b.topic].name) << i;
      ASSERT_EQ(ref.topics()[a.topic].type, rec.topics()[b.topic].type) << i;
      ASSERT_EQ(ref.read(a), rec.read(b)) << i;
    }
  }
}

// The MCAP writer (--mcap's container) read back by the reader: every message, in order, byte
// for byte, over many chunks and uncompressed; its summary is checked by the MCAP reference
// reader (tests/mcap/check_mcap.js).
TEST(McapWriter, TheReaderGetsBackEveryMessage) {
  namespace mcap = footholds::perception::mcap;
  for (const auto compression :
       {mcap::Writer::Compression::kZstd, mcap::Writer::Compression::kNone}) {
    for (const std::size_t chunk : {std::size_t{1} << 20, std::size_t{300}}) {
      mcap::Writer w("ros2", "test", compression, chunk);
      const std::uint16_t s1 = w.addSchema("a/msg/A", "ros2msg", "int32 x");
      const std::uint16_t s2 = w.addSchema("b/msg/B", "ros2msg", "string y");
      const std::uint16_t c[3] = {w.addChannel(s1, "/one", "cdr"), w.addChannel(s2, "/two", "cdr"),
                                  w.addChannel(s1, "/three", "cdr", {{"k", "v"}})};
      std::vector<std::vector<std::uint8_t>> sent;
      std::vector<std::size_t> topic;
      for (int i = 0; i < 200; ++i) {
        std::vector<std::uint8_t> msg(static_cast<std::size_t>(i % 37) + 1);
        for (std::size_t k = 0; k < msg.size(); ++k) msg[k] = static_cast<std::uint8_t>(i * 7 + k);
        const std::size_t t = static_cast<std::size_t>(i % 3);
        w.addMessage(c[t], 1000 + 10 * static_cast<std::uint64_t>(i), 5, msg);
        sent.push_back(msg);
        topic.push_back(t);
      }
      EXPECT_EQ(w.messageCount(), 200u);
      const std::string file = w.finish();
      const ros2::Recording rec = ros2::Recording::fromMcapBytes(
          std::vector<std::uint8_t>(file.begin(), file.end()), "written.mcap");
      ASSERT_EQ(rec.topics().size(), 3u);
      EXPECT_EQ(rec.topics()[0].name, "/one");
      EXPECT_EQ(rec.topics()[1].type, "b/msg/B");
      EXPECT_EQ(rec.topics()[2].encoding, "cdr");
      ASSERT_EQ(rec.entries().size(), 200u);
      for (std::size_t i = 0; i < 200; ++i) {
        const ros2::Entry& e = rec.entries()[i];
        EXPECT_EQ(e.log_time, 1000 + 10 * i);
        EXPECT_EQ(rec.topics()[e.topic].name, rec.topics()[topic[i]].name);
        EXPECT_EQ(rec.read(e), sent[i]) << i;
      }
      // Small chunks: many of them, each a chunk of the reader's index.
      if (chunk == 300) EXPECT_GT(rec.entries().back().chunk, 10u);
    }
  }
}

TEST(Ros2Reader, AWalModeDb3IsReadWithoutFilesBesideIt) {
  // The walk's .db3 switched to write-ahead logging (as a recorder may leave it), in a folder
  // whose name a URI would misread: read as the original, and nothing created beside it.
  const std::string dir = footholds::testing::makeTempDir("footholds_wal_") + "/a#b?c%2e";
  ASSERT_EQ(std::system(("mkdir -p '" + dir + "' && cp " + kDir + "walk_db3/walk_db3_0.db3 '" +
                         dir + "/rec.db3'")
                            .c_str()),
            0);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/rec.db3").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "PRAGMA journal_mode=WAL;", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  ASSERT_FALSE(footholds::testing::exists(dir + "/rec.db3-wal"));
  const ros2::Recording ref(kDir + "walk_db3/walk_db3_0.db3");
  const ros2::Recording rec(dir + "/rec.db3");
  ASSERT_EQ(rec.entries().size(), ref.entries().size());
  for (std::size_t i = 0; i < ref.entries().size(); ++i)
    ASSERT_EQ(ref.read(ref.entries()[i]), rec.read(rec.entries()[i])) << i;
  for (const char* side : {"-shm", "-wal", "-journal"})
    EXPECT_FALSE(footholds::testing::exists(dir + "/rec.db3" + side)) << side;
  footholds::testing::removeTree(dir.substr(0, dir.rfind('/')));
}

TEST(Ros2Reader, CloudTimesAndCountsAreTheRecordedOnes) {
  const json t = truth();
  const std::string pcd_points =
      std::to_string(footholds::perception::loadInput(kDir + "walk_cloud0.pcd").points);
  for (const char* form : kForms) {
    SCOPED_TRACE(form);
    const auto msgs = footholds::perception::listBagMessages(kDir + form, kCloudTopic);
    ASSERT_EQ(msgs.size(), t["clouds"].size());
    for (std::size_t i = 0; i < msgs.size(); ++i) {
      EXPECT_EQ(msgs[i].index, i);
      EXPECT_NEAR(msgs[i].time, t["clouds"][i]["log_time_since_start"].get<double>(), 1e-9);
      EXPECT_EQ(std::to_string(msgs[i].points), pcd_points);
    }
  }
}

TEST(Ros2Msgs, PosesAndVelocitiesDecodeToWhatWasWritten) {
  const json t = truth();
  const ros2::Recording rec(kDir + "walk_zstd.mcap");
  for (const json& c : t["clouds"]) {
    const double stamp = c["stamp"].get<double>();
    SCOPED_TRACE(stamp);
    const auto tf = messageAt(rec, "/tf", stamp, [](const std::vector<std::uint8_t>& b) {
      const auto ts = ros2::decodeTfMessage(b.data(), b.size());
      return ts.empty() ? ros2::TransformStamped{} : ts.front();
    });
    EXPECT_EQ(tf.header.frame_id, "odom");
    EXPECT_EQ(tf.child_frame_id, "base_link");
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(tf.transform.translation[k], c["base_position"][k].get<double>(), 1e-12);
    EXPECT_NEAR(yawOf(tf.transform.rotation), c["base_yaw"].get<double>(), 1e-12);
    const auto od = messageAt(rec, "/odom", stamp, [](const std::vector<std::uint8_t>& b) {
      return ros2::decodeOdometry(b.data(), b.size());
    });
    EXPECT_EQ(od.child_frame_id, "base_link");
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(od.pose.translation[k], c["base_position"][k].get<double>(), 1e-12);
    // The twist is in the base frame: the world velocity rotated by the heading.
    const double yaw = c["base_yaw"].get<double>();
    EXPECT_NEAR(od.linear[0] * std::cos(yaw), c["base_velocity"][0].get<double>(), 1e-12);
    EXPECT_NEAR(od.linear[0] * std::sin(yaw), c["base_velocity"][1].get<double>(), 1e-12);
    EXPECT_NEAR(od.angular[2], c["yaw_rate"].get<double>(), 1e-12);
  }
  const std::vector<ros2::Entry> st = rec.entries("/tf_static");
  ASSERT_EQ(st.size(), 1u);
  const std::vector<std::uint8_t> b = rec.read(st[0]);
  const auto ts = ros2::decodeTfMessage(b.data(), b.size());
  ASSERT_EQ(ts.size(), 1u);
  EXPECT_EQ(ts[0].child_frame_id, "camera_link");
  const double pitch = t["camera_in_base"]["pitch"].get<double>();
  EXPECT_NEAR(ts[0].transform.rotation[1], std::sin(pitch / 2), 1e-12);
  EXPECT_NEAR(ts[0].transform.rotation[3], std::cos(pitch / 2), 1e-12);
}

TEST(Ros2Msgs, EveryTruncationIsAnInputError) {
  const ros2::Recording rec(kDir + "walk_zstd.mcap");
  for (const char* topic : {"/tf", "/odom", kCloudTopic}) {
    const std::vector<std::uint8_t> full = rec.read(rec.entries(topic).front());
    // The cloud's points take most of it: every cut in its first and last 300 bytes.
    for (std::size_t n = 0; n < full.size(); n += (n < 300 || n + 300 > full.size()) ? 1 : 97) {
      const std::string what = std::string(topic) + " cut at " + std::to_string(n);
      try {
        if (topic == std::string("/tf"))
          (void)ros2::decodeTfMessage(full.data(), n);
        else if (topic == std::string("/odom"))
          (void)ros2::decodeOdometry(full.data(), n);
        else
          (void)ros2::decodePointCloud2(full.data(), n);
        ADD_FAILURE() << what << " decoded";
      } catch (const footholds::Error& e) {
        EXPECT_EQ(e.kind(), footholds::ErrorKind::kInput) << what;
      }
    }
  }
  std::vector<std::uint8_t> cloud = rec.read(rec.entries(kCloudTopic).front());
  cloud[1] = 0x03;  // an encapsulation footholds does not read (parameter-list CDR)
  try {
    (void)ros2::decodePointCloud2(cloud.data(), cloud.size());
    ADD_FAILURE() << "decoded";
  } catch (const footholds::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown CDR encapsulation 0x0003"), std::string::npos)
        << e.what();
  }
}

/// The error of opening `path`, or "" if it opened.
std::string openError(const std::string& path) {
  try {
    const ros2::Recording rec(path);
    for (const ros2::Entry& e : rec.entries()) (void)rec.read(e);
    return "";
  } catch (const footholds::Error& e) {
    EXPECT_EQ(e.kind(), footholds::ErrorKind::kInput);
    return e.what();
  }
}

TEST(Ros2Reader, HostileDb3AndMetadataEndAtOnce) {
  const std::string dir = makeTempDir("footholds_ros2_hostile_");
  // A .db3 whose topics is a recursive view without end: refused before any query of it.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/view.db3").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, "
                         "timestamp INTEGER, data BLOB);"
                         "CREATE VIEW topics AS WITH RECURSIVE r(id, name, type, "
                         "serialization_format) AS (SELECT 1, 'a', 'b', 'cdr' UNION ALL SELECT "
                         "id + 1, name, type, serialization_format FROM r) SELECT * FROM r;",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(openError(dir + "/view.db3").find("not both tables"), std::string::npos);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  // metadata.yaml as a FIFO (it would block the open) and as a 5 MiB file: refused at once.
  ASSERT_EQ(std::system(("mkdir -p '" + dir + "/fifo' '" + dir + "/big' && mkfifo '" + dir +
                         "/fifo/metadata.yaml'")
                            .c_str()),
            0);
  EXPECT_NE(openError(dir + "/fifo").find("is not a regular file"), std::string::npos);
  std::ofstream(dir + "/big/metadata.yaml") << std::string(5 << 20, '#');
  EXPECT_NE(openError(dir + "/big").find("larger than 4 MiB"), std::string::npos);
  removeTree(dir);
}

TEST(Ros2Reader, CorruptRecordingsAreClearErrors) {
  const std::string dir = makeTempDir("footholds_ros2_bad_");
  const std::string zstd = slurp(kDir + "walk_zstd.mcap");
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir + "/" + name, std::ios::binary) << bytes;
    return dir + "/" + name;
  };
  EXPECT_NE(openError(write("half.mcap", zstd.substr(0, zstd.size() / 2))).find("truncated"),
            std::string::npos);
  EXPECT_NE(openError(write("text.mcap", "hello, not a recording\n")).find("not an MCAP file"),
            std::string::npos);
  EXPECT_NE(openError(write("empty.mcap", "")).find("empty"), std::string::npos);
  // A flipped byte inside the first chunk's compressed data: zstd or the CRC says so.
  std::string flipped = zstd;
  const std::size_t chunk = flipped.find('\x06', 8);  // the first chunk record's opcode
  ASSERT_NE(chunk, std::string::npos);
  flipped[chunk + 200] = static_cast<char>(flipped[chunk + 200] ^ 0x5a);
  const std::string e = openError(write("flipped.mcap", flipped));
  EXPECT_TRUE(e.find("corrupt") != std::string::npos) << e;
  // The first chunk claiming 2 GiB uncompressed from its few kilobytes (as 16 chunks of 1 GiB of
  // zeros would, each inflated whole): refused at once, before any inflation.
  std::string bomb = zstd;
  const std::uint64_t huge = std::uint64_t{1} << 31;
  for (int b = 0; b < 8; ++b)
    bomb[chunk + 1 + 8 + 16 + static_cast<std::size_t>(b)] = static_cast<char>(huge >> (8 * b));
  const auto t0 = std::chrono::steady_clock::now();
  struct rusage before {
  }, after{};
  ::getrusage(RUSAGE_SELF, &before);
  const std::string eb = openError(write("bomb.mcap", bomb));
  ::getrusage(RUSAGE_SELF, &after);
  EXPECT_NE(eb.find("a decompression bomb"), std::string::npos) << eb;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 100 * 1024) << "kB more at the peak";
  EXPECT_NE(openError(write("garbage.db3", "SQLite format 3 but not really")).find("SQLite3"),
            std::string::npos);
  // Folders.
  std::system(("mkdir -p '" + dir + "/nometa' '" + dir + "/zipped' '" + dir + "/missing'").c_str());
  EXPECT_NE(openError(dir + "/nometa").find("without metadata.yaml"), std::string::npos);
  std::string meta = slurp(kDir + "walk_db3/metadata.yaml");
  std::ofstream(dir + "/missing/metadata.yaml") << meta;
  EXPECT_NE(openError(dir + "/missing").find("is missing"), std::string::npos);
  const std::string mode = "compression_mode: \"\"";
  meta.replace(meta.find(mode), mode.size(), "compression_mode: FILE");
  std::ofstream(dir + "/zipped/metadata.yaml") << meta;
  EXPECT_NE(openError(dir + "/zipped").find("compression"), std::string::npos);
  removeTree(dir);
}

class Ros2Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = makeTempDir("footholds_ros2_"); }
  static void TearDownTestSuite() { removeTree(dir_); }
  static int cli(const std::string& args, std::string* err = nullptr) {
    const footholds::testing::CliRun r = runFootholds(args, dir_);
    if (err) *err = r.err;
    return r.code;
  }
  /// A foothold map without its input section (which names the file it came from) and its
  /// timings.
  static json withoutInput(const std::string& path) {
    json m = json::parse(slurp(path));
    m.erase("input");
    m.erase("timings_ms");
    return m;
  }
  static std::string dir_;
};
std::string Ros2Cli::dir_;

TEST_F(Ros2Cli, EveryFormGivesTheFootholdsOfTheSameCloudFromAPcd) {
  std::string err;
  ASSERT_EQ(
      cli("run " + kDir + "walk_cloud0.pcd" + kPush + " --no-images --out " + dir_ + "/pcd", &err),
      0)
      << err;
  const json want = withoutInput(dir_ + "/pcd/footholds.json");
  ASSERT_GE(want["capture"]["candidates"].size(), 10u);
  for (std::size_t i = 0; i < std::size(kForms); ++i) {
    SCOPED_TRACE(kForms[i]);
    const std::string out = dir_ + "/form" + std::to_string(i);
    ASSERT_EQ(cli("run " + kDir + kForms[i] + " --topic /camera/points --time 0" + kPush +
                      " --no-images --out " + out,
                  &err),
              0)
        << err;
    EXPECT_EQ(withoutInput(out + "/footholds.json"), want);
    const json in = json::parse(slurp(out + "/footholds.json"))["input"];
    EXPECT_EQ(in["format"],
              std::string(kForms[i]).find("db3") != std::string::npos ? "db3" : "mcap");
    EXPECT_EQ(in["bag"]["message"], 0);
  }
}

TEST_F(Ros2Cli, RunMakesOneRunPerMessageWithItsHeader) {
  const json t = truth();
  const std::string out = dir_ + "/per_message";
  std::string err;
  ASSERT_EQ(cli("run " + kDir + "walk_lz4.mcap --topic /camera/points" + kPush +
                    " --no-images --out " + out,
                &err),
            0)
      << err;
  for (std::size_t i = 0; i < 3; ++i) {
    const json in =
        json::parse(slurp(out + "/msg-000" + std::to_string(i) + "/footholds.json"))["input"];
    EXPECT_EQ(in["bag"]["topic"], "/camera/points");
    EXPECT_EQ(in["bag"]["message"], i);
    EXPECT_EQ(in["bag"]["frame_id"], "camera_link");
    EXPECT_NEAR(in["bag"]["stamp"].get<double>(), t["clouds"][i]["stamp"].get<double>(), 1e-6);
    EXPECT_NEAR(in["bag"]["time"].get<double>(),
                t["clouds"][i]["log_time_since_start"].get<double>(), 1e-9);
  }
  EXPECT_FALSE(exists(out + "/msg-0003"));
}

TEST_F(Ros2Cli, ManifestRows) {
  const std::string m = dir_ + "/manifest.csv";
  std::ofstream(m) << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,topic,time\n"
                   << "all," << kDir << "walk_db3,0.6,0,-0.25,1.6,0,0,/camera/points,\n"
                   << "one," << kDir << "walk_zstd.mcap,0.6,0,-0.25,1.6,0,0,/camera/points,0.75\n";
  std::string err;
  ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/batch -q", &err), 0) << err;
  for (const char* run : {"all-msg-0000", "all-msg-0001", "all-msg-0002", "one"})
    EXPECT_TRUE(exists(dir_ + "/batch/" + std::string(run) + "/footholds.json")) << run;
  EXPECT_EQ(json::parse(slurp(dir_ + "/batch/one/footholds.json"))["input"]["bag"]["message"], 1);
}

TEST_F(Ros2Cli, BadRequestsAreClearErrors) {
  std::string err;
  const std::string out = dir_ + "/never";
  const std::string mcap = kDir + "walk_zstd.mcap";
  EXPECT_EQ(cli("run " + mcap + kPush + " --out " + out, &err), 2);
  EXPECT_NE(err.find("needs --topic"), std::string::npos) << err;
  EXPECT_EQ(cli("run " + mcap + " --topic /velodyne" + kPush + " --out " + out, &err), 3);
  EXPECT_NE(err.find("no message on topic '/velodyne' (the recording has: /tf_static, /tf, "
                     "/odom, /camera/points)"),
            std::string::npos)
      << err;
  EXPECT_EQ(cli("run " + mcap + " --topic /tf --time 0" + kPush + " --out " + out, &err), 3);
  EXPECT_NE(err.find("holds tf2_msgs/msg/TFMessage, not sensor_msgs/msg/PointCloud2"),
            std::string::npos)
      << err;
  EXPECT_EQ(cli("run " + kDir + kPush + " --out " + out, &err), 3);
  EXPECT_NE(err.find("it is a directory (not a rosbag2 folder: no metadata.yaml)"),
            std::string::npos)
      << err;
  EXPECT_EQ(cli("run " + kDir + "walk_cloud0.pcd --topic /points" + kPush + " --out " + out, &err),
            2);
  EXPECT_NE(err.find("is for a recording"), std::string::npos) << err;
  EXPECT_FALSE(exists(out));
}

}  // namespace
