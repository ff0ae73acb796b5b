// Plain value types of the 2D capture-point core, in the push plane.
//
// Conventions (docs/CAPTURE_MATH.md): horizontal coordinate x [m], height z [m],
// gravity g along -z. A terrain is a list of polylines; a gap between polylines is ground that
// was not seen. These types cross module boundaries, so they are plain structs of doubles.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace footholds::capture {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kDefaultGravity = 9.81;  ///< [m/s^2]

/// A point in the push plane: x [m] along the push, z [m] up.
struct Point2 {
  double x = 0.0;
  double z = 0.0;
};

/// CoM state in the push plane: position (x, z) [m] and velocity (vx, vz) [m/s].
struct State {
  double x = 0.0;
  double z = 0.0;
  double vx = 0.0;
  double vz = 0.0;
};

/// A terrain polyline: vertices in order. Vertical segments (risers) are terrain, never footholds.
using Polyline = std::vector<Point2>;
/// Polygonal terrain: polylines separated by gaps (unknown or missing ground).
using Terrain = std::vector<Polyline>;
/// Per vertex of a Terrain (same shape): how far the vertex's position may be off [m], >= 0.
/// A measured step edge carries the uncertainty of its measurement; the edge-margin check
/// keeps footholds edge_margin away from where the edge may really be. Empty: all zero.
using VertexUncertainty = std::vector<std::vector<double>>;
/// Per vertex of a Terrain (same shape): how far above the terrain the ground next to the
/// vertex may be [m], >= 0 (inferred ground, bounded from above by the sensor's rays). A
/// segment may rise by the larger of its two vertices' values; the clearance check keeps the
/// CoM path that much higher over it. Empty: all zero.
using VertexHeightUncertainty = std::vector<std::vector<double>>;

/// A closed interval [lo, hi]; an infinite end is unbounded.
struct Range {
  double lo = -kInf;
  double hi = kInf;
  [[nodiscard]] bool contains(double v) const { return v >= lo && v <= hi; }
};

}  // namespace footholds::capture
