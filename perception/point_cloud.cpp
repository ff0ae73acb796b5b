// Point clouds and occupancy maps behind their handles, and the input dispatch (the readers:
// perception/io/, one a format).
#include "perception/point_cloud.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>

#include "common/error.h"
#include "common/recording.h"
#include "perception/atomic_file.h"
#include "perception/detail/impl.h"
#include "perception/io/common.h"

namespace footholds::perception {
namespace {

using io::bad;

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

/// PCL prints its own multi-line diagnostics; we report one line per error instead.
void quietPcl() {
  static const bool once = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)once;
}

bool hasField(const pcl::PCLPointCloud2& c, const char* name) {
  for (const auto& f : c.fields)
    if (f.name == name) return true;
  return false;
}

}  // namespace

namespace detail {
/// A PCLPointCloud2 with x, y, z to our cloud, rejecting structural problems PCL lets pass.
PointCloud cloudFromBlob(const std::string& path, const pcl::PCLPointCloud2& blob) {
  for (const char* f : {"x", "y", "z"})
    if (!hasField(blob, f)) bad(path, std::string("no '") + f + "' field");
  // PCL copies x, y, z as 4-byte floats whatever the file declares: a field of another type
  // or size would be read out of bounds or as garbage. Refuse it, naming it.
  for (const auto& fl : blob.fields) {
    if (fl.name != "x" && fl.name != "y" && fl.name != "z") continue;
    if (fl.datatype != pcl::PCLPointField::FLOAT32 || fl.count != 1) io::notFloat32(path, fl.name);
    if (static_cast<std::uint64_t>(fl.offset) + 4 > blob.point_step)
      bad(path, "field '" + fl.name + "' lies beyond the point's " +
                    std::to_string(blob.point_step) + " bytes");
    for (const auto& other : blob.fields)
      if (other.offset > fl.offset && other.offset < fl.offset + 4)
        bad(path, "field '" + fl.name + "' overlaps field '" + io::shown(other.name) +
                      "' (its declared size is not 4 bytes)");
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) bad(path, "the cloud is empty (0 points)");
  using Wide = unsigned __int128;  // no overflow for any 32-bit width, height and steps
  const Wide row = static_cast<Wide>(blob.width) * blob.point_step;
  if (static_cast<Wide>(blob.data.size()) < row * blob.height)
    bad(path, "truncated: " + std::to_string(blob.data.size()) + " bytes of point data for " +
                  std::to_string(n) + " points");
  // PCL reads row r from r * row_step: the rows must lie within the data too.
  if (blob.height > 1 &&
      (blob.row_step < row ||
       static_cast<Wide>(blob.row_step) * (blob.height - 1) + row > blob.data.size()))
    bad(path, "the row step " + std::to_string(blob.row_step) + " does not fit " +
                  std::to_string(blob.height) + " rows of " + std::to_string(blob.width) +
                  " points in " + std::to_string(blob.data.size()) + " bytes");
  PclCloud::Ptr c(new PclCloud);
  pcl::fromPCLPointCloud2(blob, *c);
  return wrap(c);
}
}  // namespace detail

void adviseHugePages(const void* data, std::size_t bytes) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  if (bytes < kHuge) return;
  // The buffer's own pages only: a large allocation is its own mapping, which this splits.
  const std::size_t page = 4096;
  const auto begin = reinterpret_cast<std::uintptr_t>(data) & ~(page - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes + page - 1) & ~(page - 1);
  (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
}

PclCloud::Ptr newCloud(std::size_t n, std::uint32_t width, std::uint32_t height) {
  PclCloud::Ptr c(new PclCloud);
  c->points.reserve(n);
  adviseHugePages(c->points.data(), n * sizeof(pcl::PointXYZ));
  c->points.resize(n);
  c->width = width ? width : static_cast<std::uint32_t>(n);
  c->height = width ? height : 1;
  c->is_dense = false;
  return c;
}

const PclCloud& PointCloud::Impl::pcl() const {
  if (cloud) return *cloud;
  std::call_once(built_, [this] {
    PclCloud::Ptr c = newCloud(source->size(), source->width(), source->height());
    for (std::size_t from = 0, n = c->size(); from < n; from += kChunk)
      source->read(from, std::min(kChunk, n - from), c->points.data() + from);
    whole_ = c;
  });
  return *whole_;
}

PointCloud::PointCloud() : impl_(std::make_shared<Impl>()) {}

PointCloud::PointCloud(const std::vector<Point3f>& points) : impl_(std::make_shared<Impl>()) {
  impl_->cloud->reserve(points.size());
  for (const Point3f& p : points) impl_->cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
}

PointCloud::PointCloud(const std::vector<Point3f>& points, std::size_t width, std::size_t height)
    : PointCloud(points) {
  FOOTHOLDS_REQUIRE(width * height == points.size() && width > 0,
                    "an organized cloud needs width x height points");
  impl_->cloud->width = static_cast<std::uint32_t>(width);
  impl_->cloud->height = static_cast<std::uint32_t>(height);
  impl_->cloud->is_dense = false;
}

std::size_t PointCloud::width() const { return impl_->width(); }
std::size_t PointCloud::height() const { return impl_->height(); }

std::size_t PointCloud::size() const { return impl_->size(); }

Point3f PointCloud::at(std::size_t i) const {
  FOOTHOLDS_REQUIRE(i < size(), "a point of the cloud");
  const pcl::PointXYZ p = impl_->point(i);
  return {p.x, p.y, p.z};
}

std::vector<Point3f> PointCloud::points() const {
  std::vector<Point3f> out;
  out.reserve(size());
  impl_->forEachChunk([&](const pcl::PointXYZ* p, std::size_t n, std::size_t) {
    for (std::size_t i = 0; i < n; ++i) out.push_back({p[i].x, p[i].y, p[i].z});
  });
  return out;
}

std::size_t PointCloud::copy(std::size_t from, std::size_t n, Point3f* out) const {
  const std::size_t size = impl_->size();
  if (from >= size) return 0;
  n = std::min(n, size - from);
  pcl::PointXYZ buf[Impl::kChunk];
  for (std::size_t done = 0; done < n;) {
    const std::size_t k = std::min(Impl::kChunk, n - done);
    const pcl::PointXYZ* p = impl_->chunk(from + done, k, buf);
    for (std::size_t i = 0; i < k; ++i) out[done + i] = {p[i].x, p[i].y, p[i].z};
    done += k;
  }
  return n;
}

double OccupancyMap::resolution() const { return impl_->tree->getResolution(); }
std::size_t OccupancyMap::leafCount() const { return impl_->tree->getNumLeafNodes(); }

std::vector<Point3f> OccupancyMap::occupiedCenters(std::size_t limit) const {
  std::vector<Point3f> out;
  const octomap::OcTree& t = *impl_->tree;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end && out.size() < limit; ++it)
    if (t.isNodeOccupied(*it))
      out.push_back({static_cast<float>(it.getX()), static_cast<float>(it.getY()),
                     static_cast<float>(it.getZ())});
  return out;
}

bool OccupancyMap::occupied(double x, double y, double z) const {
  const octomap::OcTreeNode* n = impl_->tree->search(x, y, z);
  return n && impl_->tree->isNodeOccupied(n);
}

void OccupancyMap::saveBinary(const std::string& path) const {
  // A .ot path gets the full OctoMap format (what `footholds run x.ot` reads back), anything
  // else the binary .bt format. OctoMap reports progress on stdout: silenced.
  const bool full = extension(path) == "ot";
  writeViaTemporary(path, [&](const std::string& tmp) {
    const io::SilencedStreams quiet;
    bool ok = false;
    if (full) {
      std::ofstream f(tmp, std::ios::binary);
      ok = f && impl_->tree->write(f) && static_cast<bool>(f.flush());
    } else {
      // Debian's liboctomap prints debug lines on stderr (fprintf) as it writes: the .bt header
      // (OctoMap's documented binary format), then OctoMap's writeBinaryData called by its
      // qualified name, so that it is this library's own instance, compiled quiet with
      // OCTOMAP_NODEBUGOUT (perception/CMakeLists.txt), not the virtual one in liboctomap.
      const octomap::OcTree& t = *impl_->tree;
      std::ofstream f(tmp, std::ios::binary);
      f << "# Octomap OcTree binary file\n#\nid " << t.getTreeType() << "\nsize " << t.size()
        << "\nres " << t.getResolution() << "\ndata\n";
      ok = f && t.octomap::OccupancyOcTreeBase<octomap::OcTreeNode>::writeBinaryData(f) &&
           static_cast<bool>(f.flush());
    }
    return ok;
  });
}

// bagSupport, listRos1Messages and loadBag: bag.cpp (ROS 1 bag support) or no_bag.cpp;
// loadRos2 and listRos2Messages: ros2_bag.cpp.

LoadedInput loadInput(const std::string& path, const BagQuery* bag) {
  quietPcl();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) bad(path, std::strerror(errno));
  if (S_ISDIR(st.st_mode) && !isRos2Recording(path))
    bad(path, "it is a directory (not a rosbag2 folder: no metadata.yaml)");
  if (::access(path.c_str(), R_OK) != 0) bad(path, std::strerror(errno));
  if (st.st_size == 0 && !S_ISDIR(st.st_mode)) bad(path, "the file is empty (0 bytes)");
  const std::string ext = extension(path);
  if (ext == "pcd") return io::loadPcd(path);
  if (ext == "ply") return io::loadPly(path);
  if (ext == "bt" || ext == "ot") return io::loadOctomap(path, ext);
  if (ext == "bag") {
    if (!bag || bag->topic.empty())
      throw Error(ErrorKind::kUsage, "reading the ROS bag '" + path + "' needs --topic");
    return loadBag(path, *bag);
  }
  if (isRos2Recording(path)) {
    if (!bag || bag->topic.empty())
      throw Error(ErrorKind::kUsage, "reading the ROS 2 recording '" + path + "' needs --topic");
    return detail::loadRos2(path, *bag);
  }
  bad(path, "unsupported format '." + ext +
                "' (expected .pcd, .ply, .bag, .mcap, .db3, a rosbag2 folder, .bt or .ot)");
}

std::vector<BagMessage> listBagMessages(const std::string& path, const std::string& topic) {
  if (extension(path) != "bag" && isRos2Recording(path))
    return detail::listRos2Messages(path, topic);
  return detail::listRos1Messages(path, topic);
}

}  // namespace footholds::perception
