// Internal: the PCL and OctoMap types behind perception's handles. Include only from
// perception's .cpp files (and tests), never from a public header.
#pragma once

#include <octomap/OcTree.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "common/error.h"
#include "perception/point_cloud.h"
#include "perception/ros2_msgs.h"

namespace footholds::perception {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

/// A cloud's points where they lie (perception/io/source.cpp): the records of a file mapped
/// read-only, a decompressed buffer, or another cloud's points moved into the world frame.
/// Read a chunk at a time, without building the whole cloud.
class PointSource {
 public:
  PointSource(std::size_t size, std::uint32_t width, std::uint32_t height)
      : size_(size), width_(width), height_(height) {}
  virtual ~PointSource() = default;
  PointSource(const PointSource&) = delete;
  PointSource& operator=(const PointSource&) = delete;
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::uint32_t width() const { return width_; }
  [[nodiscard]] std::uint32_t height() const { return height_; }
  /// Copies points [from, from + n) into `out`; from + n <= size().
  virtual void read(std::size_t from, std::size_t n, pcl::PointXYZ* out) const = 0;

 private:
  std::size_t size_;
  std::uint32_t width_, height_;
};

/// A cloud held in memory (`cloud`), or read where it lies (`source`): then the whole cloud is
/// built from it only when a caller asks for it (pcl()), once, bit for bit the same points.
struct PointCloud::Impl {
  PclCloud::Ptr cloud{new PclCloud};  ///< null when the points are read from `source`
  std::shared_ptr<const PointSource> source;

  /// Points a chunk holds (chunk(), and the passes that read one at a time).
  static constexpr std::size_t kChunk = 4096;
  /// The whole cloud (built from the source on the first call).
  [[nodiscard]] const PclCloud& pcl() const;
  [[nodiscard]] std::size_t size() const { return cloud ? cloud->size() : source->size(); }
  [[nodiscard]] std::uint32_t width() const { return cloud ? cloud->width : source->width(); }
  [[nodiscard]] std::uint32_t height() const { return cloud ? cloud->height : source->height(); }
  /// Points [from, from + n) (n <= kChunk, from + n <= size()): where they lie in memory, or
  /// copied into `buf`.
  const pcl::PointXYZ* chunk(std::size_t from, std::size_t n, pcl::PointXYZ* buf) const {
    if (cloud) return cloud->points.data() + from;
    source->read(from, n, buf);
    return buf;
  }
  /// Calls f(points, n, first index) for the whole cloud, a chunk at a time.
  template <class F>
  void forEachChunk(F&& f) const {
    pcl::PointXYZ buf[kChunk];
    for (std::size_t from = 0, n = size(); from < n; from += kChunk) {
      const std::size_t k = std::min(kChunk, n - from);
      f(chunk(from, k, buf), k, from);
    }
  }
  [[nodiscard]] pcl::PointXYZ point(std::size_t i) const {
    if (cloud) return (*cloud)[i];
    pcl::PointXYZ p;
    source->read(i, 1, &p);
    return p;
  }

 private:
  mutable std::once_flag built_;
  mutable PclCloud::Ptr whole_;
};

struct OccupancyMap::Impl {
  std::unique_ptr<octomap::OcTree> tree;
};

/// Advises transparent huge pages for a large buffer before its first touch: on machines where
/// a fault on a fresh 4 KiB page costs microseconds, filling megabytes of them costs more than
/// reading the file (point_cloud.cpp).
void adviseHugePages(const void* data, std::size_t bytes);

/// A cloud of `n` points, width x height (or n x 1), its storage advised onto huge pages.
PclCloud::Ptr newCloud(std::size_t n, std::uint32_t width = 0, std::uint32_t height = 1);

inline PointCloud wrap(PclCloud::Ptr c) {
  auto impl = std::make_shared<PointCloud::Impl>();
  impl->cloud = std::move(c);
  return PointCloud(std::move(impl));
}

/// A cloud read where it lies.
inline PointCloud wrap(std::shared_ptr<const PointSource> s) {
  auto impl = std::make_shared<PointCloud::Impl>();
  impl->cloud = nullptr;
  impl->source = std::move(s);
  return PointCloud(std::move(impl));
}

inline OccupancyMap wrap(std::unique_ptr<octomap::OcTree> t) {
  auto impl = std::make_shared<OccupancyMap::Impl>();
  impl->tree = std::move(t);
  return OccupancyMap(std::move(impl));
}

/// Loads one message of a bag (bag.cpp, in builds with ROS bag support).
LoadedInput loadBag(const std::string& path, const BagQuery& query);

namespace detail {
/// The input error "cannot load 'PATH': WHAT".
[[noreturn]] inline void badInput(const std::string& path, const std::string& what) {
  throw Error(ErrorKind::kInput, "cannot load '" + path + "': " + what);
}

/// A cloud from a PointCloud2 blob, checked (point_cloud.cpp). @throws Error (input).
PointCloud cloudFromBlob(const std::string& path, const pcl::PCLPointCloud2& blob);

/// The header of a ROS 1 sensor_msgs/PointCloud2 (decodeRos1Cloud).
struct Ros1CloudHeader {
  std::string frame_id;
  std::uint32_t sec = 0, nsec = 0;
  std::size_t points = 0;  ///< width x height
};

/// A ROS 1 sensor_msgs/PointCloud2 from its serialized bytes (bag.cpp): every length in it is
/// checked against the bytes before ROS's deserializer, which sizes its vectors from them,
/// reads it; then the cloud is checked as cloudFromBlob does. `what` names the message in an
/// error. @throws Error (input).
PointCloud decodeRos1Cloud(const std::string& path, const std::string& what,
                           const std::uint8_t* bytes, std::size_t size, Ros1CloudHeader* header);

/// What `build()` made of the file at `path`, kept while the file is unchanged (its size and
/// modification time), for up to four files per call site: a run per message or a batch reads
/// a recording's index once, not once per message.
template <typename T, typename Build>
std::shared_ptr<T> cachedPerFile(const std::string& path, Build&& build) {
  static std::mutex mutex;
  static std::map<std::string, std::pair<std::string, std::shared_ptr<T>>> cache;
  struct stat st {};
  std::string key;
  if (::stat(path.c_str(), &st) == 0)
    key = std::to_string(st.st_size) + ":" + std::to_string(st.st_mtim.tv_sec) + "." +
          std::to_string(st.st_mtim.tv_nsec);
  const std::lock_guard<std::mutex> lock(mutex);
  const auto it = cache.find(path);
  if (it != cache.end() && it->second.first == key && !key.empty()) return it->second.second;
  std::shared_ptr<T> made = build();
  if (cache.size() >= 4) cache.clear();
  cache[path] = {key, made};
  return made;
}

/// The PointCloud2 messages of a ROS 1 bag's topic (bag.cpp or no_bag.cpp).
std::vector<BagMessage> listRos1Messages(const std::string& path, const std::string& topic);
/// ... of a ROS 2 recording's topic, and one of them loaded (ros2_bag.cpp).
std::vector<BagMessage> listRos2Messages(const std::string& path, const std::string& topic);
LoadedInput loadRos2(const std::string& path, const BagQuery& query);

/// A recording's /tf and /tf_static transforms (recording_state.cpp builds the TF tree of them).
struct RecordedTransforms {
  std::vector<ros2::TransformStamped> dynamic, fixed;
};
/// ROS 1: bag.cpp (no_bag.cpp refuses); ROS 2: ros2_bag.cpp. @throws Error (input).
RecordedTransforms ros1Transforms(const std::string& path);
RecordedTransforms ros2Transforms(const std::string& path);
/// The nav_msgs/Odometry messages of a topic. @throws Error (input): no such topic, another type.
std::vector<ros2::Odometry> ros1Odometry(const std::string& path, const std::string& topic);
std::vector<ros2::Odometry> ros2Odometry(const std::string& path, const std::string& topic);
}  // namespace detail

}  // namespace footholds::perception
