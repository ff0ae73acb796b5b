// libFuzzer: the CDR decoders of the ROS 2 messages (perception/ros2_msgs.h). The first byte
// picks the type (0 PointCloud2, 1 TFMessage, 2 Odometry), the rest is the message. Bad input
// must be an Error (input), never a crash or an allocation beyond the message's size; what
// decodes must fit in the bytes it came from. A violation aborts (a finding).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "common/error.h"
#include "perception/ros2_msgs.h"

#define REQUIRE(ok)                                                                \
  do {                                                                             \
    if (!(ok)) {                                                                   \
      std::fprintf(stderr, "fuzz_cdr: invariant at line %d: %s\n", __LINE__, #ok); \
      std::abort();                                                                \
    }                                                                              \
  } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace ros2 = footholds::perception::ros2;
  if (size < 1) return 0;
  const uint8_t* p = data + 1;
  const size_t n = size - 1;
  try {
    switch (data[0] % 3) {
      case 0: {
        const ros2::PointCloud2 m = ros2::decodePointCloud2(p, n);
        REQUIRE(m.data.size() <= n);
        REQUIRE(m.fields.size() * 13 <= n);
        std::size_t names = 0;
        for (const ros2::PointField& f : m.fields) names += f.name.size();
        REQUIRE(names <= n);
        break;
      }
      case 1: {
        const auto ts = ros2::decodeTfMessage(p, n);
        REQUIRE(ts.size() * 68 <= n);
        break;
      }
      default:
        (void)ros2::decodeOdometry(p, n);
    }
  } catch (const footholds::Error& e) {
    REQUIRE(e.kind() == footholds::ErrorKind::kInput);
  }
  return 0;
}
