#include "perception/perception.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "common/error.h"

namespace footholds::perception {
namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// OctoMap's keys are 16 bits a coordinate: a map holds [-32768 res, 32767 res] on each axis.
/// The corridors a run crops, fuses and slices (every strip width it may widen to), and the
/// sensor origin its rays start from, must lie inside, with a voxel to spare. @throws Error
/// (usage) naming what lies outside.
void checkMapRange(const std::vector<PushPlane>& planes, const PerceptionOptions& o,
                   const std::optional<Vec3>& origin, double res) {
  const double limit = OctomapOptions::mapHalfExtent(res);
  const FilterOptions& f = o.filter;
  const double m = f.crop_margin;
  const double w = std::max(o.slice.half_width, o.slice.max_half_width) + m;
  auto check = [&](double x, double y, double z, const char* what) {
    if (std::fabs(x) <= limit && std::fabs(y) <= limit && std::fabs(z) <= limit) return;
    char b[480];
    std::snprintf(b, sizeof b,
                  "%s reaches (%.3f, %.3f, %.3f) m, beyond the +-%.2f m an occupancy map holds "
                  "at %.3g m resolution (octomap.resolution): give the cloud and --com in a frame "
                  "near the robot (--pose), or shorten perception.crop_radius, crop_behind and "
                  "crop_depth",
                  what, x, y, z, limit, res);
    throw Error(ErrorKind::kUsage, b);
  };
  for (const PushPlane& p : planes)
    for (double s : {-f.crop_behind - m, f.crop_radius + m})
      for (double l : {-w, w})
        for (double z : {p.com().z - f.crop_depth - m, p.com().z + m})
          check(p.com().x + s * p.dx() - l * p.dy(), p.com().y + s * p.dy() + l * p.dx(), z,
                "the push-plane corridor");
  if (origin && o.octomap.ray_casting) check(origin->x, origin->y, origin->z, "the sensor origin");
}

}  // namespace

PerceptionResult runPerception(const std::string& path, const PushPlane& plane,
                               const std::optional<Vec3>& sensor_origin,
                               const PerceptionOptions& options, const std::string& save_octomap,
                               const BagQuery* bag) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const LoadedInput in = loadInput(path, bag);
  PerceptionResult r = runPerception(in, msSince(t0), plane, sensor_origin, options);
  if (!save_octomap.empty()) r.map->saveBinary(save_octomap);
  return r;
}

PerceptionResult runPerception(const LoadedInput& in, double load_ms, const PushPlane& plane,
                               const std::optional<Vec3>& sensor_origin,
                               const PerceptionOptions& options, FreeSpace free) {
  MultiPerception m =
      runPerception(in, load_ms, std::vector<PushPlane>{plane}, sensor_origin, options, free);
  PerceptionResult& r = m.shared;
  PlaneSlice& p = m.planes.front();
  // The warnings in the order they arise: the frame's, the strip's, the slice's.
  r.warnings.insert(r.warnings.end(), p.warnings.begin(), p.warnings.end());
  return std::move(m.shared);
}

MultiPerception runPerception(const LoadedInput& in, double load_ms,
                              const std::vector<PushPlane>& planes,
                              const std::optional<Vec3>& sensor_origin,
                              const PerceptionOptions& options, FreeSpace free) {
  options.validate();
  if (planes.empty()) throw Error(ErrorKind::kUsage, "runPerception: no push plane");
  for (const PushPlane& p : planes)
    if (p.com().x != planes.front().com().x || p.com().y != planes.front().com().y ||
        p.com().z != planes.front().com().z)
      throw Error(ErrorKind::kUsage, "runPerception: the push planes need one CoM");
  MultiPerception out;
  out.planes.resize(planes.size());
  PerceptionResult& r = out.shared;
  r.timings.load_ms = load_ms;
  r.format = in.format;
  r.points = in.points;
  r.bag_time = in.bag_time;
  r.bag_message = in.bag_message;
  r.frame_id = in.frame_id;
  r.stamp = in.stamp;
  r.stamp_ns = in.stamp_ns;
  std::vector<SliceOptions> slices(planes.size(), options.slice);
  std::size_t map_leaves = 0;  // of the map built from the cloud (with its free space)
  // The corridor's points of every cloud and its origin: the rays that bound gaps.
  std::vector<PointCloud> ray_clouds;
  std::vector<std::optional<Vec3>> ray_origins;
  auto t0 = std::chrono::steady_clock::now();
  checkMapRange(planes, options, sensor_origin,
                in.cloud ? options.octomap.resolution : in.map->resolution());
  if (in.cloud) {
    const FilterOptions& f = options.filter;
    r.input = in.cloud;
    r.world = cloudToWorld(*in.cloud, options.frame, in.viewpoint, f.drop_zero_points, &r.frame);
    // A sparse strip is widened (doubled) until it holds min_points, up to max_half_width:
    // the counts of every width from one pass over the cloud, per plane.
    std::vector<double> widths{options.slice.half_width};
    while (widths.back() < options.slice.max_half_width)
      widths.push_back(std::min(2.0 * widths.back(), options.slice.max_half_width));
    // The one pass over the whole cloud; every later step sees only the points near a plane
    // (and the dominant plane's check picks its points by rank from it).
    const auto t_scan = std::chrono::steady_clock::now();
    const CloudScan scan = scanCloud(*r.world, planes, f, widths.back());
    const double scan_ms = msSince(t_scan);
    if (r.frame.source == "none") {
      // Nothing says the cloud is z-up: check that its ground is.
      r.frame.ground_tilt_deg = dominantPlaneTilt(*r.world, &scan.valid);
      if (r.frame.ground_tilt_deg && *r.frame.ground_tilt_deg > 5.0) {
        char b[256];
        std::snprintf(b, sizeof b,
                      "the cloud's dominant plane is %.1f deg from horizontal and no frame was "
                      "given: if the cloud is not z-up, give --pose, --up or --level",
                      *r.frame.ground_tilt_deg);
        r.warnings.emplace_back(b);
      }
    }
    r.sensor_origin = sensor_origin;
    if (!r.sensor_origin && (r.frame.source == "pose" || r.frame.source == "viewpoint"))
      r.sensor_origin = r.frame.origin();
    r.timings.frame_ms = msSince(t0) - scan_ms;
    t0 = std::chrono::steady_clock::now();
    CropRegion region{planes, {}};
    const std::vector<std::vector<std::size_t>> all =
        countStripPoints(*r.world, scan, planes, f, widths);
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const std::vector<std::size_t>& counts = all[i];
      std::size_t pick = 0;
      while (counts[pick] < static_cast<std::size_t>(options.slice.min_points) &&
             pick + 1 < widths.size())
        ++pick;
      PlaneSlice& ps = out.planes[i];
      slices[i].half_width = widths[pick];
      ps.strip_points = counts[pick];
      region.half_widths.push_back(widths[pick]);
      if (slices[i].half_width != options.slice.half_width) {
        char b[256];
        std::snprintf(b, sizeof b,
                      "sparse cloud: the slice strip was widened from %.3f to %.3f m "
                      "(slice.max_half_width) to hold %zu points",
                      options.slice.half_width, slices[i].half_width, ps.strip_points);
        ps.warnings.emplace_back(b);
      }
    }
    const Vec3 view = r.sensor_origin.value_or(r.frame.origin());
    PointCloud cropped, dropped;
    try {
      r.filtered = filterCloud(*r.world, region, f, scan, &r.counts, view, &cropped,
                               r.sensor_origin, &dropped);
    } catch (const Error& e) {
      // A cloud in the wrong frame most often fails here: say so in the one error line.
      if (r.warnings.empty() || r.frame.source != "none") throw;
      throw Error(e.kind(), std::string(e.what()) + " (" + r.warnings.front() + ")");
    }
    r.cropped = cropped;
    r.dropped = dropped;
    // Set aside by the frame when it transformed the cloud; else filterCloud counted them.
    if (r.frame.source != "none") r.counts.zero_points += r.frame.zero_points;
    r.timings.filter_ms = msSince(t0) + scan_ms;
    t0 = std::chrono::steady_clock::now();
    const RayClip clip{&planes.front(), &options.filter, &slices.front(), &region};
    ray_clouds.push_back(*r.cropped);
    ray_origins.push_back(r.sensor_origin);
    if (in.earlier.empty()) {
      r.map = buildOccupancyMap(*r.filtered, r.sensor_origin, options.octomap, &r.ray_casting,
                                options.filter.crop ? &clip : nullptr, free, &map_leaves);
    } else {
      // The earlier clouds of the recording, each filtered in the same corridor and cast from
      // its own origin, then this one: one map of what the robot has seen; the edges are
      // placed from all of their points.
      std::vector<PointCloud> kept, corridor, gone;
      std::vector<Scan> scans;
      std::vector<std::optional<Vec3>> origins;
      for (const LoadedInput::Earlier& e : in.earlier) {
        FilterCounts counts;
        PointCloud c, d;
        try {
          kept.push_back(filterCloud(e.world, region, f, &counts, e.sensor_origin.value_or(view),
                                     &c, e.sensor_origin, &d));
        } catch (const Error& err) {
          if (err.kind() != ErrorKind::kInput) throw;
          r.warnings.push_back("fused without message " + std::to_string(e.message) + ": " +
                               err.what());
          continue;
        }
        corridor.push_back(c);
        ray_clouds.push_back(c);
        ray_origins.push_back(e.sensor_origin);
        gone.push_back(d);
        r.counts.haze_points += counts.haze_points;
        r.counts.unseen_top_points += counts.unseen_top_points;
        origins.push_back(e.sensor_origin);
        r.fused_messages.push_back(e.message);
      }
      for (std::size_t k = 0; k < kept.size(); ++k) scans.push_back({&kept[k], origins[k]});
      scans.push_back({&*r.filtered, r.sensor_origin});
      r.map = buildOccupancyMap(scans, options.octomap, &r.ray_casting,
                                options.filter.crop ? &clip : nullptr, free, &map_leaves);
      corridor.push_back(*r.cropped);
      r.cropped = concatenate(corridor);
      gone.push_back(*r.dropped);
      r.dropped = concatenate(gone);
    }
    r.timings.octomap_ms = msSince(t0);
  } else {
    r.map = in.map;
  }
  r.map_leaves = in.cloud ? map_leaves : r.map->leafCount();
  // Several planes: the map's occupied leaves listed once, each plane's strip points picked in
  // one pass (the same voxels and points, in the same order, as one plane's slice reads).
  t0 = std::chrono::steady_clock::now();
  const bool many = planes.size() > 1;
  OccupiedLeaves leaves;
  std::vector<PointCloud> strips;
  if (many) {
    leaves = occupiedLeaves(*r.map);
    std::vector<double> widths;
    for (const SliceOptions& s : slices) widths.push_back(s.half_width);
    if (r.cropped) strips = planeStrips(*r.cropped, planes, widths);
  }
  const double shared_ms = msSince(t0) / static_cast<double>(planes.size());
  for (std::size_t i = 0; i < planes.size(); ++i) {
    PlaneSlice& ps = out.planes[i];
    const SliceOptions& slice = slices[i];
    ps.half_width = slice.half_width;
    t0 = std::chrono::steady_clock::now();
    const PointCloud* points = !r.cropped ? nullptr : many ? &strips[i] : &*r.cropped;
    ps.profile =
        sliceProfile(*r.map, points, planes[i], options.filter, slice, many ? &leaves : nullptr);
    if (slice.bridge_height > 0.0 && ps.profile.runs.size() > 1 && !ray_clouds.empty()) {
      std::vector<Scan> scans;
      for (std::size_t k = 0; k < ray_clouds.size(); ++k)
        scans.push_back({&ray_clouds[k], ray_origins[k]});
      BridgeParams bp;
      bp.step = slice.step;
      bp.max_height = slice.bridge_height;
      bp.max_length = slice.bridge_max_length;
      bp.min_height = slice.edge_min_height;
      bp.below = 0.5 * r.map->resolution();
      bridgeGaps(ps.profile, stripRays(scans, planes[i], slice.half_width), bp, &ps.bridge);
    }
    ps.slice_ms = msSince(t0) + shared_ms;
    if (ps.profile.sampleCount() < 2 && in.cloud) {
      char b[320];
      std::snprintf(b, sizeof b,
                    "no terrain in the push plane: %zu points within %.3f m of it; widen the "
                    "strip (slice.max_half_width, slice.min_points), join sparser samples "
                    "(slice.max_gap = %.3f m) or check --com and --vel",
                    ps.strip_points, slice.half_width, slice.max_gap);
      ps.warnings.emplace_back(b);
    }
  }
  const PlaneSlice& first = out.planes.front();
  r.profile = first.profile;
  r.half_width = first.half_width;
  r.strip_points = first.strip_points;
  r.bridge = first.bridge;
  r.timings.slice_ms = first.slice_ms;
  return out;
}

}  // namespace footholds::perception
