// Writing PCD files (the scene generator, benchmarks, tests) with PCL's writer. A file of its
// own: libpcl_io loads VTK, and only the programs that call savePcd link it
// (docs/ARCHITECTURE.md, "Start-up").
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include "perception/atomic_file.h"
#include "perception/detail/impl.h"
#include "perception/point_cloud.h"

namespace footholds::perception {

void savePcd(const PointCloud& cloud, const std::string& path) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // one error line, not PCL's
  writeViaTemporary(
      path,
      [&](const std::string& tmp) {
        return pcl::io::savePCDFileBinary(tmp, cloud.impl().pcl()) >= 0;
      },
      ".pcd");
}

}  // namespace footholds::perception
