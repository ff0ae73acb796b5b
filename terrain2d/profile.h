// A height profile of the ground along the push plane: the input of terrain simplification.
#pragma once

#include <array>
#include <vector>

#include "capture/types.h"

namespace footholds::terrain2d {

/// A vertical step inside a run, placed from the points themselves (below the bin size):
/// the surface before it (smaller s) ends at (s, z_before), the one after it starts at
/// (s, z_after). The terrain gets a vertical segment there: a riser, never a foothold.
struct ProfileStep {
  double s = 0.0;
  double z_before = 0.0, z_after = 0.0;
  double uncertainty = 0.0;  ///< how far s may be off [m]
};

/// Ground that was not seen but is bounded: between two measured samples at s0 and s1 the
/// rays that crossed the gap passed at most `height` above the straight line joining them,
/// none passed below it, and the ground on both sides continues across. The run holds samples
/// on that line; the true ground lies within `height` of it (footholds.profile/1 `inferred`).
struct InferredSpan {
  double s0 = 0.0, s1 = 0.0;
  double height = 0.0;  ///< [m] >= 0
};

/// Samples (s, z) in push-plane coordinates [m], increasing s within a run. A new run starts
/// after a gap where nothing occupied was seen (footholds.profile/1 `runs`).
struct HeightProfile {
  std::vector<std::vector<capture::Point2>> runs;
  /// Empty, or one list per run: its steps, increasing in s, strictly inside the run's s
  /// range, with no sample at a step's s (footholds.profile/1 `steps`).
  std::vector<std::vector<ProfileStep>> steps;
  /// Empty, or one pair per run: how far the s of its first and of its last sample may be
  /// off [m] when that end is a measured edge of the surface (0: where the data ends).
  std::vector<std::array<double, 2>> end_uncertainty;
  /// Empty, or one list per run: its inferred spans, increasing in s, inside the run.
  std::vector<std::vector<InferredSpan>> inferred;

  [[nodiscard]] std::size_t sampleCount() const {
    std::size_t n = 0;
    for (const auto& r : runs) n += r.size();
    return n;
  }
};

}  // namespace footholds::terrain2d
