#include "pipeline/mcap_output.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>

#include "capture/swing.h"
#include "common/error.h"
#include "perception/mcap_writer.h"
#include "pipeline/atlas.h"
#include "pipeline/files.h"
#include "pipeline/ros2_out.h"
#include "pipeline/run.h"

namespace footholds::pipeline {
namespace fs = std::filesystem;
using ros2out::Color;
using ros2out::Marker;
using ros2out::Point;

namespace {

// The colours of report.png (feasible red, infeasible blue), RGBA in [0, 1].
constexpr Color kFeasible{0.86f, 0.08f, 0.08f, 1.0f};
constexpr Color kInfeasible{0.12f, 0.35f, 0.86f, 1.0f};
constexpr Color kTerrain{0.2f, 0.2f, 0.2f, 1.0f};
constexpr Color kCom{0.1f, 0.6f, 0.1f, 1.0f};
constexpr Color kStraight{0.95f, 0.55f, 0.05f, 1.0f};
constexpr Color kPath{0.86f, 0.4f, 0.4f, 0.6f};
constexpr Color kChosen{0.55f, 0.0f, 0.55f, 1.0f};
constexpr Color kSwing{0.1f, 0.6f, 0.1f, 1.0f};

/// Samples per CoM path and per fall.
constexpr int kPathSamples = 24;

/// The unit quaternion (x, y, z, w) of a row-major rotation matrix.
std::array<double, 4> quaternionOf(const std::array<double, 9>& r) {
  const double tr = r[0] + r[4] + r[8];
  double x, y, z, w;
  if (tr > 0.0) {
    const double s = 2.0 * std::sqrt(tr + 1.0);
    w = 0.25 * s;
    x = (r[7] - r[5]) / s;
    y = (r[2] - r[6]) / s;
    z = (r[3] - r[1]) / s;
  } else if (r[0] > r[4] && r[0] > r[8]) {
    const double s = 2.0 * std::sqrt(1.0 + r[0] - r[4] - r[8]);
    w = (r[7] - r[5]) / s;
    x = 0.25 * s;
    y = (r[1] + r[3]) / s;
    z = (r[2] + r[6]) / s;
  } else if (r[4] > r[8]) {
    const double s = 2.0 * std::sqrt(1.0 + r[4] - r[0] - r[8]);
    w = (r[2] - r[6]) / s;
    x = (r[1] + r[3]) / s;
    y = 0.25 * s;
    z = (r[5] + r[7]) / s;
  } else {
    const double s = 2.0 * std::sqrt(1.0 + r[8] - r[0] - r[4]);
    w = (r[3] - r[1]) / s;
    x = (r[2] + r[6]) / s;
    y = (r[5] + r[7]) / s;
    z = 0.25 * s;
  }
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  return {x / n, y / n, z / n, w / n};
}

Point world(const perception::PushPlane& plane, double s, double z) {
  const perception::Vec3 w = plane.toWorld(s, z);
  return {w.x, w.y, w.z};
}

Marker marker(const ros2out::Header& h, const std::string& ns, std::int32_t id, std::int32_t type,
              const Color& colour, double size) {
  Marker m;
  m.header = h;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.color = colour;
  m.scale = {size, size, size};
  return m;
}

/// A candidate's CoM path (paper eq. (15)) from where it starts (the push, or its touchdown)
/// to above its foothold, in plane coordinates.
std::vector<std::pair<double, double>> comPath(const capture::Candidate& c) {
  const capture::State& t = c.touchdown;
  std::vector<std::pair<double, double>> pts;
  for (int j = 0; j <= kPathSamples; ++j) {
    const double x = t.x + (c.x - t.x) * j / kPathSamples;
    pts.emplace_back(x, c.pathZ(x));
  }
  return pts;
}

/// The markers of one push on one plane: footholds, terrain, CoM, capture point, paths and
/// (with a swing) the fall. `id` numbers markers within each namespace across pushes.
struct PushMarkers {
  const ros2out::Header& header;
  std::vector<Marker>& out;
  std::map<std::string, std::int32_t> ids;

  std::int32_t next(const std::string& ns) { return ids[ns]++; }

  void footholds(const perception::PushPlane& plane, const std::vector<capture::Candidate>& cands) {
    Marker red = marker(header, "feasible", next("feasible"), Marker::kSphereList, kFeasible, 0.04);
    Marker blue =
        marker(header, "infeasible", next("infeasible"), Marker::kSphereList, kInfeasible, 0.03);
    for (const capture::Candidate& c : cands)
      (c.feasible() ? red : blue).points.push_back(world(plane, c.x, c.z));
    out.push_back(std::move(red));
    out.push_back(std::move(blue));
  }

  void terrain(const perception::PushPlane& plane, const capture::Terrain& t) {
    for (const capture::Polyline& line : t) {
      Marker m = marker(header, "terrain", next("terrain"), Marker::kLineStrip, kTerrain, 0.01);
      for (const capture::Point2& p : line) m.points.push_back(world(plane, p.x, p.z));
      out.push_back(std::move(m));
    }
  }

  void com(const perception::PushPlane& plane, double vx, double vz) {
    // The arrow spans one second of the push: its length reads in m/s.
    Marker m = marker(header, "com", next("com"), Marker::kArrow, kCom, 0.0);
    m.scale = {0.02, 0.05, 0.08};  // shaft diameter, head diameter, head length
    const perception::Vec3& p = plane.com();
    m.points = {{p.x, p.y, p.z}, {p.x + vx * plane.dx(), p.y + vx * plane.dy(), p.z + vz}};
    out.push_back(std::move(m));
  }

  void straightPath(const perception::PushPlane& plane,
                    const std::optional<capture::TerrainCapture>& sp) {
    if (!sp) return;
    Marker m = marker(header, "straight_path_capture_point", next("straight_path_capture_point"),
                      Marker::kSphere, kStraight, 0.05);
    m.position = world(plane, sp->point.x, sp->point.z);
    out.push_back(std::move(m));
  }

  void paths(const perception::PushPlane& plane, const std::vector<capture::Candidate>& cands,
             const capture::StepChoice& choice) {
    Marker m = marker(header, "com_paths", next("com_paths"), Marker::kLineList, kPath, 0.004);
    for (const capture::Candidate& c : cands) {
      if (!c.feasible()) continue;
      const auto pts = comPath(c);
      for (std::size_t k = 1; k < pts.size(); ++k) {
        m.points.push_back(world(plane, pts[k - 1].first, pts[k - 1].second));
        m.points.push_back(world(plane, pts[k].first, pts[k].second));
      }
    }
    out.push_back(std::move(m));
    if (!choice.chosen) return;
    const capture::Candidate& c = cands[*choice.chosen];
    Marker foot =
        marker(header, "chosen_step", next("chosen_step"), Marker::kSphere, kChosen, 0.07);
    foot.position = world(plane, c.x, c.z);
    out.push_back(std::move(foot));
    Marker path =
        marker(header, "chosen_step", next("chosen_step"), Marker::kLineStrip, kChosen, 0.012);
    for (const auto& [s, z] : comPath(c)) path.points.push_back(world(plane, s, z));
    out.push_back(std::move(path));
  }

  void swing(const perception::PushPlane& plane, const CaptureProblem& problem,
             const std::vector<capture::Candidate>& cands, const capture::StepChoice& choice,
             const std::optional<SwingReport>& w) {
    if (!w) return;
    const capture::Candidate* chosen = choice.chosen ? &cands[*choice.chosen] : nullptr;
    const double T =
        chosen ? chosen->swing_time
               : (w->touchdown && problem.options.swing.time ? *problem.options.swing.time : 0.0);
    Marker foot = marker(header, "swing", next("swing"), Marker::kSphere, kSwing, 0.05);
    foot.position = world(plane, w->stance.x, w->stance.z);
    out.push_back(std::move(foot));
    if (!(T > 0.0)) return;
    const capture::Fall fall(problem.state, w->stance, problem.options.swing.model,
                             problem.options.gravity, T);
    Marker arc = marker(header, "swing", next("swing"), Marker::kLineStrip, kSwing, 0.01);
    for (int j = 0; j <= kPathSamples; ++j) {
      const capture::State q = fall.at(T * j / kPathSamples);
      arc.points.push_back(world(plane, q.x, q.z));
    }
    out.push_back(std::move(arc));
  }
};

/// The corridor's points, float32.
std::vector<std::array<float, 3>> cloudPoints(const perception::PointCloud& cloud) {
  std::vector<std::array<float, 3>> pts(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const perception::Point3f p = cloud.at(i);
    pts[i] = {p.x, p.y, p.z};
  }
  return pts;
}

/// The highest point per cell of a grid over the points' footprint (NaN: no point).
ros2out::GridMap elevationOf(const ros2out::Header& h, const std::vector<std::array<float, 3>>& pts,
                             double res) {
  ros2out::GridMap g;
  g.header = h;
  g.resolution = res;
  if (pts.empty()) return g;
  double x0 = pts[0][0], x1 = x0, y0 = pts[0][1], y1 = y0;
  for (const auto& p : pts) {
    x0 = std::min<double>(x0, p[0]);
    x1 = std::max<double>(x1, p[0]);
    y0 = std::min<double>(y0, p[1]);
    y1 = std::max<double>(y1, p[1]);
  }
  // Cells from the lower corner, the corner on a multiple of the resolution.
  x0 = std::floor(x0 / res) * res;
  y0 = std::floor(y0 / res) * res;
  g.size_x = static_cast<std::uint32_t>(std::floor((x1 - x0) / res)) + 1;
  g.size_y = static_cast<std::uint32_t>(std::floor((y1 - y0) / res)) + 1;
  g.center = {x0 + 0.5 * res * g.size_x, y0 + 0.5 * res * g.size_y, 0.0};
  g.layers = {"elevation"};
  std::vector<float> e(static_cast<std::size_t>(g.size_x) * g.size_y,
                       std::numeric_limits<float>::quiet_NaN());
  for (const auto& p : pts) {
    const auto col = std::min<std::uint32_t>(
        g.size_x - 1, static_cast<std::uint32_t>(std::floor((p[0] - x0) / res)));
    const auto row = std::min<std::uint32_t>(
        g.size_y - 1, static_cast<std::uint32_t>(std::floor((p[1] - y0) / res)));
    // grid_map's index: i from the +x edge, j from the +y edge, column-major.
    float& v = e[static_cast<std::size_t>(g.size_y - 1 - row) * g.size_x + (g.size_x - 1 - col)];
    if (!(v >= p[2])) v = p[2];
  }
  g.data = {std::move(e)};
  return g;
}

}  // namespace

struct McapOutput::Impl {
  std::string path;
  perception::mcap::Writer writer{"ros2", std::string("footholds ") + FOOTHOLDS_VERSION};
  std::map<std::string, std::uint16_t> channels;  ///< by topic
  /// The /tf_static transforms already written (parent -> child).
  std::map<std::pair<std::string, std::string>, bool> tf_written;

  std::uint16_t channel(const std::string& topic, const std::string& type) {
    const auto it = channels.find(topic);
    if (it != channels.end()) return it->second;
    const std::uint16_t s = writer.addSchema(type, "ros2msg", ros2out::definition(type));
    const std::uint16_t c = writer.addChannel(s, topic, "cdr");
    channels[topic] = c;
    return c;
  }
  void put(const std::string& topic, const std::string& type, std::uint64_t t,
           const std::vector<std::uint8_t>& bytes) {
    writer.addMessage(channel(topic, type), t, t, bytes);
  }

  /// The frame the results are in, and a /tf_static transform when that frame must be tied to
  /// the recording's: the fixed frame (--fixed-frame), else the cloud's own frame when no frame
  /// option moved it, else "world" (tied to the cloud's frame by the frame option's transform,
  /// for a recording's message).
  std::string frameOf(const perception::PerceptionResult& p, const std::string& fixed,
                      std::uint64_t t) {
    if (!fixed.empty()) return fixed;
    if (p.frame.source == "none" && !p.frame_id.empty()) return p.frame_id;
    const std::string w = "world";
    if (!p.frame_id.empty() && !tf_written[{w, p.frame_id}]) {
      ros2out::TransformStamped tf;
      tf.header = {ros2out::Time::fromNs(t), w};
      tf.child_frame_id = p.frame_id;
      tf.translation = p.frame.translation;
      tf.rotation = quaternionOf(p.frame.rotation);
      put("/tf_static", "tf2_msgs/msg/TFMessage", t, ros2out::tfMessage({tf}));
      tf_written[{w, p.frame_id}] = true;
    }
    return w;
  }

  void points(const ros2out::Header& h, const std::optional<perception::PointCloud>& cloud,
              std::uint64_t t, double res, bool with_grid) {
    if (!cloud) return;
    const std::vector<std::array<float, 3>> pts = cloudPoints(*cloud);
    put(kPointsTopic, "sensor_msgs/msg/PointCloud2", t, ros2out::pointCloud2(h, pts));
    if (with_grid && !pts.empty())
      put(kMapTopic, "grid_map_msgs/msg/GridMap", t, ros2out::gridMap(elevationOf(h, pts, res)));
  }
};

McapOutput::McapOutput(std::string path) : impl_(std::make_unique<Impl>()) {
  if (path.empty()) throw Error(ErrorKind::kUsage, "--mcap needs a file name");
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_directory(p, ec))
    throw Error(ErrorKind::kUsage, "--mcap '" + path + "' is a folder, not a file name");
  for (fs::path d = p.parent_path(); !d.empty() && d != d.root_path(); d = d.parent_path())
    if (fs::exists(d, ec) && !fs::is_directory(d, ec))
      throw Error(ErrorKind::kUsage,
                  "--mcap '" + path + "': '" + d.string() + "' is a file, not a folder");
  impl_->path = std::move(path);
}
McapOutput::McapOutput() : impl_(std::make_unique<Impl>()) {}
McapOutput::McapOutput(McapOutput&&) noexcept = default;
McapOutput& McapOutput::operator=(McapOutput&&) noexcept = default;
McapOutput::~McapOutput() = default;

std::uint64_t McapOutput::messages() const { return impl_->writer.messageCount(); }
const std::string& McapOutput::path() const { return impl_->path; }

void McapOutput::addRun(const RunRequest& req, const RunResult& r) {
  const perception::PerceptionResult& p = r.perception;
  const std::uint64_t t =
      p.stamp_ns && *p.stamp_ns > 0 ? static_cast<std::uint64_t>(*p.stamp_ns) : 0;
  const std::string fixed = req.recording ? req.recording->fixed_frame : "";
  const ros2out::Header h{ros2out::Time::fromNs(t), impl_->frameOf(p, fixed, t)};
  std::vector<Marker> markers;
  // The previous message's markers go (a viewer scrubbing through a walk shows one run).
  Marker clear = marker(h, "", 0, Marker::kSphere, kTerrain, 1.0);
  clear.action = Marker::kDeleteAll;
  markers.push_back(clear);
  PushMarkers pm{h, markers, {}};
  pm.footholds(r.plane, r.capture.candidates);
  pm.terrain(r.plane, r.problem.terrain);
  pm.com(r.plane, r.problem.state.vx, r.problem.state.vz);
  pm.straightPath(r.plane, r.capture.straight_path);
  pm.paths(r.plane, r.capture.candidates, r.capture.choice);
  pm.swing(r.plane, r.problem, r.capture.candidates, r.capture.choice, r.capture.swing);
  impl_->put(kMarkersTopic, "visualization_msgs/msg/MarkerArray", t, ros2out::markerArray(markers));
  impl_->points(h, p.filtered, t, req.config.atlas.raster_resolution, true);
}

void McapOutput::addAtlas(const AtlasRequest& req, const Atlas& a) {
  const perception::PerceptionResult& p = a.perception;
  const std::uint64_t t =
      p.stamp_ns && *p.stamp_ns > 0 ? static_cast<std::uint64_t>(*p.stamp_ns) : 0;
  const ros2out::Header h{ros2out::Time::fromNs(t), impl_->frameOf(p, "", t)};
  std::vector<Marker> markers;
  Marker clear = marker(h, "", 0, Marker::kSphere, kTerrain, 1.0);
  clear.action = Marker::kDeleteAll;
  markers.push_back(clear);
  PushMarkers pm{h, markers, {}};
  // Every push's footholds: marker id k of "feasible" and "infeasible" is push k (direction-
  // major, as atlas.json's pushes).
  for (const AtlasPush& push : a.pushes)
    pm.footholds(a.directions[static_cast<std::size_t>(push.direction)].plane, push.candidates);
  for (const AtlasDirection& d : a.directions) pm.terrain(d.plane, d.terrain);
  impl_->put(kMarkersTopic, "visualization_msgs/msg/MarkerArray", t, ros2out::markerArray(markers));
  impl_->points(h, p.filtered, t, req.config.atlas.raster_resolution, false);
  // The raster's layers as a grid_map: its cell (col, row) (row 0 at the lowest y) is grid_map's
  // (width - 1 - col, height - 1 - row).
  const AtlasRaster& r = a.raster;
  ros2out::GridMap g;
  g.header = h;
  g.resolution = r.resolution;
  g.size_x = static_cast<std::uint32_t>(r.width);
  g.size_y = static_cast<std::uint32_t>(r.height);
  g.center = {r.origin_x + 0.5 * r.resolution * r.width, r.origin_y + 0.5 * r.resolution * r.height,
              0.0};
  g.layers = {"min_speed", "max_speed", "directions", "elevation"};
  const bool steps = !r.steps.empty();  // capture.max_steps > 1
  if (steps) g.layers.push_back("steps");
  g.data.assign(g.layers.size(), std::vector<float>(static_cast<std::size_t>(r.width) * r.height));
  for (int row = 0; row < r.height; ++row) {
    for (int col = 0; col < r.width; ++col) {
      const std::size_t from = r.index(col, row);
      const std::size_t to = static_cast<std::size_t>(r.height - 1 - row) * r.width +
                             static_cast<std::size_t>(r.width - 1 - col);
      const bool any = r.directions[from] > 0;
      g.data[0][to] = r.min_speed[from];
      g.data[1][to] = r.max_speed[from];
      g.data[2][to] =
          any ? static_cast<float>(r.directions[from]) : std::numeric_limits<float>::quiet_NaN();
      g.data[3][to] = r.elevation[from];
      if (steps)
        g.data[4][to] = r.steps[from] > 0 ? static_cast<float>(r.steps[from])
                                          : std::numeric_limits<float>::quiet_NaN();
    }
  }
  impl_->put(kMapTopic, "grid_map_msgs/msg/GridMap", t, ros2out::gridMap(g));
}

void McapOutput::write() {
  const fs::path dir = fs::path(impl_->path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::create_directories(dir, ec) && ec)
    throw Error(ErrorKind::kInput, "cannot write '" + impl_->path + "': cannot make its folder (" +
                                       ec.message() + ")");
  writeFileAtomically(impl_->path, bytes());
}

std::string McapOutput::bytes() { return impl_->writer.finish(); }

}  // namespace footholds::pipeline
