// libFuzzer: the cloud loaders (PCD or PLY, chosen at build time by FUZZ_EXTENSION), on
// bytes written to a file, as users give them.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "common/error.h"
#include "perception/point_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path =
      "/tmp/footholds_fuzz_" + std::to_string(::getpid()) + FUZZ_EXTENSION;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const footholds::perception::LoadedInput in = footholds::perception::loadInput(path);
    if (in.cloud && in.cloud->size() > 0) (void)in.cloud->at(in.cloud->size() - 1);
  } catch (const footholds::Error&) {
  }
  return 0;
}
