// libFuzzer: the cloud loaders (PCD or PLY, chosen at build time by FUZZ_EXTENSION), on
// bytes written to a file, as users give them. Differential: whenever both our loader and
// PCL's own reader (libpcl_io) accept a file, they must read the same points, bit for bit; a
// difference aborts (the loaders are perception/io/'s, written from the formats'
// specifications). A file only PCL refuses is no verdict, nor one whose header PCL reads past
// the first DATA line: its reader goes on parsing lines after DATA as header lines, so point
// data that looks like header lines changes its header, or makes it throw
// (corpus/pcd/regression-data-in-payload.pcd). The PCD header ends at its DATA line.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common/error.h"
#include "perception/point_cloud.h"

namespace {

/// The offset just after the first line that starts with "DATA" (where the PCD data begins).
long pcdDataOffset(const uint8_t* data, size_t size) {
  size_t line = 0;
  for (size_t i = 0; i < size; ++i)
    if (data[i] == '\n') {
      if (i - line >= 4 && std::memcmp(data + line, "DATA", 4) == 0)
        return static_cast<long>(i + 1);
      line = i + 1;
    }
  return -1;
}

void compareWithPcl(const std::string& path, const footholds::perception::LoadedInput& in,
                    const uint8_t* data, size_t size, long data_offset) {
  if (std::string(FUZZ_EXTENSION) == ".pcd") {
    // PCL would parse the first data line as a header line (and may allocate gigabytes for
    // it): no reference then.
    if (data_offset < 0 || data_offset > static_cast<long>(size)) return;
    const std::string first(reinterpret_cast<const char*>(data) + data_offset,
                            std::min<size_t>(16, size - static_cast<size_t>(data_offset)));
    for (const char* key : {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH",
                            "HEIGHT", "VIEWPOINT", "POINTS", "DATA", "#"})
      if (first.rfind(key, 0) == 0) return;
    if (first.empty() || first[0] == '\n' || first[0] == '\r') return;
    pcl::PCLPointCloud2 header;
    Eigen::Vector4f o;
    Eigen::Quaternionf q;
    int version = 0, type = 0;
    unsigned int idx = 0;
    try {
      pcl::PCDReader r;
      if (r.readHeader(path, header, o, q, version, type, idx) < 0) return;
    } catch (...) {
      return;
    }
    if (static_cast<long>(idx) != data_offset) return;  // PCL read past the DATA line
  }
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, rc = -1;
  try {
    if (std::string(FUZZ_EXTENSION) == ".ply") {
      pcl::PLYReader r;
      rc = r.read(path, blob, origin, orientation, version);
    } else {
      pcl::PCDReader r;
      rc = r.read(path, blob, origin, orientation, version);
    }
  } catch (...) {
    rc = -1;
  }
  if (rc < 0) return;  // PCL refuses it: no reference to compare with
  pcl::PointCloud<pcl::PointXYZ> ref;
  pcl::fromPCLPointCloud2(blob, ref);
  if (ref.size() != in.cloud->size() || ref.width != in.cloud->width() ||
      ref.height != in.cloud->height()) {
    std::fprintf(stderr, "layout differs from PCL's reader: %zu vs %zu points\n", in.cloud->size(),
                 ref.size());
    std::abort();
  }
  // One at a time and a chunk at a time (binary data is read where it lies in the file).
  const std::vector<footholds::perception::Point3f> all = in.cloud->points();
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const footholds::perception::Point3f p = in.cloud->at(i);
    if (std::memcmp(&p.x, &ref[i].x, 4) || std::memcmp(&p.y, &ref[i].y, 4) ||
        std::memcmp(&p.z, &ref[i].z, 4) || std::memcmp(&p, &all[i], sizeof p)) {
      std::fprintf(stderr, "point %zu differs from PCL's reader\n", i);
      std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path =
      "/tmp/footholds_fuzz_" + std::to_string(::getpid()) + FUZZ_EXTENSION;
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const footholds::perception::LoadedInput in = footholds::perception::loadInput(path);
    if (in.cloud) compareWithPcl(path, in, data, size, pcdDataOffset(data, size));
  } catch (const footholds::Error&) {
  }
  return 0;
}
