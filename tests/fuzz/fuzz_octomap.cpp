// libFuzzer: the OctoMap readers (.bt and .ot) and the slice of what they load. The first
// byte picks the format (even: .bt, odd: .ot), the rest is the file. Bad input must be an Error
// (input), never a crash, a hang or a huge allocation (a pruned leaf as large as the map, a
// tree 200,000 levels deep, a resolution of 1e-30 were all once one); what loads is sliced
// along a fixed push plane, which must give finite samples.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "common/error.h"
#include "perception/perception.h"
#include "perception/point_cloud.h"
#include "perception/push_plane.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace p = footholds::perception;
  if (size < 1) return 0;
  const std::string path = "/tmp/footholds_fuzz_octomap_" + std::to_string(::getpid()) +
                           (data[0] % 2 == 0 ? ".bt" : ".ot");
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  try {
    const p::LoadedInput in = p::loadInput(path);
    const p::PushPlane plane = p::PushPlane::make({0.0, 0.0, 1.0}, {1.0, 0.0, 0.0});
    const p::PerceptionResult r = p::runPerception(in, 0.0, plane, std::nullopt, {});
    for (const auto& run : r.profile.runs)
      for (const auto& s : run)
        if (!std::isfinite(s.x) || !std::isfinite(s.z)) {
          std::fprintf(stderr, "fuzz_octomap: a sample is not finite\n");
          std::abort();
        }
  } catch (const footholds::Error& e) {
    if (e.kind() == footholds::ErrorKind::kInternal) {
      std::fprintf(stderr, "fuzz_octomap: internal error: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
