// libFuzzer: the cloud loaders (PCD or PLY, chosen at build time by FUZZ_EXTENSION), on
// bytes written to a file, as users give them. Differential: whenever both our loader and
// PCL's own reader (libpcl_io) accept a file, they must read the same points, bit for bit; a
// difference aborts (the loaders are perception/point_cloud.cpp's, written from the formats'
// specifications). A file only PCL refuses is no verdict: PCL throws on some valid files
// (binary data that starts with the bytes "DATA" is read as a second DATA line:
// corpus/pcd/regression-data-in-payload.pcd).
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "common/error.h"
#include "perception/point_cloud.h"

namespace {

void compareWithPcl(const std::string& path, const footholds::perception::LoadedInput& in) {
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
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const footholds::perception::Point3f p = in.cloud->at(i);
    if (std::memcmp(&p.x, &ref[i].x, 4) || std::memcmp(&p.y, &ref[i].y, 4) ||
        std::memcmp(&p.z, &ref[i].z, 4)) {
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
    if (in.cloud) compareWithPcl(path, in);
  } catch (const footholds::Error&) {
  }
  return 0;
}
