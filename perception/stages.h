// The perception stages on their own: filter a cloud, fuse it into an occupancy map, slice
// the map along the push plane. perception.h chains them and times them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "perception/bridge.h"
#include "perception/options.h"
#include "perception/point_cloud.h"
#include "perception/push_plane.h"
#include "terrain2d/profile.h"

namespace footholds::perception {

/// Points left after each filtering step.
struct FilterCounts {
  std::size_t input = 0;
  std::size_t zero_points = 0;  ///< invalid (0, 0, 0) returns dropped (before `finite`)
  std::size_t finite = 0;       ///< after dropping NaN / Inf (and the invalid returns)
  std::size_t flying_pixels =
      0;  ///< organized clouds: mixed pixels, haze, isolated returns dropped
  /// Corridor returns that no sensor could see as a surface (perception/surfaces.h), dropped:
  std::size_t haze_points = 0;        ///< sparse or spread layers above a surface of their column
  std::size_t unseen_top_points = 0;  ///< tops seen from below their plane (above the sensor)
  /// Not 0: the sensor origin was not used by the surface rules, since solid tops facing away
  /// from it held this share of the points (no single scan from it).
  double origin_rejected_share = 0.0;
  std::size_t cropped = 0;    ///< after cropping to the push-plane corridor (and the above)
  std::size_t voxelized = 0;  ///< after the voxel grid
  std::size_t inliers = 0;    ///< after statistical outlier removal
};

/// Drops non-finite points, crops to the corridor around the push plane (from crop_behind
/// behind to crop_radius ahead, slice.half_width to each side, from crop_depth below the CoM
/// up to the CoM, all widened by crop_margin), then applies the voxel grid and outlier
/// removal (PCL). On an organized cloud (height > 1) with flying_pixels on, pixels are also
/// dropped that hang between two surfaces along the line of sight from `view_origin` (mixed
/// pixels at depth edges) or have fewer than min_support image neighbours on their own
/// surface (haze, isolated returns). `cropped`: the corridor's points before the voxel grid
/// (the points that place edges). The corridor's points are then judged as surfaces
/// (f.surfaces, perception/surfaces.h): the facing rule only with a known `sensor` (its
/// position), the density and thickness rules always; `dropped` receives what they drop.
/// @throws Error (input) when no finite point is left, or none in the corridor; (usage) when
/// the CoM is inside or under the ground (the recorded surface just above it in its column,
/// within 0.1 m horizontally and 1 m up, and nothing below it within 0.15 m, to crop_depth).
PointCloud filterCloud(const PointCloud& in, const PushPlane& plane, const FilterOptions& f,
                       const SliceOptions& slice, FilterCounts* counts = nullptr,
                       const Vec3& view_origin = {}, PointCloud* cropped = nullptr,
                       const std::optional<Vec3>& sensor = std::nullopt,
                       PointCloud* dropped = nullptr);

/// The region an atlas crops to: the union of the corridors of several push planes through
/// one CoM, each with its own strip half-width (as filterCloud crops for one plane).
struct CropRegion {
  std::vector<PushPlane> planes;    ///< all through the same CoM
  std::vector<double> half_widths;  ///< the strip half-width of each plane [m]
};

/// filterCloud over the union of the region's corridors: each step runs once, on all of it.
/// With one plane it is exactly filterCloud for that plane and its half-width. Every
/// corridor's points are the same as filterCloud for that plane keeps, up to the corridor's
/// boundary; the statistical outlier removal, whose threshold PCL takes from the statistics
/// of the whole filtered cloud, can judge a borderline point differently.
PointCloud filterCloud(const PointCloud& in, const CropRegion& region, const FilterOptions& f,
                       FilterCounts* counts = nullptr, const Vec3& view_origin = {},
                       PointCloud* cropped = nullptr,
                       const std::optional<Vec3>& sensor = std::nullopt,
                       PointCloud* dropped = nullptr);

/// The one pass over a whole cloud (scanCloud): what every point needs (finite, not an
/// invalid (0, 0, 0) return, the CoM check) and the indices of the points that may lie in a
/// corridor of the planes at any strip half-width up to `widest`. The later steps (the strip
/// counts, the crop, the image-neighbour test, the voxel grid, outlier removal) then work on
/// those few points only, with the same results as on the whole cloud.
struct CloudScan {
  std::size_t input = 0;
  std::size_t zero_points = 0;  ///< (0, 0, 0) returns, when they are dropped
  std::size_t finite = 0;       ///< finite points, those returns left out
  double above = -1e300;        ///< the highest surface point just above the CoM (see filterCloud)
  bool below = false;           ///< whether some point supports the CoM from below
  bool all = false;             ///< no crop: every point is a candidate (`candidates` stays empty)
  std::vector<std::int32_t> candidates;  ///< ascending
  std::vector<Point3f> points;           ///< the candidates' points, read once
  ValidPoints valid;                     ///< finite and not (0, 0, 0), whatever is dropped
};

/// See CloudScan. `widest`: the widest strip half-width any later step may crop to [m].
CloudScan scanCloud(const PointCloud& cloud, const std::vector<PushPlane>& planes,
                    const FilterOptions& f, double widest);

/// countStripPoints from a scan whose `widest` covers every half-width.
std::vector<std::vector<std::size_t>> countStripPoints(const PointCloud& cloud,
                                                       const CloudScan& scan,
                                                       const std::vector<PushPlane>& planes,
                                                       const FilterOptions& f,
                                                       const std::vector<double>& half_widths);

/// filterCloud after its first pass: `scan` from scanCloud over the region's planes with a
/// `widest` at least every half-width of the region.
PointCloud filterCloud(const PointCloud& in, const CropRegion& region, const FilterOptions& f,
                       const CloudScan& scan, FilterCounts* counts = nullptr,
                       const Vec3& view_origin = {}, PointCloud* cropped = nullptr,
                       const std::optional<Vec3>& sensor = std::nullopt,
                       PointCloud* dropped = nullptr);

/// The usage error of a CoM inside or under the ground (filterCloud checks it in its first
/// pass; an occupancy-map input is checked by the run).
[[noreturn]] void throwComBelow(double surface_z, double com_z);

/// For each half-width, the points of the cloud in the strip |lateral| <= it, over the slice
/// range and from crop_depth below the CoM up to it (how dense the strip is, before choosing
/// its width), in one pass.
std::vector<std::size_t> countStripPoints(const PointCloud& cloud, const PushPlane& plane,
                                          const FilterOptions& f,
                                          const std::vector<double>& half_widths);

/// The same for several planes through one CoM, in one pass: [plane][half-width].
std::vector<std::vector<std::size_t>> countStripPoints(const PointCloud& cloud,
                                                       const std::vector<PushPlane>& planes,
                                                       const FilterOptions& f,
                                                       const std::vector<double>& half_widths);

/// Limits ray casting to the corridor that filterCloud crops to (see buildOccupancyMap).
struct RayClip {
  const PushPlane* plane;
  const FilterOptions* filter;
  const SliceOptions* slice;
  /// Several planes (an atlas): rays start where they enter the box around all of the
  /// region's corridors (then `plane` and `slice` are not used).
  const CropRegion* region = nullptr;
};

/// What a map keeps of the free space its rays cross (buildOccupancyMap).
enum class FreeSpace : std::uint8_t {
  kCarve,  ///< carved into the map: a saved map shows it
  /// Counted, not kept: with one scan and clipped rays, the map holds the occupied voxels only
  /// (the same as when carved: within one scan the endpoints win over free space), and
  /// `leaves` receives the leaves the carved map would have (every cell a ray crosses or ends
  /// in is a leaf, nothing is pruned). Several scans, or rays not clipped, are carved: a
  /// later scan's rays change what an earlier one saw.
  kCount,
  kNone,  ///< no ray cast: the occupied voxels only (`ray_cast_used` false)
};

/// Fuses points into an OctoMap: with ray casting from `sensor_origin` (free space carved,
/// rays truncated at max_range), or occupied-only when ray casting is off or no origin is
/// known. `ray_cast_used` tells which happened. With `clip`, each ray is cast only from where
/// it enters the cropped corridor: the occupied voxels are the same (within one scan OctoMap
/// lets the endpoints win over free space), free space is carved only where it can matter.
/// With `free` kNone and ray casting on, no ray is cast: the occupied voxels are the same
/// (the points within max_range of the origin), without the free space (which nothing of a
/// slice reads: only a saved map shows it); `ray_cast_used` is then false. With kCount the
/// rays are cast and their free cells counted, not kept (see FreeSpace). `leaves`: the map's
/// leaves (kCount: those of the map with its free space).
OccupancyMap buildOccupancyMap(const PointCloud& cloud, const std::optional<Vec3>& sensor_origin,
                               const OctomapOptions& opt, bool* ray_cast_used = nullptr,
                               const RayClip* clip = nullptr, FreeSpace free = FreeSpace::kCarve,
                               std::size_t* leaves = nullptr);

/// The clouds' points, one after another (unorganized).
PointCloud concatenate(const std::vector<PointCloud>& clouds);

/// Several scans fused into one map in order (the later ones update what the earlier ones
/// saw), each ray cast from its own sensor origin; one scan gives the map above.
struct Scan {
  const PointCloud* cloud = nullptr;
  std::optional<Vec3> origin;
};
OccupancyMap buildOccupancyMap(const std::vector<Scan>& scans, const OctomapOptions& opt,
                               bool* ray_cast_used = nullptr, const RayClip* clip = nullptr,
                               FreeSpace free = FreeSpace::kCarve, std::size_t* leaves = nullptr);

/// The height profile of the push plane: for every step along the plane, the top of the
/// highest occupied voxel below the CoM inside the strip (|lateral| <= half_width), its height
/// refined to the median of `points` inside that voxel layer when points are given. Runs split
/// where nothing occupied was seen for longer than max_gap.
/// With slice.edges and points, every step and surface end is then placed from the points
/// (perception/edges.h).
/// The occupied leaves of a map, in the order of a depth-first walk of the tree (the order
/// sliceProfile visits them in): slicing many planes of one map walks it once.
struct OccupiedLeaves {
  struct Leaf {
    float x, y, z;  ///< centre
    double size;    ///< edge (the map resolution, or more for a pruned leaf)
  };
  std::vector<Leaf> leaves;
};
OccupiedLeaves occupiedLeaves(const OccupancyMap& map);

/// For each plane, the points of `cloud` within its half-width of it (|lateral| <= it), in the
/// cloud's order: each plane's strip points, as sliceProfile selects them, in one pass.
std::vector<PointCloud> planeStrips(const PointCloud& cloud, const std::vector<PushPlane>& planes,
                                    const std::vector<double>& half_widths);

/// With `leaves` (occupiedLeaves of `map`), the profile is the same, read from the list
/// instead of a walk of the tree.
terrain2d::HeightProfile sliceProfile(const OccupancyMap& map, const PointCloud* points,
                                      const PushPlane& plane, const FilterOptions& f,
                                      const SliceOptions& slice,
                                      const OccupiedLeaves* leaves = nullptr);

/// The free part of every ray of `scans` (those with an origin) inside the plane's strip
/// (|lateral| <= half_width), in plane coordinates (s, z): what bridgeGaps bounds gaps by.
std::vector<RaySegment> stripRays(const std::vector<Scan>& scans, const PushPlane& plane,
                                  double half_width);

}  // namespace footholds::perception
