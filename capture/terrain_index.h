// A polygonal terrain prepared for repeated capture queries: its segments flattened in
// order, and an index that bounds the terrain height over an x interval in O(1) (for the
// clearance check). Built once per terrain; queries never allocate.
#pragma once

#include <vector>

#include "capture/types.h"

namespace footholds::capture {

struct TerrainSegment {
  Point2 p1, p2;          ///< vertices in polyline order
  int polyline = 0;       ///< index of the polyline in the terrain
  int segment = 0;        ///< index of the segment in its polyline (vertex i -> i + 1)
  bool vertical = false;  ///< a riser: terrain, never a foothold
  /// The previous segment of the same polyline is non-vertical, so it owns the shared
  /// start vertex p1 (INTERFACES.md: a shared vertex counts once, on the earlier segment).
  bool start_owned_by_previous = false;
  double x_lo = 0.0, x_hi = 0.0;  ///< x extent
  double rise = 0.0;  ///< how far the ground may lie above the segment (VertexHeightUncertainty)
  double z_hi = 0.0;  ///< highest point, raised by `rise`
  /// How far p1 / p2 may be off [m] (VertexUncertainty); the edge check adds it to the margin.
  double u1 = 0.0, u2 = 0.0;
  /// Height of the segment at x (non-vertical segments), interpolated from the nearer end.
  [[nodiscard]] double zAt(double x) const {
    const double t = (x - p1.x) / (p2.x - p1.x);
    return t <= 0.5 ? p1.z + t * (p2.z - p1.z) : p2.z + (t - 1.0) * (p2.z - p1.z);
  }
  [[nodiscard]] double slope() const { return (p2.z - p1.z) / (p2.x - p1.x); }
};

class TerrainIndex {
 public:
  /// Validates and indexes a terrain. @throws Error (usage) naming the first bad polyline or
  /// vertex: fewer than 2 vertices, or a non-finite coordinate; an uncertainty list whose
  /// shape differs from the terrain's, or a negative or non-finite uncertainty.
  explicit TerrainIndex(const Terrain& terrain, const VertexUncertainty& uncertainty = {},
                        const VertexHeightUncertainty& height_uncertainty = {});

  [[nodiscard]] const std::vector<TerrainSegment>& segments() const { return segments_; }
  [[nodiscard]] const Terrain& terrain() const { return terrain_; }

  /// An upper bound on the terrain height over [lo, hi] (-inf when no segment overlaps).
  [[nodiscard]] double maxHeightBound(double lo, double hi) const;

  /// Calls fn(segment) for every segment whose x extent overlaps [lo, hi] (and maybe a few
  /// that do not); stops early and returns false as soon as fn returns false.
  template <typename Fn>
  bool forEachOverlapping(double lo, double hi, Fn&& fn) const {
    const auto [first, last] = candidateRange(lo, hi);
    for (std::size_t i = first; i < last; ++i) {
      const TerrainSegment& s = segments_[by_x_[i]];
      if (s.x_hi >= lo && s.x_lo <= hi && !fn(s)) return false;
    }
    return true;
  }

 private:
  /// Index range [first, last) in by_x_ that contains every segment overlapping [lo, hi].
  [[nodiscard]] std::pair<std::size_t, std::size_t> candidateRange(double lo, double hi) const;

  Terrain terrain_;
  std::vector<TerrainSegment> segments_;
  std::vector<std::size_t> by_x_;        ///< segment ids sorted by x_lo
  std::vector<double> x_lo_sorted_;      ///< x_lo in by_x_ order
  std::vector<double> x_hi_prefix_max_;  ///< running max of x_hi in by_x_ order
  std::vector<double> z_tree_;           ///< max segment tree of z_hi in by_x_ order
};

}  // namespace footholds::capture
