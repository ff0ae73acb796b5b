// The paper's polygonal terrain from a height profile: each run simplified with CGAL's
// Polyline_simplification_2 to a polyline that every input sample lies within `tolerance` of.
#pragma once

#include <cstddef>
#include <vector>

#include "capture/types.h"
#include "terrain2d/profile.h"

namespace footholds::terrain2d {

struct SimplifyOptions {
  double tolerance = 0.01;  ///< maximum distance of any sample from its polyline [m], > 0
  /// Make riser segments exactly vertical (both ends at their mid s) when the tolerance
  /// still holds, so that the capture core never puts a foothold on a riser. A riser is a
  /// segment that rises more than twice the tolerance over at most 1.5 sample spacings.
  bool snap_risers = true;

  void validate() const;  ///< @throws Error (usage) naming terrain.tolerance
};

struct SimplifyStats {
  std::size_t runs = 0;            ///< runs in the profile
  std::size_t samples = 0;         ///< samples in the profile
  std::size_t vertices = 0;        ///< vertices of the terrain
  std::size_t dropped_runs = 0;    ///< runs of a single sample (no segment): dropped
  std::size_t risers_snapped = 0;  ///< riser segments made vertical
  std::size_t steps = 0;           ///< measured steps of the profile made vertical segments
  double max_deviation = 0.0;      ///< measured: largest sample-to-polyline distance [m]
};

/// Prepares one run: sorted by s (stable), exact duplicates removed, and where several
/// samples share one s only the highest kept (the top of the supporting surface).
/// @throws Error (input) for a non-finite sample, naming run and sample.
std::vector<capture::Point2> cleanRun(const std::vector<capture::Point2>& run,
                                      std::size_t run_index = 0);

/// Simplifies one clean run (at least two samples); keeps its end points.
capture::Polyline simplifyRun(const std::vector<capture::Point2>& run, const SimplifyOptions& opt);

/// The inferred ground of a profile (HeightProfile::inferred) on its terrain.
struct InferredTerrain {
  std::vector<std::vector<InferredSpan>> spans;  ///< per polyline: its runs' inferred spans
  /// Per vertex: the largest height of the spans its two segments overlap (0 elsewhere).
  capture::VertexHeightUncertainty height_uncertainty;
  [[nodiscard]] bool any() const {
    for (const auto& l : spans)
      if (!l.empty()) return true;
    return false;
  }
  /// Whether x lies on inferred ground of the polyline (inside one of its spans).
  [[nodiscard]] bool covers(std::size_t polyline, double x) const {
    if (polyline >= spans.size()) return false;
    for (const InferredSpan& sp : spans[polyline])
      if (x > sp.s0 && x < sp.s1) return true;
    return false;
  }
};

/// Every run to a polyline (single-sample runs are dropped: they make no segment). A run's
/// measured steps become vertical segments at their exact s; the stretches between them are
/// simplified on their own. With `uncertainty`, each vertex's position uncertainty (the
/// steps' and measured run ends'; on inferred ground, strictly inside a span, its height;
/// 0 elsewhere) in the terrain's shape. With `inferred`, the inferred spans and heights.
capture::Terrain simplifyProfile(const HeightProfile& profile, const SimplifyOptions& opt,
                                 SimplifyStats* stats = nullptr,
                                 capture::VertexUncertainty* uncertainty = nullptr,
                                 InferredTerrain* inferred = nullptr);

/// Largest distance from a sample to the polyline, each sample measured against the segments
/// around its s (samples and polyline both increasing in s): an upper bound of the true
/// sample-to-polyline distance, in O(samples + vertices).
double maxDeviation(const std::vector<capture::Point2>& samples, const capture::Polyline& poly);

}  // namespace footholds::terrain2d
