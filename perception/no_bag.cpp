// Builds and programs without ROS bag support: bags are refused with one clear error. The
// cloud module for non-bag inputs links this file ahead of the perception library, so that
// bag.cpp and the ROS libraries (rosbag pulls in libpython through rospack) stay out of it
// (docs/ARCHITECTURE.md, "Start-up").
#include "common/error.h"
#include "perception/detail/impl.h"
#include "perception/point_cloud.h"

namespace footholds::perception {
namespace {

[[noreturn]] void noBags(const std::string& path) {
  throw Error(ErrorKind::kInput, "cannot load '" + path +
                                     "': this build of footholds cannot read ROS bags "
                                     "(configure with FOOTHOLDS_WITH_ROSBAG)");
}

}  // namespace

bool bagSupport() { return false; }

std::vector<BagMessage> detail::listRos1Messages(const std::string& path, const std::string&) {
  noBags(path);
}

LoadedInput loadBag(const std::string& path, const BagQuery&) { noBags(path); }

detail::RecordedTransforms detail::ros1Transforms(const std::string& path) { noBags(path); }

std::vector<ros2::Odometry> detail::ros1Odometry(const std::string& path, const std::string&) {
  noBags(path);
}

}  // namespace footholds::perception
