#include "capture/terrain_index.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "common/error.h"

namespace footholds::capture {

namespace {

/// A per-vertex list of the terrain's shape, each value in [0, 1000] m. @throws Error (usage)
/// naming `name` and what is wrong.
void checkPerVertex(const Terrain& terrain, const std::vector<std::vector<double>>& values,
                    const char* name) {
  if (values.empty()) return;
  FOOTHOLDS_REQUIRE(values.size() == terrain.size(),
                    std::string(name) + " has " + std::to_string(values.size()) +
                        " polyline(s), the terrain " + std::to_string(terrain.size()));
  for (std::size_t p = 0; p < terrain.size(); ++p) {
    const std::string where = std::string(name) + "[" + std::to_string(p) + "]";
    FOOTHOLDS_REQUIRE(values[p].size() == terrain[p].size(),
                      where + " has " + std::to_string(values[p].size()) + " value(s) for " +
                          std::to_string(terrain[p].size()) + " vertices");
    for (double u : values[p])
      FOOTHOLDS_REQUIRE(std::isfinite(u) && u >= 0.0 && u <= 1e3,
                        where + " holds a value outside [0, 1000] m");
  }
}

}  // namespace

TerrainIndex::TerrainIndex(const Terrain& terrain, const VertexUncertainty& uncertainty,
                           const VertexHeightUncertainty& height_uncertainty)
    : terrain_(terrain) {
  checkPerVertex(terrain, uncertainty, "vertex_uncertainty");
  checkPerVertex(terrain, height_uncertainty, "vertex_height_uncertainty");
  std::size_t count = 0;
  for (const Polyline& line : terrain) count += line.empty() ? 0 : line.size() - 1;
  segments_.reserve(count);
  for (std::size_t p = 0; p < terrain.size(); ++p) {
    const Polyline& line = terrain[p];
    const std::string where = "terrain[" + std::to_string(p) + "]";
    FOOTHOLDS_REQUIRE(line.size() >= 2, where + " has " + std::to_string(line.size()) +
                                            " vertex(es); a polyline needs at least 2");
    for (std::size_t v = 0; v < line.size(); ++v) {
      FOOTHOLDS_REQUIRE(std::isfinite(line[v].x) && std::isfinite(line[v].z),
                        where + "[" + std::to_string(v) + "] has a non-finite coordinate");
      FOOTHOLDS_REQUIRE(std::fabs(line[v].x) <= 1e6 && std::fabs(line[v].z) <= 1e6,
                        where + "[" + std::to_string(v) + "] is beyond +-1e6 m");
    }
    for (std::size_t v = 0; v + 1 < line.size(); ++v) {
      TerrainSegment s;
      s.p1 = line[v];
      s.p2 = line[v + 1];
      s.polyline = static_cast<int>(p);
      s.segment = static_cast<int>(v);
      s.vertical = s.p1.x == s.p2.x;
      // The start belongs to the previous non-vertical segment of the polyline, if any,
      // looking back across vertical risers: a shared x counts once, on the earlier segment.
      std::size_t j = v;
      while (j > 0 && line[j - 1].x == line[j].x) --j;
      s.start_owned_by_previous = j > 0;
      s.x_lo = std::min(s.p1.x, s.p2.x);
      s.x_hi = std::max(s.p1.x, s.p2.x);
      if (!uncertainty.empty()) s.u1 = uncertainty[p][v], s.u2 = uncertainty[p][v + 1];
      if (!height_uncertainty.empty())
        s.rise = std::max(height_uncertainty[p][v], height_uncertainty[p][v + 1]);
      s.z_hi = std::max(s.p1.z, s.p2.z) + s.rise;
      segments_.push_back(s);
    }
  }
  // Everything below is linear in the segments when they come in x order (a simplified
  // profile's do): the sort is skipped then.
  const std::size_t n = segments_.size();
  by_x_.resize(n);
  std::iota(by_x_.begin(), by_x_.end(), std::size_t{0});
  const auto by_lo = [&](std::size_t a, std::size_t b) {
    return segments_[a].x_lo < segments_[b].x_lo;
  };
  if (!std::is_sorted(by_x_.begin(), by_x_.end(), by_lo))
    std::stable_sort(by_x_.begin(), by_x_.end(), by_lo);
  x_lo_sorted_.resize(n);
  x_hi_prefix_max_.resize(n);
  double run = -kInf;
  for (std::size_t i = 0; i < n; ++i) {
    x_lo_sorted_[i] = segments_[by_x_[i]].x_lo;
    run = std::max(run, segments_[by_x_[i]].x_hi);
    x_hi_prefix_max_[i] = run;
  }
  // A max segment tree of z_hi in by_x_ order: leaves at [n, 2n), node i = max of 2i, 2i + 1.
  z_tree_.assign(2 * n, -kInf);
  for (std::size_t i = 0; i < n; ++i) z_tree_[n + i] = segments_[by_x_[i]].z_hi;
  for (std::size_t i = n; i-- > 1;) z_tree_[i] = std::max(z_tree_[2 * i], z_tree_[2 * i + 1]);
}

std::pair<std::size_t, std::size_t> TerrainIndex::candidateRange(double lo, double hi) const {
  // Segments before `first` all end before lo; segments from `last` on all start after hi.
  const auto first = static_cast<std::size_t>(
      std::lower_bound(x_hi_prefix_max_.begin(), x_hi_prefix_max_.end(), lo) -
      x_hi_prefix_max_.begin());
  const auto last = static_cast<std::size_t>(
      std::upper_bound(x_lo_sorted_.begin(), x_lo_sorted_.end(), hi) - x_lo_sorted_.begin());
  return {first, std::max(first, last)};
}

double TerrainIndex::maxHeightBound(double lo, double hi) const {
  auto [first, last] = candidateRange(lo, hi);
  const std::size_t n = x_lo_sorted_.size();
  double m = -kInf;
  for (first += n, last += n; first < last; first /= 2, last /= 2) {
    if (first & 1) m = std::max(m, z_tree_[first++]);
    if (last & 1) m = std::max(m, z_tree_[--last]);
  }
  return m;
}

}  // namespace footholds::capture
