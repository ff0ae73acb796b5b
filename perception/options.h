// Options of the perception stages, with the documented defaults (config sections
// `perception`, `octomap`, `slice` of shared/spec/INTERFACES.md). validate() names the key.
#pragma once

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
};

/// Slicing the map along the push plane (config `slice`).
struct SliceOptions {
  double half_width = 0.05;  ///< strip half-width across the plane [m]
  double step = 0.02;        ///< sample spacing along the plane [m]
  double max_gap = 0.06;     ///< longer stretches with nothing occupied split the profile [m]

  void validate() const;  ///< @throws Error (usage) naming `slice.<key>`
};

struct PerceptionOptions {
  FilterOptions filter;
  OctomapOptions octomap;
  SliceOptions slice;
  void validate() const;
};

}  // namespace footholds::perception
