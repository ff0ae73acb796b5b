// libFuzzer: the edge placement of the slice (perception/edges.h) on arbitrary bins and strip
// points, the gaps bridged by rays to those points (perception/bridge.h), then the
// simplification and the terrain index on each profile. Checks the invariants the rest relies
// on: finite values, samples increasing within a run, steps and inferred spans strictly
// inside their run, runs that do not overlap, uncertainties >= 0, and a terrain whose
// uncertainties have its shape. A violation aborts (a finding).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "capture/terrain_index.h"
#include "common/error.h"
#include "perception/bridge.h"
#include "perception/edges.h"
#include "terrain2d/simplify.h"

namespace {}  // namespace

/// An invariant: on violation, say which (line) and abort (a finding).
#define REQUIRE(ok)                                                                  \
  do {                                                                               \
    if (!(ok)) {                                                                     \
      std::fprintf(stderr, "fuzz_edges: invariant at line %d: %s\n", __LINE__, #ok); \
      std::abort();                                                                  \
    }                                                                                \
  } while (0)

namespace {

/// The next float from the input, made finite and bounded to +-5 (metres).
float next(const uint8_t*& p, const uint8_t* end) {
  if (end - p < 4) return 0.f;
  float v;
  std::memcpy(&v, p, 4);
  p += 4;
  if (!std::isfinite(v)) return 0.f;
  return std::fmod(v, 5.f);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using footholds::capture::Point2;
  if (size < 2) return 0;
  const uint8_t* p = data + 2;
  const uint8_t* end = data + size;
  // Bins on the 2 cm grid: a byte per bin says the gap before it (0-3 steps) and the
  // following float its height. Points: (s, z) pairs from the rest.
  const std::size_t n_bins = std::min<std::size_t>(data[0], (size - 2) / 5);
  std::vector<Point2> bins;
  long k = 0;
  for (std::size_t i = 0; i < n_bins && end - p >= 5; ++i) {
    k += 1 + (*p++ % 4);
    bins.push_back({0.02 * static_cast<double>(k), next(p, end)});
  }
  std::vector<Point2> points;
  while (end - p >= 8 && points.size() < 4000) {
    const float s = next(p, end), z = next(p, end);
    points.push_back({std::fabs(s), z});
  }
  std::sort(points.begin(), points.end(),
            [](const Point2& a, const Point2& b) { return a.x < b.x; });
  footholds::perception::EdgeParams ep;
  ep.s_min = 0.0;
  ep.s_max = 0.02 * static_cast<double>(k + 1);
  ep.min_height = 0.01 + 0.001 * data[1];
  const footholds::terrain2d::HeightProfile prof =
      footholds::perception::refineEdges(bins, (data[1] & 1) ? points : std::vector<Point2>{}, ep);
  if (std::getenv("FUZZ_EDGES_PRINT")) {  // for replaying a finding
    for (const Point2& b : bins) std::fprintf(stderr, "bin %.4f %.4f\n", b.x, b.z);
    for (std::size_t r = 0; r < prof.runs.size(); ++r) {
      std::fprintf(stderr, "run %zu:", r);
      for (const Point2& q : prof.runs[r]) std::fprintf(stderr, " (%.4f %.4f)", q.x, q.z);
      std::fprintf(stderr, "\n");
      if (!prof.steps.empty())
        for (const auto& st : prof.steps[r])
          std::fprintf(stderr, "  step %.4f %.4f -> %.4f\n", st.s, st.z_before, st.z_after);
    }
  }
  auto check = [](const footholds::terrain2d::HeightProfile& prof) {
    REQUIRE(prof.steps.empty() || prof.steps.size() == prof.runs.size());
    REQUIRE(prof.end_uncertainty.empty() || prof.end_uncertainty.size() == prof.runs.size());
    double prev_end = -1e300;
    for (std::size_t r = 0; r < prof.runs.size(); ++r) {
      const auto& run = prof.runs[r];
      REQUIRE(!run.empty());
      REQUIRE(run.front().x >= prev_end);  // runs never overlap
      prev_end = run.back().x;
      for (std::size_t j = 0; j < run.size(); ++j) {
        REQUIRE(std::isfinite(run[j].x) && std::isfinite(run[j].z));
        if (j > 0) REQUIRE(run[j].x > run[j - 1].x);
      }
      if (!prof.steps.empty()) {
        double last = -1e300;
        for (const auto& st : prof.steps[r]) {
          REQUIRE(std::isfinite(st.s) && std::isfinite(st.z_before) && std::isfinite(st.z_after));
          REQUIRE(std::isfinite(st.uncertainty) && st.uncertainty >= 0.0);
          REQUIRE(st.s > run.front().x && st.s < run.back().x && st.s > last);
          last = st.s;
        }
      }
      if (!prof.end_uncertainty.empty())
        for (double u : prof.end_uncertainty[r]) REQUIRE(std::isfinite(u) && u >= 0.0);
      if (!prof.inferred.empty()) {
        double last = -1e300;
        for (const auto& sp : prof.inferred[r]) {
          REQUIRE(std::isfinite(sp.height) && sp.height >= 0.0);
          REQUIRE(sp.s0 >= run.front().x && sp.s1 <= run.back().x && sp.s0 < sp.s1);
          REQUIRE(sp.s0 >= last);
          last = sp.s1;
        }
      }
    }
    try {
      footholds::terrain2d::SimplifyOptions so;
      footholds::capture::VertexUncertainty unc;
      footholds::terrain2d::InferredTerrain inf;
      const footholds::capture::Terrain t =
          footholds::terrain2d::simplifyProfile(prof, so, nullptr, &unc, &inf);
      REQUIRE(unc.size() == t.size() && inf.height_uncertainty.size() == t.size());
      for (std::size_t i = 0; i < t.size(); ++i)
        REQUIRE(unc[i].size() == t[i].size() && inf.height_uncertainty[i].size() == t[i].size());
      const footholds::capture::TerrainIndex index(t, unc, inf.height_uncertainty);
      (void)index;
    } catch (const footholds::Error&) {
      std::abort();  // a profile from the slice is always valid input
    }
  };
  check(prof);
  // The gaps bridged by rays from a sensor above and behind to every point.
  footholds::terrain2d::HeightProfile bridged = prof;
  std::vector<footholds::perception::RaySegment> rays;
  const double oz = 0.5 + 0.01 * (data[1] >> 1);
  for (const Point2& q : points) rays.push_back({-1.0, oz, q.x, q.z});
  footholds::perception::BridgeParams bp;
  bp.max_height = 0.005 + 0.0005 * data[1];
  footholds::perception::BridgeStats bs;
  footholds::perception::bridgeGaps(bridged, rays, bp, &bs);
  REQUIRE(bs.bridged >= 0 && bs.holes >= 0 && bs.unbounded >= 0 && bs.steps >= 0);
  REQUIRE(bridged.runs.size() + static_cast<std::size_t>(bs.bridged) == prof.runs.size());
  check(bridged);
  return 0;
}
