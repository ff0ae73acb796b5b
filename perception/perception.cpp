#include "perception/perception.h"

#include <chrono>

namespace footholds::perception {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PerceptionResult runPerception(const std::string& path, const PushPlane& plane,
                               const std::optional<Vec3>& sensor_origin,
                               const PerceptionOptions& options, const std::string& save_octomap, const BagQuery* bag) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const LoadedInput in = loadInput(path, bag);
  PerceptionResult r = runPerception(in, msSince(t0), plane, sensor_origin, options);
  if (!save_octomap.empty()) r.map->saveBinary(save_octomap);
  return r;
}

PerceptionResult runPerception(const LoadedInput& in, double load_ms, const PushPlane& plane,
                               const std::optional<Vec3>& sensor_origin,
                               const PerceptionOptions& options) {
  options.validate();
  PerceptionResult r;
  r.timings.load_ms = load_ms;
  r.format = in.format;
  r.points = in.points;
  r.bag_time = in.bag_time;
  r.bag_message = in.bag_message;
  auto t0 = std::chrono::steady_clock::now();
  if (in.cloud) {
    r.input = in.cloud;
    t0 = std::chrono::steady_clock::now();
    r.filtered = filterCloud(*in.cloud, plane, options.filter, options.slice, &r.counts);
    r.timings.filter_ms = msSince(t0);
    t0 = std::chrono::steady_clock::now();
    const RayClip clip{&plane, &options.filter, &options.slice};
    r.map = buildOccupancyMap(*r.filtered, sensor_origin, options.octomap, &r.ray_casting,
                              options.filter.crop ? &clip : nullptr);
    r.timings.octomap_ms = msSince(t0);
  } else {
    r.map = in.map;
  }
  r.map_leaves = r.map->leafCount();
  t0 = std::chrono::steady_clock::now();
  r.profile = sliceProfile(*r.map, r.filtered ? &*r.filtered : nullptr, plane, options.filter,
                           options.slice);
  r.timings.slice_ms = msSince(t0);
  return r;
}

}  // namespace footholds::perception
