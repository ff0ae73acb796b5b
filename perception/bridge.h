// Ground between the rings: a gap of the profile that the sensor's rays bound from above.
//
// A spinning lidar sees flat ground in rings; between two rings nothing returns, though the
// rays to the farther ring pass over the gap a few centimetres up. Such a gap is bridged as
// inferred ground when the evidence allows nothing else within a documented height:
//  - every bin of the gap is crossed by a ray (the free space it carved), and the lowest ray
//    over each bin lies at most `max_height` above the straight line joining the ground on
//    both sides: the ground cannot rise more than that;
//  - no ray passed more than `below` under that line: where one did, there is no ground on
//    the line (a ditch, a hole, the lower side of a drop) and the gap stays a gap;
//  - the ground continues across: the far side lies within `min_height` (the step height) of
//    where the near side's slope leads. A curb down or a drop is a step, never a ramp, even
//    when no ray reached the foot of it.
// The bridged run holds samples on the line, one per bin, and the span's uncertainty is the
// largest of the rays' height over the line and the far side's departure from the slope.
//
// Plain data in, plain data out (plane coordinates s along the push, z up), as edges.h.
#pragma once

#include <vector>

#include "terrain2d/profile.h"

namespace footholds::perception {

/// The free part of one ray inside the slice strip, in plane coordinates: from (s0, z0) to
/// (s1, z1), ending at the return (or where the ray leaves the strip).
struct RaySegment {
  double s0 = 0.0, z0 = 0.0, s1 = 0.0, z1 = 0.0;
};

struct BridgeParams {
  double step = 0.02;        ///< bin spacing [m]
  double max_height = 0.02;  ///< largest height of the rays over the line [m]; 0: off
  double below = 0.01;       ///< a ray this far under the line proves a hole [m]
  double min_height = 0.04;  ///< the step height: the far side's largest departure [m]
  double slope_span = 0.5;   ///< the near side's slope from its samples this far back [m]
  double max_length = 2.0;   ///< no gap longer than this is bridged [m]
};

struct BridgeStats {
  int bridged = 0;    ///< gaps bridged as inferred ground
  int holes = 0;      ///< gaps kept: a ray passed under the line
  int unbounded = 0;  ///< gaps kept: a bin no ray crossed, or rays too high over the line
  int steps = 0;      ///< gaps kept: the far side departs from the near side's slope
};

/// Bridges the profile's gaps that `rays` bound (see above), in place: runs joined, their
/// steps and end uncertainties kept, the joins listed in `profile.inferred`.
void bridgeGaps(terrain2d::HeightProfile& profile, const std::vector<RaySegment>& rays,
                const BridgeParams& p, BridgeStats* stats = nullptr);

}  // namespace footholds::perception
