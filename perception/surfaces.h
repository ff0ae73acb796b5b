// Surfaces a sensor could see as surfaces: the returns of a corridor judged column by column
// (docs/ARCHITECTURE.md, "Surfaces a sensor could see"). A walkable top is seen from the side
// it faces; a real surface is thin (its returns lie within the range noise of a plane) and
// about as dense as the sensor gives at its range; a sparse or spread layer above a dense
// surface of the same column is time-of-flight haze or ghost returns, not solid.
//
// Plain data in, plain data out (world points, z up), so that the rules are tested on exact
// inputs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "perception/point_cloud.h"
#include "perception/push_plane.h"

namespace footholds::perception {

/// The rules' parameters (config `perception.surfaces`, docs/INTERFACES.md).
struct SurfaceOptions {
  bool enabled = true;   ///< `perception.surfaces`: judge the layers at all
  double column = 0.04;  ///< horizontal cell of a column [m]
  double band = 0.01;    ///< half-height of a dense band: a surface's points within it [m]
  int min_points = 3;    ///< points a band needs to be a surface
  /// A band holds at least this fraction of the column's densest band to be a surface.
  double core_ratio = 0.2;
  /// Without a sensor origin: a layer with fewer points than this fraction of a surface
  /// beneath it in the column, and less dense per area than twice this fraction of it, is
  /// not solid.
  double layer_ratio = 0.15;
  /// With a known sensor origin, a layer over a surface of its column is judged by its points
  /// against what a real surface covering the column would return at its range and incidence
  /// (measured against that surface: returns per area go as cos(incidence) / range^2): below
  /// this fraction it is sparse haze, ...
  double sparse_ratio = 0.3;
  /// ... above this many times it is a ghost.
  double ghost_ratio = 2.5;
  /// With a known sensor origin: a layer over a surface of its column seen at an incidence
  /// beyond this [deg] (its support at a clearly steeper one) is low-signal haze.
  double grazing_angle = 85.0;
  /// A layer whose plane tilts more than this from horizontal is a wall or a riser face [deg].
  double max_top_tilt = 50.0;
  /// A cloud whose solid tops facing away from the sensor origin hold more than this share
  /// of its corridor's points is no single scan from it: the rules that need the origin
  /// are not applied (and a warning says so).
  double max_unseen_share = 0.05;
  void validate() const;  ///< @throws Error (usage) naming `perception.surface_<key>`
};

/// Why a point was dropped.
enum class SurfaceVerdict : std::uint8_t {
  kKept = 0,
  kHaze = 1,    ///< sparse or spread returns above a surface of its column (not solid)
  kUnseen = 2,  ///< a top the sensor could not have seen as a top: its line of sight comes
                ///< from below its plane (a level layer above the sensor's height)
};

struct SurfaceCounts {
  std::size_t haze = 0, unseen = 0;
  /// The origin was not used: solid tops facing away from it, with nothing beneath them in
  /// their column, held more than
  /// max_unseen_share of the points (`rejected_share`), so the cloud is no single scan
  /// from it.
  bool origin_rejected = false;
  double rejected_share = 0.0;
  [[nodiscard]] std::size_t dropped() const { return haze + unseen; }
};

/// The verdict of each point. `origin`: the sensor's position in the same frame, when known
/// (without it the facing rule is not applied: a guessed origin would drop real tops).
std::vector<SurfaceVerdict> judgeSurfaces(const std::vector<Point3f>& points,
                                          const std::optional<Vec3>& origin,
                                          const SurfaceOptions& o, SurfaceCounts* counts = nullptr);

}  // namespace footholds::perception
