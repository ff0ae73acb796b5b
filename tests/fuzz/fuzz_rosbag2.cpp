// libFuzzer: a ROS 2 recording's .db3 (SQLite) and metadata.yaml readers (perception/rosbag2.h)
// on arbitrary bytes. The first byte chooses: even, the rest is a .db3 file; odd, the rest is
// the metadata.yaml of a folder that holds a copy of a small valid .db3 (rec.db3). Bad input
// must be an Error (input); what opens must index messages in time order, counted per topic,
// each readable to exactly its size. A violation aborts (a finding).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "perception/rosbag2.h"

#define REQUIRE(ok)                                                                     \
  do {                                                                                  \
    if (!(ok)) {                                                                        \
      std::fprintf(stderr, "fuzz_rosbag2: invariant at line %d: %s\n", __LINE__, #ok); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)

namespace {

std::string g_dir;  // this process's scratch folder

void writeFile(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  char tmpl[] = "/tmp/fuzz_rosbag2_XXXXXX";
  const char* d = ::mkdtemp(tmpl);
  if (!d) std::abort();
  g_dir = d;
  // The folder's recording: the bundled walk's .db3 (metadata inputs may name it).
  std::ifstream in(std::string(FOOTHOLDS_DATASETS) + "/ros2/walk_db3/walk_db3_0.db3",
                   std::ios::binary);
  std::ofstream(g_dir + "/rec.db3", std::ios::binary) << in.rdbuf();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace ros2 = footholds::perception::ros2;
  if (size < 1) return 0;
  const bool metadata = data[0] & 1;
  const std::string path = metadata ? g_dir : g_dir + "/input.db3";
  writeFile(metadata ? g_dir + "/metadata.yaml" : path, data + 1, size - 1);
  try {
    const ros2::Recording rec(path);
    std::size_t counted = 0;
    for (const ros2::Topic& t : rec.topics()) counted += t.messages;
    REQUIRE(counted == rec.entries().size());
    std::uint64_t last = 0;
    std::size_t n = 0;
    for (const ros2::Entry& e : rec.entries()) {
      REQUIRE(e.log_time >= last);
      last = e.log_time;
      REQUIRE(e.topic < rec.topics().size());
      if (++n > 64) break;  // enough of a large index
      try {
        REQUIRE(rec.read(e).size() == e.size);
      } catch (const footholds::Error& err) {
        REQUIRE(err.kind() == footholds::ErrorKind::kInput);
      }
    }
  } catch (const footholds::Error& e) {
    REQUIRE(e.kind() == footholds::ErrorKind::kInput || e.kind() == footholds::ErrorKind::kUsage);
  }
  return 0;
}
