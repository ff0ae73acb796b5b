// libFuzzer: the capture solver on arbitrary finite states and terrains (bytes read as
// doubles), with every limit checked; results must stay finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "capture/enumerate.h"
#include "common/error.h"

namespace {

struct Reader {
  const uint8_t* d;
  size_t n, i = 0;
  double next() {
    double v = 0.0;
    if (i + 8 <= n) std::memcpy(&v, d + i, 8);
    i += 8;
    // Map to a finite value of a plausible magnitude, keeping extremes possible.
    if (!std::isfinite(v)) v = 0.0;
    return std::fmod(v, 1e6);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace footholds::capture;
  if (size < 8 * 8) return 0;
  Reader r{data, size};
  State s{r.next(), r.next(), r.next(), r.next()};
  Terrain t;
  const int lines = 1 + static_cast<int>(std::fabs(r.next())) % 3;
  for (int l = 0; l < lines && r.i < size; ++l) {
    Polyline p;
    const int n = 2 + static_cast<int>(std::fabs(r.next())) % 6;
    for (int k = 0; k < n; ++k) p.push_back({r.next(), r.next()});
    t.push_back(p);
  }
  CaptureOptions opt;
  opt.resolution = std::max(1e-3, std::fabs(r.next()));
  opt.max_grid_points = 20000;
  opt.limits = defaultRobotLimits();  // every check on
  try {
    const TerrainIndex index(t);
    std::vector<Candidate> out;
    enumerateCandidates(index, s, opt, out);
    for (const Candidate& c : out)
      if (!std::isfinite(c.a) || !std::isfinite(c.com_height) || !std::isfinite(c.x))
        __builtin_trap();
    (void)firstCapturePoint(index, s, 0.0, opt);
    if (out.size() <= 5) {  // the shooting method on small problems, with bounded effort
      opt.method = Method::kShooting;
      opt.shooting.dt = 0.005;
      opt.shooting.horizon = 2.0;
      opt.shooting.max_iterations = 30;
      opt.max_grid_points = 100;  // shooting is slow per candidate: keep iterations short
      enumerateCandidates(index, s, opt, out);
    }
  } catch (const footholds::Error&) {
  }
  return 0;
}
