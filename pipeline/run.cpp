#include "pipeline/run.h"

#include <sched.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <system_error>

#include "common/error.h"
#include "common/recording.h"
#include "pipeline/capture_json.h"
#include "pipeline/files.h"
#include "pipeline/json_util.h"
#include "pipeline/report.h"

namespace footholds::pipeline {
namespace {

/// The CPUs this process may run on (a second thread on one CPU only costs).
int usableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return CPU_COUNT(&set);
}

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string show(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

}  // namespace

void checkComAboveMap(const perception::PerceptionResult& p, const perception::PushPlane& plane,
                      double depth) {
  if (p.world || !p.map) return;
  const perception::Vec3& c = plane.com();
  double above = -1e300;
  bool below = false;
  const double res = p.map->resolution();
  for (double dz = res; dz <= 1.0; dz += res)
    if (p.map->occupied(c.x, c.y, c.z + dz)) above = std::max(above, c.z + dz);
  for (double dz = 0.0; dz <= depth && !below; dz += res)
    below = p.map->occupied(c.x, c.y, c.z - dz);
  // Nothing beneath, or the CoM inside occupied space (its own voxel and the one above it).
  if (above > -1e300 && (!below || (p.map->occupied(c.x, c.y, c.z) && above >= c.z + res)))
    perception::throwComBelow(above, c.z);
}

std::optional<std::string> sensorBelowTerrain(const perception::PerceptionResult& p,
                                              const terrain2d::HeightProfile& profile,
                                              const perception::PushPlane& plane) {
  if (!p.sensor_origin) return std::nullopt;
  const perception::Vec3& o = *p.sensor_origin;
  const double so = plane.s(o.x, o.y);
  double lowest = 1e300, under = -1e300;
  for (const auto& run : profile.runs)
    for (const capture::Point2& q : run) {
      lowest = std::min(lowest, q.z);
      if (std::fabs(q.x - so) <= 0.1 && std::fabs(plane.lateral(o.x, o.y)) <= 0.5)
        under = std::max(under, q.z);
    }
  if (lowest == 1e300) return std::nullopt;
  const double ground = under > -1e300 ? under : lowest;
  if (o.z >= ground) return std::nullopt;
  return "the sensor origin (z = " + show(o.z) + " m) lies below the terrain " +
         (under > -1e300 ? "under it" : "seen") + " (z = " + show(ground) +
         " m): check --sensor-origin and the cloud's frame";
}

int RunResult::feasibleCount() const {
  int n = 0;
  for (const capture::Candidate& c : capture.candidates) n += c.feasible() ? 1 : 0;
  return n;
}

double RunResult::totalMs() const {
  const perception::PerceptionTimings& t = perception.timings;
  return t.load_ms + t.frame_ms + t.filter_ms + t.octomap_ms + t.slice_ms + simplify_ms +
         capture_ms + report_ms;
}

void checkRecordingRequest(const std::string& cloud, const Config& config,
                           const perception::RecordingFrames& frames) {
  frames.validate();
  FOOTHOLDS_REQUIRE(isRecording(cloud),
                    "--fixed-frame and --base-frame read the robot's state from a recording; '" +
                        cloud + "' is not one");
  FOOTHOLDS_REQUIRE(!config.perception.frame.given(),
                    "--fixed-frame places the cloud with the recording's TF tree: drop --pose, "
                    "--up, --level (frame.*)");
}

RunResult runPipeline(const RunRequest& req) {
  req.config.validate();
  if (req.recording) {
    checkRecordingRequest(req.cloud, req.config, *req.recording);
  } else {
    (void)perception::PushPlane::make(req.com, req.vel, req.direction);  // before loading
  }
  const auto t0 = Clock::now();
  const perception::LoadedInput in =
      perception::loadInput(req.cloud, req.bag ? &*req.bag : nullptr);
  return runPipeline(in, msSince(t0), req);
}

RunResult runPipeline(const perception::LoadedInput& in, double load_ms, const RunRequest& req) {
  if (req.recording) {
    // The robot's state at the message: the frame, the CoM and its velocity from the recording.
    const auto t0 = Clock::now();
    const perception::RecordedState st = perception::recordedState(in, *req.recording);
    RunRequest placed = req;
    placed.recording.reset();
    placed.com = st.com;
    placed.vel = st.velocity;
    placed.config.perception.frame = perception::FrameOptions{};
    placed.config.perception.frame.pose = st.cloud_pose;
    // --fuse K: the K - 1 clouds before this one on its topic, each placed at its own stamp.
    std::vector<std::string> fuse_warnings;
    const perception::LoadedInput* use = &in;
    perception::LoadedInput fused;
    if (req.recording->fuse > 1 && in.bag_message && req.bag) {
      fused = in;
      const std::size_t i = *in.bag_message;
      const std::size_t k = static_cast<std::size_t>(req.recording->fuse) - 1;
      for (std::size_t j = i >= k ? i - k : 0; j < i; ++j) {
        try {
          perception::BagQuery q{req.bag->topic, std::nullopt, j};
          const perception::LoadedInput e = perception::loadInput(req.cloud, &q);
          perception::FrameOptions fo;
          fo.pose = perception::recordedCloudPose(e, *req.recording);
          perception::FrameInfo info;
          perception::PointCloud world = perception::cloudToWorld(
              *e.cloud, fo, std::nullopt, req.config.perception.filter.drop_zero_points, &info);
          fused.earlier.push_back({world, info.origin(), j});
        } catch (const Error& err) {
          if (err.kind() != ErrorKind::kInput) throw;
          fuse_warnings.push_back("fused without message " + std::to_string(j) + ": " + err.what());
        }
      }
      use = &fused;
    }
    RunResult r = runPipeline(*use, load_ms + msSince(t0), placed);
    r.recorded = st;
    r.warnings.insert(r.warnings.begin(), fuse_warnings.begin(), fuse_warnings.end());
    return r;
  }
  req.config.validate();
  RunResult r;
  r.plane = perception::PushPlane::make(req.com, req.vel, req.direction);
  r.perception_options = req.config.perception;
  r.perception = perception::runPerception(
      in, load_ms, r.plane, req.sensor_origin, req.config.perception,
      req.keep_free_space ? perception::FreeSpace::kCarve : perception::FreeSpace::kCount);
  checkComAboveMap(r.perception, r.plane, req.config.perception.filter.crop_depth);
  r.warnings = r.perception.warnings;
  if (auto w = sensorBelowTerrain(r.perception, r.perception.profile, r.plane))
    r.warnings.push_back(*w);

  auto t0 = Clock::now();
  terrain2d::SimplifyOptions so;
  so.tolerance = req.config.terrain_tolerance;
  r.problem.terrain = terrain2d::simplifyProfile(r.perception.profile, so, &r.simplify,
                                                 &r.problem.vertex_uncertainty, &r.inferred);
  if (r.inferred.any()) r.problem.vertex_height_uncertainty = r.inferred.height_uncertainty;
  r.simplify_ms = msSince(t0);

  // The 2D state (INTERFACES.md, "Frames"): x0 = 0, z0 = p.z, vx0 = v . d, vz0 = vz.
  r.problem.state = {0.0, req.com.z, r.plane.vx(), req.vel.z};
  r.problem.options = req.config.capture;
  // The stance foot and the swing foot's start in plane coordinates (s, z).
  const perception::PushPlane& pl = r.plane;
  auto inPlane = [&pl](const perception::Vec3& w) { return capture::Point2{pl.s(w.x, w.y), w.z}; };
  if (req.stance) r.problem.options.swing.stance = inPlane(*req.stance);
  if (req.swing_start) r.problem.options.swing.start = inPlane(*req.swing_start);
  t0 = Clock::now();
  r.capture = solveCaptureProblem(r.problem, CaptureRequest{});
  r.capture_ms = msSince(t0);
  if (r.problem.options.max_steps > 1) {
    bool any = false;
    for (const capture::Candidate& c : r.capture.candidates) any = any || c.steps > 0;
    if (!any)
      r.warnings.push_back("no first step stops this push within " +
                           std::to_string(r.problem.options.max_steps) + " steps");
  }

  if (!req.config.report.images) return r;  // footholds.json only
  // The two images are independent: render them side by side (one after the other in a
  // batch, whose workers are the parallelism).
  t0 = Clock::now();
  if (req.parallel_report && usableCpus() > 1) {
    auto top =
        std::async(std::launch::async, [&r, &req] { return renderTopView(r, req.config.report); });
    r.side = renderSideView(r, req.config.report);
    r.top = top.get();
  } else {
    r.side = renderSideView(r, req.config.report);
    r.top = renderTopView(r, req.config.report);
  }
  r.report_ms = msSince(t0);
  return r;
}

void writeFootholdsMap(std::ostream& out, const RunRequest& req, const RunResult& r) {
  nlohmann::json doc;
  doc["schema"] = "footholds.map/1";
  doc["input"] = inputJson(r.perception, req.cloud, req.bag, req.sensor_origin);
  if (r.recorded && req.recording) {
    const perception::RecordedState& st = *r.recorded;
    const perception::RecordingFrames& f = *req.recording;
    auto v3 = [](const perception::Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); };
    doc["input"]["recorded"] = {{"fixed_frame", f.fixed_frame},
                                {"base_frame", f.base_frame},
                                {"com_offset", v3(f.com_offset)},
                                {"cloud_pose", st.cloud_pose},
                                {"base_position", v3(st.base_position)},
                                {"base_rotation", st.base_rotation},
                                {"heading", v3(st.heading)},
                                {"com", v3(st.com)},
                                {"recorded_velocity", v3(st.recorded_velocity)},
                                {"velocity_source", st.velocity_source},
                                {"odom_topic", f.odom_topic},
                                {"push", v3(st.push)},
                                {"velocity", v3(st.velocity)},
                                {"fuse", f.fuse}};
    if (!r.perception.fused_messages.empty())
      doc["input"]["recorded"]["fused_messages"] = r.perception.fused_messages;
  }
  doc["push_plane"] = pushPlaneJson(r.plane);
  doc["terrain"] = polylinesJson(r.problem.terrain);
  doc["vertex_uncertainty"] = r.problem.vertex_uncertainty;
  doc["vertex_height_uncertainty"] = r.inferred.height_uncertainty;
  doc["inferred"] = inferredJson(r.inferred);
  doc["warnings"] = r.warnings;
  doc["terrain_stats"] = terrainStatsJson(req.config.terrain_tolerance, r.simplify);
  const perception::PushPlane plane = r.plane;
  const WorldMap world = [plane](double s, double z) {
    const perception::Vec3 w = plane.toWorld(s, z);
    return std::array<double, 3>{w.x, w.y, w.z};
  };
  doc["capture"] = captureResultObject(r.problem, CaptureRequest{}, r.capture, &world, false);
  const perception::PerceptionTimings& t = r.perception.timings;
  doc["timings_ms"] = {{"load", t.load_ms},       {"frame", t.frame_ms},
                       {"filter", t.filter_ms},   {"octomap", t.octomap_ms},
                       {"slice", t.slice_ms},     {"simplify", r.simplify_ms},
                       {"capture", r.capture_ms}, {"report", r.report_ms}};
  if (req.config.report.images) {
    doc["report"] = {
        {"images", true},
        {"side_view", imageJson(r.side, "report.png", "plane: u = u0 + k s, v = v0 - k z")},
        {"top_view", imageJson(r.top, "topdown.png", "world: u = u0 + k x, v = v0 - k y")}};
  } else {
    doc["report"] = {{"images", false}};
  }
  const bool shooting = r.problem.options.method == capture::Method::kShooting;
  writeStreamedJson(out, doc, r.capture.candidates.size(), [&](std::size_t i) {
    const capture::Candidate& c = r.capture.candidates[i];
    nlohmann::json j = captureCandidateJson(c, shooting, &world, r.capture.swing.has_value(),
                                            r.problem.options.max_steps);
    j["inferred"] = c.polyline >= 0 && r.inferred.covers(static_cast<std::size_t>(c.polyline), c.x);
    return j;
  });
  out << "\n";
}

std::string footholdsMapJson(const RunRequest& req, const RunResult& r) {
  std::ostringstream out;
  writeFootholdsMap(out, req, r);
  return out.str();
}

void writeRunOutputs(const std::string& dir, const RunRequest& req, const RunResult& r,
                     const std::vector<std::pair<std::string, std::string>>& extra) {
  std::vector<OutputFile> files;
  if (req.config.report.images) {
    files.push_back({"report.png", std::string(r.side.png.begin(), r.side.png.end())});
    files.push_back({"topdown.png", std::string(r.top.png.begin(), r.top.png.end())});
  }
  for (const auto& [name, content] : extra) files.push_back({name, content});
  // Last: the set's marker; streamed, one candidate at a time.
  OutputFile map{"footholds.json", {}, {}};
  map.write = [&](std::ostream& out) { writeFootholdsMap(out, req, r); };
  files.push_back(std::move(map));
  // An earlier run's images (or a batch run's MCAP) do not stay beside a map made without them.
  writeOutputSet(dir, files, {"report.png", "topdown.png", "footholds.mcap"});
}

}  // namespace footholds::pipeline
