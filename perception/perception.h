// Perception end to end: a recorded file to the push-plane height profile, stage by stage
// (load, filter, octomap, slice), with counts and timings.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "perception/frames.h"
#include "perception/options.h"
#include "perception/point_cloud.h"
#include "perception/push_plane.h"
#include "perception/stages.h"
#include "terrain2d/profile.h"

namespace footholds::perception {

struct PerceptionTimings {
  double load_ms = 0.0, frame_ms = 0.0, filter_ms = 0.0, octomap_ms = 0.0, slice_ms = 0.0;
};

struct PerceptionResult {
  terrain2d::HeightProfile profile;
  std::string format;                      ///< of the input file
  std::size_t points = 0;                  ///< points in the file (0 for a map)
  std::optional<double> bag_time;          ///< a bag message's time since the bag's start
  std::optional<std::size_t> bag_message;  ///< its index on the topic
  std::string frame_id;                    ///< a bag message's frame_id
  std::optional<double> stamp;             ///< ... and its stamp [s]
  std::optional<std::int64_t> stamp_ns;    ///< the same stamp, exact [ns since the epoch]
  FrameInfo frame;                         ///< how the cloud was put into the world frame
  std::optional<Vec3> sensor_origin;       ///< used for ray casting (given, or the pose's origin)
  double half_width = 0.0;       ///< the strip half-width used (widened for sparse clouds)
  std::size_t strip_points = 0;  ///< points in that strip
  BridgeStats bridge;  ///< the gaps bridged as inferred ground, and why the others were not
  /// Problems worth a look (a tilted cloud without a frame option, a sparse strip):
  /// `footholds: warning: ...` lines and footholds.json `warnings`.
  std::vector<std::string> warnings;
  FilterCounts counts;         ///< filter counts (zeros for a map input)
  bool ray_casting = false;    ///< whether free space was carved from a sensor origin
  std::size_t map_leaves = 0;  ///< leaves of the occupancy map
  /// The earlier clouds fused into the map (LoadedInput::earlier), by message index.
  std::vector<std::size_t> fused_messages;
  PerceptionTimings timings;
  std::optional<PointCloud> input;    ///< the cloud as loaded (not for a map input)
  std::optional<PointCloud> world;    ///< the cloud in the world frame (not for a map input)
  std::optional<PointCloud> cropped;  ///< the corridor's points that placed the edges
  /// The corridor's returns dropped as no surface a sensor could see (haze, ghost returns,
  /// tops seen from below; FilterCounts::haze_points, unseen_top_points): drawn faintly.
  std::optional<PointCloud> dropped;
  std::optional<PointCloud> filtered;  ///< the points that were fused (not for a map input)
  std::optional<OccupancyMap> map;
};

/// Loads `path` (.pcd, .ply, or an OctoMap .bt / .ot used as the map directly), filters,
/// fuses and slices. Saves the map to `save_octomap` when not empty.
/// @throws Error: input (file problems, no usable points), usage (invalid options).
PerceptionResult runPerception(const std::string& path, const PushPlane& plane,
                               const std::optional<Vec3>& sensor_origin,
                               const PerceptionOptions& options,
                               const std::string& save_octomap = "", const BagQuery* bag = nullptr);

/// The same on an input already loaded (`load_ms`: how long loading took, for the timings).
/// `free`: what the map keeps of the free space its rays cross (stages.h, FreeSpace): kCarve
/// for a map to save or to query for free space, kCount for a run that only slices it (the
/// same profile and map_leaves, the map without its free cells).
PerceptionResult runPerception(const LoadedInput& input, double load_ms, const PushPlane& plane,
                               const std::optional<Vec3>& sensor_origin,
                               const PerceptionOptions& options,
                               FreeSpace free = FreeSpace::kCarve);

/// One push plane's slice of a map shared by several planes (an atlas).
struct PlaneSlice {
  terrain2d::HeightProfile profile;
  double half_width = 0.0;       ///< the strip half-width used (widened for sparse clouds)
  std::size_t strip_points = 0;  ///< points in that strip
  BridgeStats bridge;
  std::vector<std::string> warnings;  ///< a widened strip, no terrain in the plane
  double slice_ms = 0.0;
};

/// The perception of several push planes through one CoM: loaded, put in the world frame,
/// filtered and fused once, over the union of the planes' corridors (CropRegion), then
/// sliced per plane. `shared` holds what is common (its profile, half_width, strip_points
/// and slice time are those of the first plane; its warnings only the shared ones).
struct MultiPerception {
  PerceptionResult shared;
  std::vector<PlaneSlice> planes;
};

/// @throws Error as runPerception; (usage) for no plane, or planes through different CoMs.
/// One plane gives exactly runPerception's result. With `free` kNone no ray is cast
/// (buildOccupancyMap): the profiles are the same, the map has no free space.
MultiPerception runPerception(const LoadedInput& input, double load_ms,
                              const std::vector<PushPlane>& planes,
                              const std::optional<Vec3>& sensor_origin,
                              const PerceptionOptions& options, FreeSpace free = FreeSpace::kCarve);

}  // namespace footholds::perception
