#include "pipeline/run.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <nlohmann/json.hpp>
#include <system_error>

#include "capture/error.h"
#include "pipeline/capture_json.h"
#include "pipeline/files.h"
#include "pipeline/json_util.h"
#include "pipeline/report.h"

namespace footholds::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::string show(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

/// A CoM inside or under the ground is a bad --com: the recorded surface lies just above it
/// in its column (within 0.1 m horizontally, 1 m up) and nothing supports it from below
/// (within 0.15 m horizontally, down to crop_depth).
void checkComAboveTerrain(const perception::LoadedInput& in, const perception::PushPlane& plane,
                          double depth) {
  const perception::Vec3& c = plane.com();
  double above = -1e300;
  bool below = false;
  if (in.cloud) {
    for (const perception::Point3f& p : in.cloud->points()) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const double d = std::hypot(p.x - c.x, p.y - c.y);
      if (d <= 0.1 && p.z > c.z && p.z <= c.z + 1.0)
        above = std::max(above, static_cast<double>(p.z));
      if (d <= 0.15 && p.z <= c.z && p.z >= c.z - depth) below = true;
    }
  } else if (in.map) {
    const double res = in.map->resolution();
    for (double dz = res; dz <= 1.0; dz += res)
      if (in.map->occupied(c.x, c.y, c.z + dz)) above = std::max(above, c.z + dz);
    for (double dz = 0.0; dz <= depth && !below; dz += res)
      below = in.map->occupied(c.x, c.y, c.z - dz);
  }
  if (above > -1e300 && !below) {
    throw Error(ErrorKind::kUsage,
                "--com is below the terrain: the recorded surface above it "
                "reaches z = " +
                    show(above) + " m, the CoM is at z = " + show(c.z) +
                    " m, and nothing supports it from below");
  }
}

nlohmann::json imageJson(const Image& im, const char* file, const char* frame) {
  return {{"file", file},   {"width", im.width},       {"height", im.height},
          {"frame", frame}, {"px_per_m", im.px_per_m}, {"origin_px", {im.u0, im.v0}}};
}

}  // namespace

int RunResult::feasibleCount() const {
  int n = 0;
  for (const capture::Candidate& c : capture.candidates) n += c.feasible() ? 1 : 0;
  return n;
}

double RunResult::totalMs() const {
  const perception::PerceptionTimings& t = perception.timings;
  return t.load_ms + t.filter_ms + t.octomap_ms + t.slice_ms + simplify_ms + capture_ms + report_ms;
}

RunResult runPipeline(const RunRequest& req) {
  req.config.validate();
  RunResult r;
  r.plane = perception::PushPlane::make(req.com, req.vel, req.direction);
  r.perception_options = req.config.perception;
  auto t0 = Clock::now();
  const perception::LoadedInput in =
      perception::loadInput(req.cloud, req.bag ? &*req.bag : nullptr);
  const double load_ms = msSince(t0);
  checkComAboveTerrain(in, r.plane, req.config.perception.filter.crop_depth);
  r.perception =
      perception::runPerception(in, load_ms, r.plane, req.sensor_origin, req.config.perception);

  t0 = Clock::now();
  terrain2d::SimplifyOptions so;
  so.tolerance = req.config.terrain_tolerance;
  r.problem.terrain = terrain2d::simplifyProfile(r.perception.profile, so, &r.simplify);
  r.simplify_ms = msSince(t0);

  // The 2D state (INTERFACES.md, "Frames"): x0 = 0, z0 = p.z, vx0 = v . d, vz0 = vz.
  r.problem.state = {0.0, req.com.z, r.plane.vx(), req.vel.z};
  r.problem.options = req.config.capture;
  t0 = Clock::now();
  r.capture = solveCaptureProblem(r.problem, CaptureRequest{});
  r.capture_ms = msSince(t0);

  // The two images are independent: render them side by side.
  t0 = Clock::now();
  auto top =
      std::async(std::launch::async, [&r, &req] { return renderTopView(r, req.config.report); });
  r.side = renderSideView(r, req.config.report);
  r.top = top.get();
  r.report_ms = msSince(t0);
  return r;
}

std::string footholdsMapJson(const RunRequest& req, const RunResult& r) {
  nlohmann::json doc;
  doc["schema"] = "footholds.map/1";
  doc["input"] = inputJson(r.perception, req.cloud);
  if (req.bag) doc["input"]["bag"]["topic"] = req.bag->topic;
  if (req.sensor_origin)
    doc["input"]["sensor_origin"] = {req.sensor_origin->x, req.sensor_origin->y,
                                     req.sensor_origin->z};
  doc["push_plane"] = pushPlaneJson(r.plane);
  nlohmann::json terrain = nlohmann::json::array();
  for (const capture::Polyline& line : r.problem.terrain) {
    nlohmann::json l = nlohmann::json::array();
    for (const capture::Point2& p : line) l.push_back({p.x, p.z});
    terrain.push_back(std::move(l));
  }
  doc["terrain"] = std::move(terrain);
  doc["terrain_stats"] = {{"tolerance", req.config.terrain_tolerance},
                          {"samples", r.simplify.samples},
                          {"vertices", r.simplify.vertices},
                          {"max_deviation", r.simplify.max_deviation},
                          {"risers_snapped", r.simplify.risers_snapped}};
  const perception::PushPlane plane = r.plane;
  const WorldMap world = [plane](double s, double z) {
    const perception::Vec3 w = plane.toWorld(s, z);
    return std::array<double, 3>{w.x, w.y, w.z};
  };
  doc["capture"] = captureResultObject(r.problem, CaptureRequest{}, r.capture, &world);
  const perception::PerceptionTimings& t = r.perception.timings;
  doc["timings_ms"] = {{"load", t.load_ms},         {"filter", t.filter_ms},
                       {"octomap", t.octomap_ms},   {"slice", t.slice_ms},
                       {"simplify", r.simplify_ms}, {"capture", r.capture_ms},
                       {"report", r.report_ms}};
  doc["report"] = {
      {"side_view", imageJson(r.side, "report.png", "plane: u = u0 + k s, v = v0 - k z")},
      {"top_view", imageJson(r.top, "topdown.png", "world: u = u0 + k x, v = v0 - k y")}};
  return doc.dump(2) + "\n";
}

void writeRunOutputs(const std::string& dir, const RunRequest& req, const RunResult& r) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error(ErrorKind::kInput, "cannot use '" + dir + "' as the output directory" +
                                       (ec ? ": " + ec.message() : ""));
  }
  const std::string json = footholdsMapJson(req, r);
  writeFileAtomically(dir + "/report.png", std::string(r.side.png.begin(), r.side.png.end()));
  writeFileAtomically(dir + "/topdown.png", std::string(r.top.png.begin(), r.top.png.end()));
  writeFileAtomically(dir + "/footholds.json", json);  // last: its presence means complete
}

}  // namespace footholds::pipeline
