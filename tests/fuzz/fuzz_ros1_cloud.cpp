// libFuzzer: a ROS 1 bag's sensor_msgs/PointCloud2 message, as its serialized bytes, through
// the reader `footholds run x.bag` uses (perception::detail::decodeRos1Cloud): its lengths
// checked before ROS's deserializer sizes vectors from them, then every layout field (widths,
// steps, offsets, types) against the data. Bad input must be an Error (input), never a crash
// or an allocation beyond the message's size; a cloud that loads has the message's points.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "common/error.h"
#include "perception/detail/impl.h"
#include "perception/point_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace p = footholds::perception;
  try {
    p::detail::Ros1CloudHeader h;
    const p::PointCloud c = p::detail::decodeRos1Cloud("fuzz.bag", "message 0", data, size, &h);
    if (c.size() != h.points || c.size() * 12 > size) {
      std::fprintf(stderr, "fuzz_ros1_cloud: %zu points from a %zu-byte message declaring %zu\n",
                   c.size(), size, h.points);
      std::abort();
    }
  } catch (const footholds::Error& e) {
    if (e.kind() != footholds::ErrorKind::kInput) {
      std::fprintf(stderr, "fuzz_ros1_cloud: not an input error: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
