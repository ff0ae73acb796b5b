// Options of the perception stages, with the documented defaults (config sections
// `perception`, `octomap`, `slice` of docs/INTERFACES.md). validate() names the key.
#pragma once

#include <array>
#include <optional>

#include "perception/surfaces.h"

namespace footholds::perception {

/// Filtering (config `perception`). A step with a zero parameter is skipped.
struct FilterOptions {
  double crop_radius = 4.0;     ///< keep points up to this far ahead along the push [m]
  double crop_behind = 0.5;     ///< ... and this far behind the CoM [m]
  double crop_margin = 0.05;    ///< corridor half-width beyond the slice strip [m]
  double crop_depth = 3.0;      ///< keep points down to this far below the CoM [m]
  bool crop = true;             ///< crop to the region that matters (off: the whole cloud)
  double voxel_size = 0.02;     ///< voxel-grid leaf [m]; 0 = no voxel grid
  int outlier_neighbors = 20;   ///< statistical outlier removal mean-K; 0 = off
  double outlier_stddev = 2.0;  ///< ... its standard-deviation multiplier
  /// Returns at exactly (0, 0, 0) of the cloud's own frame are invalid markers (as depth
  /// cameras store them): drop them.
  bool drop_zero_points = true;
  /// Organized clouds (HEIGHT > 1): drop mixed ("flying") pixels at depth edges, low-signal
  /// haze and isolated returns, from each pixel's image neighbours.
  bool flying_pixels = true;
  /// A neighbour within this angle [deg] of the line of sight lies on a depth jump (veil).
  double veil_angle = 6.0;
  /// A pixel needs this many of its 4 image neighbours on its own surface.
  int min_support = 2;
  /// Voxel-grid leaves with fewer points are dropped (sparse haze in unorganized clouds);
  /// 1 keeps every leaf.
  int min_points_per_voxel = 1;
  /// The corridor's layers judged as surfaces a sensor could see (perception/surfaces.h):
  /// haze, ghost returns and tops seen from below are dropped.
  SurfaceOptions surfaces;

  void validate() const;  ///< @throws Error (usage) naming `perception.<key>`
};

/// OctoMap fusion (config `octomap`).
struct OctomapOptions {
  double resolution = 0.02;  ///< voxel edge [m]
  double max_range = 6.0;    ///< rays longer than this are truncated [m]; <= 0: unlimited
  bool ray_casting = true;   ///< carve free space from the sensor origin (needs one)
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamping_min = 0.1192;
  double clamping_max = 0.971;

  void validate() const;  ///< @throws Error (usage) naming `octomap.<key>`
  /// How far from the origin a map of resolution `res` holds voxels on each axis (OctoMap's
  /// keys are 16 bits: +-32767 voxels), less two voxels to spare [m].
  static double mapHalfExtent(double res) { return 32767.0 * res - 2.0 * res; }
};

/// Slicing the map along the push plane (config `slice`).
struct SliceOptions {
  double half_width = 0.05;  ///< strip half-width across the plane [m]
  double step = 0.02;        ///< sample spacing along the plane [m]
  double max_gap = 0.06;     ///< longer stretches with nothing occupied split the profile [m]
  /// Place steps and surface ends from the strip's points, below the bin size.
  bool edges = true;
  double edge_min_height = 0.04;  ///< a height change at least this large is a step [m]
  /// Sparse clouds: while fewer than min_points points fall in the strip, it is widened
  /// (doubled) up to max_half_width [m]. max_half_width <= half_width turns this off.
  double max_half_width = 0.25;
  int min_points = 200;
  /// Ground between the rings (perception/bridge.h): a gap that the sensor's rays cross at
  /// most this high over the line joining its two sides, none under it, is bridged as
  /// inferred ground [m]; 0: off. Needs a sensor origin.
  double bridge_height = 0.03;
  double bridge_max_length = 2.0;  ///< no gap longer than this is bridged [m]

  void validate() const;  ///< @throws Error (usage) naming `slice.<key>`
};

/// The cloud's frame (config `frame`): at most one of pose, up, level. Without any, a PCD
/// VIEWPOINT that is not the identity is the pose.
struct FrameOptions {
  /// The pose of the cloud's frame in the z-up world: x, y, z, qx, qy, qz, qw (world = R p + t).
  std::optional<std::array<double, 7>> pose;
  /// The up direction in the cloud's frame (e.g. from an IMU): the world is the cloud's frame
  /// rotated (about its origin, by the least rotation) to make it +z.
  std::optional<std::array<double, 3>> up;
  /// Level the cloud by its dominant plane (sample consensus), rotated as with `up`.
  bool level = false;

  [[nodiscard]] bool given() const { return pose || up || level; }
  void validate() const;  ///< @throws Error (usage) naming `frame.<key>`
};

struct PerceptionOptions {
  FrameOptions frame;
  FilterOptions filter;
  OctomapOptions octomap;
  SliceOptions slice;
  void validate() const;
};

}  // namespace footholds::perception
