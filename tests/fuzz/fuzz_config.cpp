// libFuzzer: the configuration file (YAML).
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "pipeline/config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)footholds::pipeline::parseConfig(text, "fuzz.yaml");
  } catch (const footholds::Error&) {
  }
  return 0;
}
