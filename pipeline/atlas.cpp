#include "pipeline/atlas.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <future>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>
#include <tuple>

#include "common/error.h"
#include "pipeline/atlas_page.h"
#include "pipeline/capture_json.h"
#include "pipeline/files.h"
#include "pipeline/json_util.h"
#include "pipeline/report.h"

namespace footholds::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// strtod of the whole token, or nullopt.
std::optional<double> number(const std::string& t) {
  if (t.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (true) {
    const std::size_t b = s.find(sep, a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) return out;
    a = b + 1;
  }
}

std::string show(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

/// The raster's layers as 16-bit cells: pixel = round((value - offset) / scale), 0 = no data.
struct Quantized {
  double scale = 0.001, offset = 0.0;
  std::vector<std::uint16_t> cells;
};

/// Steps of at least `unit`, fewer than 65000 of them over the layer's range; the offset is
/// `from` when given (speeds count from 0), else one step below the smallest value.
Quantized quantize(const std::vector<float>& v, double unit, std::optional<double> from) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float x : v)
    if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  Quantized q;
  q.scale = unit;
  if (std::isfinite(lo)) {
    q.offset = from ? *from : unit * (std::floor(lo / unit) - 1.0);  // pixel >= 1
    q.scale = std::max(unit, (hi - q.offset) / 65000.0);
  }
  q.cells.resize(v.size(), 0);
  for (std::size_t i = 0; i < v.size(); ++i)
    if (std::isfinite(v[i]))
      q.cells[i] = static_cast<std::uint16_t>(
          std::clamp(std::lround((v[i] - q.offset) / q.scale), 1L, 65535L));
  return q;
}

/// Cells in image order (row 0 = highest y), as PNG rows run.
std::vector<std::uint16_t> imageOrder(const AtlasRaster& r, const std::vector<std::uint16_t>& c) {
  std::vector<std::uint16_t> out(c.size());
  for (int row = 0; row < r.height; ++row)
    std::copy_n(c.begin() + static_cast<std::ptrdiff_t>(r.index(0, row)), r.width,
                out.begin() + static_cast<std::ptrdiff_t>(r.index(0, r.height - 1 - row)));
  return out;
}

struct Layers {
  Quantized min_speed, max_speed, directions, elevation;
  Quantized steps;  ///< with max_steps > 1 (no cells otherwise)
};

Layers quantizeLayers(const AtlasRaster& r) {
  Layers l;
  l.min_speed = quantize(r.min_speed, 0.001, 0.0);  // 1 mm/s steps up to 65 m/s
  l.max_speed = quantize(r.max_speed, 0.001, 0.0);
  l.directions.scale = 1.0;
  l.directions.cells = r.directions;
  l.elevation = quantize(r.elevation, 0.001, std::nullopt);
  l.steps.scale = 1.0;
  l.steps.cells = r.steps;
  return l;
}

void rasterize(Atlas& a) {
  AtlasRaster& r = a.raster;
  const perception::Vec3& com = a.directions.front().plane.com();
  const perception::FilterOptions& f = a.perception_options.filter;
  // Every foothold lies within crop_radius of the CoM: a square of 2 half + 1 cells with the
  // CoM at the centre of the middle one, so that a mirror through the CoM or a quarter turn
  // about it maps cells onto cells.
  const double reach = std::max(f.crop_radius, f.crop_behind) + f.crop_margin;
  const long half = static_cast<long>(std::ceil(reach / r.resolution - 0.5 - 1e-9));
  const double side = 2.0 * static_cast<double>(half) + 1.0;
  if (side * side > 64e6)
    throw Error(ErrorKind::kUsage, "atlas.raster_resolution " + show(r.resolution) +
                                       " m would make a raster of over 64 million cells "
                                       "(perception.crop_radius " +
                                       show(f.crop_radius) + " m): use a coarser one");
  r.width = r.height = static_cast<int>(side);
  r.origin_x = com.x - (static_cast<double>(half) + 0.5) * r.resolution;
  r.origin_y = com.y - (static_cast<double>(half) + 0.5) * r.resolution;
  const std::size_t n = static_cast<std::size_t>(r.width) * static_cast<std::size_t>(r.height);
  r.min_speed.assign(n, kNaN);
  r.max_speed.assign(n, kNaN);
  r.elevation.assign(n, kNaN);
  r.directions.assign(n, 0);
  const bool by_steps = a.capture_options.max_steps > 1;
  r.steps.assign(by_steps ? n : 0, 0);
  if (by_steps)
    for (const AtlasPush& p : a.pushes) {
      const AtlasDirection& d = a.directions[static_cast<std::size_t>(p.direction)];
      for (const capture::Candidate& c : p.candidates) {
        if (c.steps <= 0) continue;
        const perception::Vec3 w = d.plane.toWorld(c.x, c.z);
        int col = 0, row = 0;
        if (!r.cellOf(w.x, w.y, &col, &row)) continue;
        std::uint16_t& s = r.steps[r.index(col, row)];
        if (s == 0 || c.steps < s) s = static_cast<std::uint16_t>(c.steps);
      }
    }
  std::vector<int> last(n, -1);
  for (const AtlasPush& p : a.pushes) {
    const AtlasDirection& d = a.directions[static_cast<std::size_t>(p.direction)];
    const auto v = static_cast<float>(a.speeds[static_cast<std::size_t>(p.speed)]);
    for (const capture::Candidate& c : p.candidates) {
      if (!c.feasible()) continue;
      const perception::Vec3 w = d.plane.toWorld(c.x, c.z);
      int col = 0, row = 0;
      if (!r.cellOf(w.x, w.y, &col, &row)) continue;
      const std::size_t i = r.index(col, row);
      r.min_speed[i] = std::isnan(r.min_speed[i]) ? v : std::min(r.min_speed[i], v);
      r.max_speed[i] = std::isnan(r.max_speed[i]) ? v : std::max(r.max_speed[i], v);
      if (last[i] != p.direction) ++r.directions[i], last[i] = p.direction;
    }
  }
  // The elevation: each direction's terrain drawn along its push line (the highest where
  // lines meet), sampled at a quarter cell.
  for (const AtlasDirection& d : a.directions)
    for (const capture::Polyline& line : d.terrain)
      for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        const capture::Point2 p = line[k], q = line[k + 1];
        const bool riser = q.x == p.x;
        const int steps =
            riser ? 0 : static_cast<int>(std::ceil(std::fabs(q.x - p.x) / (0.25 * r.resolution)));
        for (int j = 0; j <= steps; ++j) {
          const double t = steps ? static_cast<double>(j) / steps : 0.0;
          const perception::Vec3 w = d.plane.toWorld(
              p.x + t * (q.x - p.x), riser ? std::max(p.z, q.z) : p.z + t * (q.z - p.z));
          int col = 0, row = 0;
          if (!r.cellOf(w.x, w.y, &col, &row)) continue;
          float& e = r.elevation[r.index(col, row)];
          const auto wz = static_cast<float>(w.z);
          e = std::isnan(e) ? wz : std::max(e, wz);
        }
      }
}

/// The pushes' capture problems and their solutions, direction by direction.
void solvePushes(Atlas& a) {
  a.pushes.clear();
  a.pushes.reserve(a.directions.size() * a.speeds.size());
  std::size_t total = 0;
  for (std::size_t i = 0; i < a.directions.size(); ++i) {
    const auto t0 = Clock::now();
    for (std::size_t j = 0; j < a.speeds.size(); ++j) {
      const CaptureReport rep = solveCaptureProblem(a.problem(i, a.speeds[j]), CaptureRequest{});
      AtlasPush p;
      p.direction = static_cast<int>(i);
      p.speed = static_cast<int>(j);
      total += rep.candidates.size();
      if (total > kMaxAtlasCandidates)
        throw Error(ErrorKind::kUsage, "the atlas would hold over " +
                                           std::to_string(kMaxAtlasCandidates) + " candidates (" +
                                           std::to_string(a.directions.size()) + " directions x " +
                                           std::to_string(a.speeds.size()) +
                                           " speeds): use fewer directions or speeds, or a coarser "
                                           "capture.resolution");
      p.candidates = rep.candidates;
      a.step_pairs += rep.step_pairs;
      if (a.step_pairs > kMaxAtlasStepPairs)
        throw Error(ErrorKind::kUsage,
                    "the atlas's plans of up to " + std::to_string(a.capture_options.max_steps) +
                        " steps would examine more than 1e9 pairs of footholds: set "
                        "swing.max_step, a coarser capture.resolution, or fewer directions, "
                        "speeds or capture.max_steps");
      p.straight_path = rep.straight_path;
      p.choice = rep.choice;
      p.swing = rep.swing;
      for (const capture::Candidate& c : p.candidates) {
        p.feasible += c.feasible() ? 1 : 0;
        if (c.steps > 0 && (p.min_steps == 0 || c.steps < p.min_steps)) p.min_steps = c.steps;
      }
      a.pushes.push_back(std::move(p));
    }
    a.directions[i].capture_ms = msSince(t0);
    a.capture_ms += a.directions[i].capture_ms;
  }
}

void validateRequest(const AtlasRequest& req) {
  req.config.validate();
  if (req.directions.empty())
    throw Error(ErrorKind::kUsage, "the atlas needs at least one push direction");
  if (req.directions.size() > 3600)
    throw Error(ErrorKind::kUsage, "at most 3600 push directions (" +
                                       std::to_string(req.directions.size()) + " given)");
  if (req.speeds.empty()) throw Error(ErrorKind::kUsage, "the atlas needs at least one speed");
  if (req.speeds.size() > 1000)
    throw Error(ErrorKind::kUsage,
                "at most 1000 speeds (" + std::to_string(req.speeds.size()) + " given)");
  for (double v : req.speeds)
    if (!std::isfinite(v) || v <= 0.0 || v > capture::kMaxSpeed)
      throw Error(ErrorKind::kUsage, "every push speed must be in (0, " +
                                         std::to_string(static_cast<int>(capture::kMaxSpeed)) +
                                         "] m/s (got " + std::to_string(v) + ")");
  if (!std::isfinite(req.vz) || std::fabs(req.vz) > capture::kMaxSpeed)
    throw Error(ErrorKind::kUsage, "--vz must be a finite speed");
  // A repeated direction (within 1e-9 rad): neighbours by angle, the last one and the first
  // across +-pi too.
  std::vector<std::pair<double, std::size_t>> angles;
  for (std::size_t i = 0; i < req.directions.size(); ++i)
    angles.emplace_back(std::atan2(req.directions[i].second, req.directions[i].first), i);
  std::sort(angles.begin(), angles.end());
  for (std::size_t k = 0; k < angles.size() && angles.size() > 1; ++k) {
    const auto& a = angles[k];
    const auto& b = angles[(k + 1) % angles.size()];
    const double d = k + 1 < angles.size() ? b.first - a.first : b.first + 2.0 * kPi - a.first;
    if (d < 1e-9)
      throw Error(ErrorKind::kUsage,
                  "push direction " + std::to_string(std::max(a.second, b.second) + 1) +
                      " repeats direction " + std::to_string(std::min(a.second, b.second) + 1));
  }
}

}  // namespace

std::vector<std::pair<double, double>> evenDirections(int n) {
  if (n < 1 || n > 3600)
    throw Error(ErrorKind::kUsage,
                "--directions must be in [1, 3600] (got " + std::to_string(n) + ")");
  std::vector<std::pair<double, double>> d;
  d.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    // With n a multiple of 4 each quarter is the first one turned exactly: a quarter turn of
    // the scene maps directions (and the atlas) onto each other with no rounding.
    int q = 0, r = i;
    if (n % 4 == 0) q = i / (n / 4), r = i % (n / 4);
    const double t = 2.0 * kPi * r / n;
    double c = r == 0 ? 1.0 : std::cos(t), s = r == 0 ? 0.0 : std::sin(t);
    for (int k = 0; k < q; ++k) std::tie(c, s) = std::make_pair(-s, c);
    d.emplace_back(c, s);
  }
  return d;
}

std::vector<double> parseSpeeds(const std::string& text) {
  const std::string form = "--speeds takes MIN:MAX:STEP or one speed, in m/s (got '" + text + "')";
  const std::vector<std::string> parts = split(text, ':');
  std::vector<double> v;
  if (parts.size() == 1) {
    const std::optional<double> x = number(parts[0]);
    if (!x) throw Error(ErrorKind::kUsage, form);
    v.push_back(*x);
  } else if (parts.size() == 3) {
    const std::optional<double> lo = number(parts[0]), hi = number(parts[1]),
                                step = number(parts[2]);
    if (!lo || !hi || !step) throw Error(ErrorKind::kUsage, form);
    if (*step <= 0.0) throw Error(ErrorKind::kUsage, "--speeds: STEP must be positive");
    if (*hi < *lo) throw Error(ErrorKind::kUsage, "--speeds: MAX must be at least MIN");
    const double count = std::floor((*hi - *lo) / *step + 1e-9) + 1.0;
    if (!(count <= 1000)) {  // also an overflowing count (1:1e300:1e-300)
      char b[64];
      std::snprintf(b, sizeof b, "%.3g", count);
      throw Error(ErrorKind::kUsage,
                  "--speeds: at most 1000 speeds (" + text + " gives " +
                      (std::isfinite(count) ? std::string(b) : "infinitely many") + ")");
    }
    for (long i = 0; i < static_cast<long>(count); ++i)
      v.push_back(*lo + static_cast<double>(i) * *step);
  } else {
    throw Error(ErrorKind::kUsage, form);
  }
  for (double x : v)
    if (x <= 0.0 || x > capture::kMaxSpeed)
      throw Error(ErrorKind::kUsage, "--speeds: every speed must be in (0, 10000] m/s");
  return v;
}

std::vector<std::pair<double, double>> parseDirectionList(const std::string& text) {
  std::vector<std::pair<double, double>> out;
  for (const std::string& item : split(text, ';')) {
    const std::vector<std::string> xy = split(item, ',');
    const std::optional<double> x = xy.size() == 2 ? number(xy[0]) : std::nullopt;
    const std::optional<double> y = xy.size() == 2 ? number(xy[1]) : std::nullopt;
    if (!x || !y)
      throw Error(ErrorKind::kUsage,
                  "--direction-list takes DX,DY;DX,DY;... (got '" + item + "' in '" + text + "')");
    const double n = std::hypot(*x, *y);
    if (!(n > 0.0) || !std::isfinite(n))
      throw Error(ErrorKind::kUsage, "--direction-list: direction '" + item + "' is zero");
    out.emplace_back(*x / n, *y / n);
  }
  return out;
}

bool AtlasRaster::cellOf(double x, double y, int* col, int* row) const {
  const double u = std::floor((x - origin_x) / resolution);
  const double v = std::floor((y - origin_y) / resolution);
  if (!(u >= 0.0 && v >= 0.0 && u < width && v < height)) return false;
  *col = static_cast<int>(u), *row = static_cast<int>(v);
  return true;
}

double Atlas::totalMs() const {
  const perception::PerceptionTimings& t = perception.timings;
  double slice = 0.0;
  for (const AtlasDirection& d : directions) slice += d.slice.slice_ms;
  return t.load_ms + t.frame_ms + t.filter_ms + t.octomap_ms + slice + simplify_ms + capture_ms +
         raster_ms + report_ms;
}

CaptureProblem Atlas::problem(std::size_t direction, double speed) const {
  const AtlasDirection& d = directions.at(direction);
  CaptureProblem p;
  p.terrain = d.terrain;
  p.vertex_uncertainty = d.vertex_uncertainty;
  if (d.inferred.any()) p.vertex_height_uncertainty = d.inferred.height_uncertainty;
  // The 2D state (INTERFACES.md, "Frames"): x0 = 0, z0 = p.z, vx0 = v . d, vz0 = vz.
  p.state = {0.0, d.plane.com().z, speed, vz};
  p.options = capture_options;
  // The stance foot and the swing foot's start in this push plane's coordinates (s, z).
  if (stance) p.options.swing.stance = capture::Point2{d.plane.s(stance->x, stance->y), stance->z};
  if (swing_start)
    p.options.swing.start =
        capture::Point2{d.plane.s(swing_start->x, swing_start->y), swing_start->z};
  return p;
}

AtlasQuery Atlas::feasibleFootholds(double vx, double vy) const {
  const double v = std::hypot(vx, vy);
  if (!std::isfinite(v) || !(v > 0.0))
    throw Error(ErrorKind::kUsage, "an atlas query needs a finite, non-zero horizontal velocity");
  const double t = std::atan2(vy, vx);
  // The computed directions nearest on either side (by angle).
  std::size_t lo = 0, hi = 0;
  double d_lo = 1e300, d_hi = 1e300;
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const double a = std::atan2(directions[i].plane.dy(), directions[i].plane.dx());
    double d = std::remainder(a - t, 2.0 * kPi);  // in [-pi, pi]
    if (d <= 0.0 && -d < d_lo) d_lo = -d, lo = i;
    if (d >= 0.0 && d < d_hi) d_hi = d, hi = i;
  }
  AtlasQuery q;
  std::vector<std::size_t> use;
  if (std::min(d_lo, d_hi) < 1e-9) {
    q.exact = true;
    use.push_back(d_lo <= d_hi ? lo : hi);
  } else {
    q.angle_offset = std::min(d_lo, d_hi);
    use.push_back(lo);
    if (hi != lo) use.push_back(hi);
  }
  for (std::size_t i : use) {
    const perception::PushPlane& plane = directions[i].plane;
    const CaptureReport rep = solveCaptureProblem(problem(i, v), CaptureRequest{});
    for (const capture::Candidate& c : rep.candidates) {
      if (!c.feasible()) continue;
      const perception::Vec3 w = plane.toWorld(c.x, c.z);
      q.footholds.push_back({{w.x, w.y, w.z}, c.com_height, c.a, c.b, static_cast<int>(i)});
    }
  }
  return q;
}

Atlas buildAtlas(const perception::LoadedInput& input, double load_ms, const AtlasRequest& req,
                 bool images) {
  validateRequest(req);
  Atlas a;
  a.speeds = req.speeds;
  a.vz = req.vz;
  a.capture_options = req.config.capture;
  a.stance = req.stance;
  a.swing_start = req.swing_start;
  a.perception_options = req.config.perception;
  a.raster.resolution = req.config.atlas.raster_resolution;
  std::vector<perception::PushPlane> planes;
  for (const auto& d : req.directions) {
    const double v = req.speeds.front();
    planes.push_back(perception::PushPlane::make(req.com, {v * d.first, v * d.second, req.vz},
                                                 std::make_optional(d)));
  }
  perception::MultiPerception mp = perception::runPerception(
      input, load_ms, planes, req.sensor_origin, req.config.perception,
      req.carve_free_space ? perception::FreeSpace::kCarve : perception::FreeSpace::kNone);
  a.perception = std::move(mp.shared);
  checkComAboveMap(a.perception, planes.front(), req.config.perception.filter.crop_depth);
  a.warnings = a.perception.warnings;

  terrain2d::SimplifyOptions so;
  so.tolerance = req.config.terrain_tolerance;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    AtlasDirection d;
    d.given = req.directions[i];
    d.plane = planes[i];
    d.slice = std::move(mp.planes[i]);
    if (auto w = sensorBelowTerrain(a.perception, d.slice.profile, d.plane))
      d.slice.warnings.push_back(*w);
    for (const std::string& w : d.slice.warnings)
      a.warnings.push_back("direction " + std::to_string(i) + " (" + show(d.plane.dx()) + ", " +
                           show(d.plane.dy()) + "): " + w);
    const auto t0 = Clock::now();
    d.terrain = terrain2d::simplifyProfile(d.slice.profile, so, &d.simplify, &d.vertex_uncertainty,
                                           &d.inferred);
    d.simplify_ms = msSince(t0);
    a.simplify_ms += d.simplify_ms;
    a.directions.push_back(std::move(d));
  }
  solvePushes(a);
  auto t0 = Clock::now();
  rasterize(a);
  a.raster_ms = msSince(t0);
  if (images) {
    t0 = Clock::now();
    auto polar = std::async(std::launch::async,
                            [&a, &req] { return renderPolarView(a, req.config.report); });
    a.atlas_image = renderAtlasView(a, req.config.report);
    a.polar_image = polar.get();
    a.report_ms = msSince(t0);
  }
  return a;
}

Atlas buildAtlas(const AtlasRequest& req) {
  validateRequest(req);  // before loading a large file
  const auto t0 = Clock::now();
  const perception::LoadedInput in =
      perception::loadInput(req.cloud, req.bag ? &*req.bag : nullptr);
  return buildAtlas(in, msSince(t0), req, req.config.report.images);
}

namespace {

/// A push's first footholds by the steps that stop the robot from them: for "1", "2" and "3",
/// the runs of consecutive grid points (on one polyline) needing exactly that many, each as
/// [s_first, s_last] along the push plane with "world" ends.
nlohmann::json firstStepIntervals(const std::vector<capture::Candidate>& cands,
                                  const perception::PushPlane& plane) {
  nlohmann::json out = nlohmann::json::object();
  for (int n = 1; n <= 3; ++n) {
    nlohmann::json runs = nlohmann::json::array();
    std::size_t i = 0;
    while (i < cands.size()) {
      if (cands[i].steps != n) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j + 1 < cands.size() && cands[j + 1].steps == n &&
             cands[j + 1].polyline == cands[i].polyline && cands[j + 1].k == cands[j].k + 1)
        ++j;
      const perception::Vec3 a = plane.toWorld(cands[i].x, cands[i].z);
      const perception::Vec3 b = plane.toWorld(cands[j].x, cands[j].z);
      runs.push_back({{"s", {cands[i].x, cands[j].x}},
                      {"world", {{a.x, a.y, a.z}, {b.x, b.y, b.z}}},
                      {"candidates", j - i + 1}});
      i = j + 1;
    }
    out[std::to_string(n)] = std::move(runs);
  }
  return out;
}

}  // namespace

void writeAtlasJson(std::ostream& out, const AtlasRequest& req, const Atlas& a) {
  nlohmann::json doc;
  doc["schema"] = "footholds.atlas/1";
  doc["input"] = inputJson(a.perception, req.cloud, req.bag, req.sensor_origin);
  doc["com"] = {req.com.x, req.com.y, req.com.z};
  doc["vz"] = req.vz;
  doc["speeds"] = a.speeds;
  // The solver settings, once (each push has the state and the candidates).
  nlohmann::json settings = captureResultObject(a.problem(0, a.speeds.front()), CaptureRequest{},
                                                CaptureReport{}, nullptr);
  nlohmann::json cap = nlohmann::json::object();
  for (const char* k : {"method", "gravity", "resolution", "limits", "shooting"})
    if (settings.contains(k)) cap[k] = settings[k];
  doc["capture"] = std::move(cap);
  nlohmann::json dirs = nlohmann::json::array();
  for (std::size_t i = 0; i < a.directions.size(); ++i) {
    const AtlasDirection& d = a.directions[i];
    dirs.push_back({{"index", i},
                    {"direction", {d.plane.dx(), d.plane.dy()}},
                    {"push_plane", pushPlaneJson(d.plane)},
                    {"half_width", d.slice.half_width},
                    {"strip_points", d.slice.strip_points},
                    {"terrain", polylinesJson(d.terrain)},
                    {"vertex_uncertainty", d.vertex_uncertainty},
                    {"vertex_height_uncertainty", d.inferred.height_uncertainty},
                    {"inferred", inferredJson(d.inferred)},
                    {"terrain_stats", terrainStatsJson(req.config.terrain_tolerance, d.simplify)},
                    {"warnings", d.slice.warnings}});
  }
  doc["directions"] = std::move(dirs);
  // The pushes: streamed, one at a time (writeStreamedJson below).
  auto push = [&](std::size_t k) {
    const AtlasPush& p = a.pushes[k];
    const AtlasDirection& d = a.directions[static_cast<std::size_t>(p.direction)];
    const perception::PushPlane plane = d.plane;
    const WorldMap world = [plane](double s, double z) {
      const perception::Vec3 w = plane.toWorld(s, z);
      return std::array<double, 3>{w.x, w.y, w.z};
    };
    CaptureReport rep;  // the push's candidates (written below), straight path and steps
    rep.candidates = p.candidates;
    rep.straight_path = p.straight_path;
    rep.choice = p.choice;
    rep.swing = p.swing;
    const double v = a.speeds[static_cast<std::size_t>(p.speed)];
    const CaptureProblem problem = a.problem(static_cast<std::size_t>(p.direction), v);
    const nlohmann::json c = captureResultObject(problem, CaptureRequest{}, rep, &world, false);
    const bool shooting = problem.options.method == capture::Method::kShooting;
    nlohmann::json cands = nlohmann::json::array();
    for (const capture::Candidate& one : p.candidates) {
      nlohmann::json j = captureCandidateJson(one, shooting, &world, p.swing.has_value(),
                                              problem.options.max_steps);
      j["inferred"] =
          one.polyline >= 0 && d.inferred.covers(static_cast<std::size_t>(one.polyline), one.x);
      cands.push_back(std::move(j));
    }
    nlohmann::json j{{"direction_index", p.direction},
                     {"direction", {plane.dx(), plane.dy()}},
                     {"speed", v},
                     {"state", c["state"]},
                     {"candidates", std::move(cands)},
                     {"straight_path", c["straight_path"]},
                     {"chosen", c["chosen"]},
                     {"most_robust", c["most_robust"]},
                     {"summary", {{"candidates", p.candidates.size()}, {"feasible", p.feasible}}}};
    if (c.contains("swing")) j["swing"] = c["swing"];
    if (problem.options.max_steps > 1) {
      j["summary"]["min_steps"] = c["summary"]["min_steps"];
      j["summary"]["steps"] = c["summary"]["steps"];
      j["first_steps"] = firstStepIntervals(p.candidates, plane);
    }
    return j;
  };
  doc["pushes"] = kStreamedArray;
  const AtlasRaster& r = a.raster;
  doc["raster"] = {{"header", "raster.json"},
                   {"origin", {r.origin_x, r.origin_y}},
                   {"resolution", r.resolution},
                   {"width", r.width},
                   {"height", r.height}};
  doc["point_set"] = {{"file", "atlas.ply"}, {"points", a.feasibleCount()}};
  doc["warnings"] = a.warnings;
  double slice = 0.0;
  for (const AtlasDirection& d : a.directions) slice += d.slice.slice_ms;
  const perception::PerceptionTimings& t = a.perception.timings;
  doc["timings_ms"] = {
      {"load", t.load_ms},       {"frame", t.frame_ms},   {"filter", t.filter_ms},
      {"octomap", t.octomap_ms}, {"slice", slice},        {"simplify", a.simplify_ms},
      {"capture", a.capture_ms}, {"raster", a.raster_ms}, {"report", a.report_ms}};
  if (!a.atlas_image.png.empty()) {
    doc["report"] = {
        {"images", true},
        {"atlas_view", imageJson(a.atlas_image, "atlas.png", "world: u = u0 + k x, v = v0 - k y")},
        {"polar_view", imageJson(a.polar_image, "polar.png",
                                 "speed: u = u0 + k v cos(angle), v = v0 - k v sin(angle)")},
        {"page", {{"file", "atlas.html"}, {"data", kAtlasPageSchema}}}};
  } else {
    doc["report"] = {{"images", false}};
  }
  writeStreamedJson(out, doc, a.pushes.size(), push, -1);
  out << "\n";
}

std::string atlasJson(const AtlasRequest& req, const Atlas& a) {
  std::ostringstream out;
  writeAtlasJson(out, req, a);
  return out.str();
}

namespace {

std::string rasterHeader(const AtlasRaster& r, const Layers& l) {
  auto layer = [](const char* file, const char* unit, const Quantized& q, const char* what) {
    return nlohmann::json{{"file", file},       {"unit", unit}, {"scale", q.scale},
                          {"offset", q.offset}, {"nodata", 0},  {"meaning", what}};
  };
  nlohmann::json doc = {
      {"schema", "footholds.raster/1"},
      {"frame", "world"},
      {"origin", {r.origin_x, r.origin_y}},
      {"resolution", r.resolution},
      {"width", r.width},
      {"height", r.height},
      {"encoding",
       "16-bit grey PNG per layer; value = offset + scale * pixel; pixel 0 = no data; image row "
       "0 is the highest y (cell row height - 1), column 0 the lowest x"},
      {"layers",
       {{"min_speed", layer("raster_min_speed.png", "m/s", l.min_speed,
                            "the slowest push of the atlas that a foothold in the cell captures "
                            "feasibly")},
        {"max_speed", layer("raster_max_speed.png", "m/s", l.max_speed, "the fastest such push")},
        {"directions", layer("raster_directions.png", "count", l.directions,
                             "how many push directions have a feasible foothold in the cell")},
        {"elevation", layer("raster_elevation.png", "m", l.elevation,
                            "the height of the atlas's terrain (each direction's polylines "
                            "along its push line; the highest where lines meet)")}}}};
  if (!l.steps.cells.empty())
    doc["layers"]["steps"] =
        layer("raster_steps.png", "steps", l.steps,
              "the least steps that stop the robot from a first foothold in the cell, over "
              "every push of the atlas (capture.max_steps)");
  return dumpJson(doc, 2) + "\n";
}

}  // namespace

std::string rasterJson(const Atlas& a) { return rasterHeader(a.raster, quantizeLayers(a.raster)); }

std::string atlasPly(const Atlas& a) {
  std::string body;
  std::size_t n = 0;
  auto put = [&body](const void* p, std::size_t k) {
    body.append(static_cast<const char*>(p), k);  // little-endian hosts (x86-64, arm64)
  };
  for (const AtlasPush& p : a.pushes) {
    const AtlasDirection& d = a.directions[static_cast<std::size_t>(p.direction)];
    for (const capture::Candidate& c : p.candidates) {
      if (!c.feasible()) continue;
      const perception::Vec3 w = d.plane.toWorld(c.x, c.z);
      const float xyz[3] = {static_cast<float>(w.x), static_cast<float>(w.y),
                            static_cast<float>(w.z)};
      const float props[4] = {static_cast<float>(d.plane.dx()), static_cast<float>(d.plane.dy()),
                              static_cast<float>(a.speeds[static_cast<std::size_t>(p.speed)]),
                              static_cast<float>(c.com_height)};
      const std::int32_t index = p.direction;
      put(xyz, sizeof xyz);
      put(props, sizeof props);
      put(&index, sizeof index);
      ++n;
    }
  }
  const std::string header =
      "ply\nformat binary_little_endian 1.0\n"
      "comment footholds atlas: every feasible foothold of every push, world frame [m] "
      "(atlas.json has them in double precision)\n"
      "comment direction_x/y: the push direction; speed [m/s]; com_height: gamma [m]\n"
      "element vertex " +
      std::to_string(n) +
      "\nproperty float x\nproperty float y\nproperty float z\n"
      "property float direction_x\nproperty float direction_y\nproperty float speed\n"
      "property float com_height\nproperty int direction_index\nend_header\n";
  return header + body;
}

void writeAtlasOutputs(const std::string& dir, const AtlasRequest& req, const Atlas& a) {
  std::vector<OutputFile> files;
  const Layers l = quantizeLayers(a.raster);
  auto png = [&](const char* name, const Quantized& q) {
    const std::vector<unsigned char> bytes =
        encodeGray16(a.raster.width, a.raster.height, imageOrder(a.raster, q.cells));
    files.push_back({name, std::string(bytes.begin(), bytes.end())});
  };
  png("raster_min_speed.png", l.min_speed);
  png("raster_max_speed.png", l.max_speed);
  png("raster_directions.png", l.directions);
  png("raster_elevation.png", l.elevation);
  if (!l.steps.cells.empty()) png("raster_steps.png", l.steps);
  files.push_back({"raster.json", rasterHeader(a.raster, l)});
  files.push_back({"atlas.ply", atlasPly(a)});
  if (!a.atlas_image.png.empty()) {
    files.push_back({"atlas.png", std::string(a.atlas_image.png.begin(), a.atlas_image.png.end())});
    files.push_back({"polar.png", std::string(a.polar_image.png.begin(), a.polar_image.png.end())});
    // The page to explore the pushes with (atlas_page.h), streamed a push at a time.
    OutputFile page{"atlas.html", {}, {}};
    page.write = [&](std::ostream& out) { writeAtlasPage(out, req, a); };
    files.push_back(std::move(page));
  }
  // Last: the set's marker; streamed, one push at a time.
  OutputFile json{"atlas.json", {}, {}};
  json.write = [&](std::ostream& out) { writeAtlasJson(out, req, a); };
  files.push_back(std::move(json));
  writeOutputSet(dir, files, {"atlas.png", "polar.png", "atlas.html", "raster_steps.png"});
}

}  // namespace footholds::pipeline
