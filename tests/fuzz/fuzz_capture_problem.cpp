// libFuzzer: the capture problem file (JSON) through parsing and the exact solver.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "pipeline/capture_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace footholds;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    pipeline::CaptureProblem p = pipeline::parseCaptureProblem(text, "fuzz.json");
    // Bound the work: a valid file may ask for millions of candidates or shooting steps, which
    // the CLI would run (slowly) but a fuzzer iteration must not.
    p.options.max_grid_points = 20000;
    p.options.method = capture::Method::kExact;
    pipeline::CaptureRequest req;
    req.curvature = 1.0;
    req.target = capture::Point2{p.state.x + 0.3, p.state.z - 0.8};
    const pipeline::CaptureReport r = pipeline::solveCaptureProblem(p, req);
    for (const capture::Candidate& c : r.candidates)
      if (!std::isfinite(c.x) || !std::isfinite(c.z) || !std::isfinite(c.a) ||
          !std::isfinite(c.com_height))
        __builtin_trap();  // a NaN or Inf in a result is a bug
    (void)pipeline::captureResultJson(p, req, r);
  } catch (const Error&) {
    // documented errors are fine
  }
  return 0;
}
