// libFuzzer: the batch manifest (CSV) parser. Bad input must be an Error (usage or input),
// never a crash or a hang; every row it accepts has a run name that is safe as a folder and in
// summary.csv and index.html (no '/', no leading '.', '=', '+', '-' or '@', unique).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>

#include "common/error.h"
#include "pipeline/batch.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto rows =
        footholds::pipeline::parseManifest(text, "fuzz.csv", "/nonexistent-footholds-fuzz");
    std::set<std::string> ids;
    for (const auto& r : rows) {
      const std::string& id = r.id;
      const bool bad = id.empty() || id.find('/') != std::string::npos ||
                       std::string(".=+-@").find(id[0]) != std::string::npos ||
                       !ids.insert(id).second;
      if (bad) {
        std::fprintf(stderr, "fuzz_manifest: unsafe or repeated run name '%s'\n", id.c_str());
        std::abort();
      }
    }
  } catch (const footholds::Error& e) {
    if (e.kind() == footholds::ErrorKind::kInternal) {
      std::fprintf(stderr, "fuzz_manifest: internal error: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
