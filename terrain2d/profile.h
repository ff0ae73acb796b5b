// A height profile of the ground along the push plane: the input of terrain simplification.
#pragma once

#include <vector>

#include "capture/types.h"

namespace footholds::terrain2d {

/// Samples (s, z) in push-plane coordinates [m], increasing s within a run. A new run starts
/// after a gap where nothing occupied was seen (footholds.profile/1 `runs`).
struct HeightProfile {
  std::vector<std::vector<capture::Point2>> runs;

  [[nodiscard]] std::size_t sampleCount() const {
    std::size_t n = 0;
    for (const auto& r : runs) n += r.size();
    return n;
  }
};

}  // namespace footholds::terrain2d
