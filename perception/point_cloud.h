// Point clouds and occupancy maps as the rest of the project sees them: opaque handles over
// PCL and OctoMap types (which stay inside perception's .cpp files), plus loading.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "perception/push_plane.h"

namespace footholds::perception {

struct Point3f {
  float x = 0.f, y = 0.f, z = 0.f;
};

/// A 3D point cloud (world frame). Cheap to copy (shared, immutable once built).
class PointCloud {
 public:
  PointCloud();
  explicit PointCloud(const std::vector<Point3f>& points);
  /// An organized cloud: width x height points, row by row. @throws Error (usage) when the
  /// sizes disagree.
  PointCloud(const std::vector<Point3f>& points, std::size_t width, std::size_t height);
  /// Its image layout: height 1 for an unorganized cloud.
  [[nodiscard]] std::size_t width() const;
  [[nodiscard]] std::size_t height() const;
  [[nodiscard]] std::size_t size() const;
  [[nodiscard]] bool empty() const { return size() == 0; }
  [[nodiscard]] Point3f at(std::size_t i) const;
  [[nodiscard]] std::vector<Point3f> points() const;
  /// Copies points [from, from + n) (clipped to the cloud) into `out`; returns how many.
  /// Reading a large cloud a chunk at a time needs no copy of all of it.
  std::size_t copy(std::size_t from, std::size_t n, Point3f* out) const;

  struct Impl;
  [[nodiscard]] const Impl& impl() const { return *impl_; }
  explicit PointCloud(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

 private:
  std::shared_ptr<Impl> impl_;
};

/// Which points of a cloud are valid (finite, and not an invalid (0, 0, 0) return), as one pass
/// found them: their count and the runs of the others, so that a later step picks valid points
/// by their rank without another pass over the cloud.
struct ValidPoints {
  std::size_t count = 0;
  /// [begin, end) index ranges of the invalid points, ascending.
  std::vector<std::pair<std::size_t, std::size_t>> invalid_runs;
  /// False when the runs were not kept (too many of them): a later step makes its own pass.
  bool complete = false;
};

/// A probabilistic occupancy map (an OctoMap OcTree).
class OccupancyMap {
 public:
  [[nodiscard]] double resolution() const;
  [[nodiscard]] std::size_t leafCount() const;
  /// Saves as an OctoMap file: the full format for a .ot path, else binary (.bt, for octovis),
  /// either readable back as input. @throws Error (input) on failure.
  void saveBinary(const std::string& path) const;
  /// Centres of the occupied voxels (pruned leaves give their own centre), at most `limit`.
  [[nodiscard]] std::vector<Point3f> occupiedCenters(std::size_t limit = 2'000'000) const;
  /// Whether the voxel containing (x, y, z) is occupied.
  [[nodiscard]] bool occupied(double x, double y, double z) const;

  struct Impl;
  [[nodiscard]] const Impl& impl() const { return *impl_; }
  explicit OccupancyMap(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

 private:
  std::shared_ptr<Impl> impl_;
};

/// What a recorded file held: a point cloud (.pcd, .ply, one message of a recording) or an
/// occupancy map (.bt, .ot).
struct LoadedInput {
  std::string path;
  std::string format;      ///< "pcd", "ply", "bag" (ROS 1), "mcap" or "db3" (ROS 2), "bt", "ot"
  std::size_t points = 0;  ///< points in the file (0 for a map)
  std::optional<PointCloud> cloud;
  std::optional<OccupancyMap> map;
  std::optional<double> bag_time;          ///< the message's time since the bag's start [s]
  std::optional<std::size_t> bag_message;  ///< its index on the topic
  std::string frame_id;                    ///< a bag message's header.frame_id
  std::optional<double> stamp;             ///< ... and its header.stamp [s since the epoch]
  std::optional<std::int64_t> stamp_ns;    ///< the same stamp, exact [ns since the epoch]
  /// A PCD's VIEWPOINT as x, y, z, qx, qy, qz, qw (the pose of its frame in the world).
  std::optional<std::array<double, 7>> viewpoint;

  /// Earlier clouds of the same recording, already in the world frame, fused into the map
  /// before this one, oldest first (run --fuse K).
  struct Earlier {
    PointCloud world;
    std::optional<Vec3> sensor_origin;
    std::size_t message = 0;  ///< its index on the topic
  };
  std::vector<Earlier> earlier;
};

/// Which message of a recording (ROS 1 or 2): on `topic`, the `message`-th, or the one nearest
/// to `time` (seconds since the recording's first message), or the first.
struct BagQuery {
  std::string topic;
  std::optional<double> time;
  std::optional<std::size_t> message;
};

struct BagMessage {
  std::size_t index = 0;
  double time = 0.0;  ///< since the bag's start [s]
  std::size_t points = 0;
};

/// Whether this build reads ROS 1 bags (Debian's rosbag_storage). ROS 2 recordings are always
/// read.
bool bagSupport();

/// The PointCloud2 messages of a topic of a recording (ROS 1 or 2). @throws Error (input):
/// corrupt recording, no such topic, a topic of another type.
std::vector<BagMessage> listBagMessages(const std::string& path, const std::string& topic);

/// Loads a cloud or map by its extension; a recording needs `bag` with a topic. @throws Error
/// (input) naming the file and what is wrong: missing, a directory, empty, truncated or
/// malformed, no x/y/z fields, unsupported, a bag without the topic; (usage) a bag without
/// a topic.
LoadedInput loadInput(const std::string& path, const BagQuery* bag = nullptr);

/// Writes a cloud as binary PCD (atomically). @throws Error (input) on failure.
void savePcd(const PointCloud& cloud, const std::string& path);

}  // namespace footholds::perception
