// Edge-accurate profiles: the bin samples of the push-plane slice, with every step (riser)
// and every end of an observed surface placed from the strip's points themselves, below the
// bin and voxel size, each with how far it may be off.
//
// Plain data in, plain data out (plane coordinates s along the push, z up), so that the
// method is tested on exact inputs without a map.
#pragma once

#include <vector>

#include "capture/types.h"
#include "terrain2d/profile.h"

namespace footholds::perception {

struct EdgeParams {
  double step = 0.02;        ///< bin spacing [m]
  double resolution = 0.02;  ///< voxel size of the map [m]
  double max_gap = 0.06;     ///< bins farther apart than this split runs [m]
  double min_height = 0.04;  ///< height change that makes a step [m]
  /// The slice range: run ends within one step of it are where the crop ends, not edges.
  double s_min = -1e300, s_max = 1e300;
};

/// What the refinement did.
struct EdgeStats {
  int steps = 0;        ///< steps kept inside a run (vertical terrain segments)
  int split_steps = 0;  ///< steps whose far side is hidden (a shadow): the run splits there
  int ends = 0;         ///< run ends placed from the points
};

/// `bins`: the observed bins (s, z), increasing s; `points`: the strip's points (s, z),
/// sorted by s. Returns the profile: runs split where bins are more than max_gap apart or
/// where a step's far side is hidden, each run's steps, and the uncertainty of its ends.
/// Without points (an empty list) the runs are the bins, with no steps.
terrain2d::HeightProfile refineEdges(const std::vector<capture::Point2>& bins,
                                     const std::vector<capture::Point2>& points,
                                     const EdgeParams& p, EdgeStats* stats = nullptr);

}  // namespace footholds::perception
