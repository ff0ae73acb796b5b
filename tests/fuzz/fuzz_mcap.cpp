// libFuzzer: the MCAP reader (perception/rosbag2.h) on arbitrary bytes, then every message it
// indexes read back and decoded as its topic's type (perception/ros2_msgs.h). Bad input must
// be an Error (input); the index must hold what it claims: messages in time order, counted per
// topic, each readable to exactly its size. A violation aborts (a finding).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "common/error.h"
#include "perception/ros2_msgs.h"
#include "perception/rosbag2.h"

#define REQUIRE(ok)                                                                 \
  do {                                                                              \
    if (!(ok)) {                                                                    \
      std::fprintf(stderr, "fuzz_mcap: invariant at line %d: %s\n", __LINE__, #ok); \
      std::abort();                                                                 \
    }                                                                               \
  } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace ros2 = footholds::perception::ros2;
  try {
    const ros2::Recording rec =
        ros2::Recording::fromMcapBytes(std::vector<std::uint8_t>(data, data + size), "fuzz.mcap");
    std::size_t counted = 0;
    for (const ros2::Topic& t : rec.topics()) counted += t.messages;
    REQUIRE(counted == rec.entries().size());
    std::uint64_t last = 0;
    for (const ros2::Entry& e : rec.entries()) {
      REQUIRE(e.log_time >= last);
      last = e.log_time;
      REQUIRE(e.topic < rec.topics().size());
      std::vector<std::uint8_t> bytes;
      try {
        bytes = rec.read(e);
      } catch (const footholds::Error& err) {
        REQUIRE(err.kind() == footholds::ErrorKind::kInput);
        continue;
      }
      REQUIRE(bytes.size() == e.size);
      const std::vector<std::uint8_t> head = rec.read(e, 16);  // a prefix read agrees
      REQUIRE(head.size() == std::min<std::size_t>(16, bytes.size()));
      REQUIRE(std::equal(head.begin(), head.end(), bytes.begin()));
      const std::string& type = rec.topics()[e.topic].type;
      try {
        if (type == "sensor_msgs/msg/PointCloud2") {
          const ros2::PointCloud2 m = ros2::decodePointCloud2(bytes.data(), bytes.size());
          REQUIRE(m.data.size() <= bytes.size());
          REQUIRE(ros2::pointCloud2Points(bytes.data(), bytes.size()) ==
                  static_cast<std::size_t>(m.width) * m.height);
        } else if (type == "tf2_msgs/msg/TFMessage") {
          REQUIRE(ros2::decodeTfMessage(bytes.data(), bytes.size()).size() <= bytes.size());
        } else if (type == "nav_msgs/msg/Odometry") {
          (void)ros2::decodeOdometry(bytes.data(), bytes.size());
        }
      } catch (const footholds::Error& err) {
        REQUIRE(err.kind() == footholds::ErrorKind::kInput);
      }
    }
  } catch (const footholds::Error& err) {
    REQUIRE(err.kind() == footholds::ErrorKind::kInput);
  }
  return 0;
}
