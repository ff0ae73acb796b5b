#include "pipeline/config.h"

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <functional>
#include <map>

#include "common/error.h"
#include "pipeline/files.h"

namespace footholds::pipeline {
namespace {

using capture::Range;

/// Reads one YAML mapping, checking every key against the known ones.
class Section {
 public:
  Section(const YAML::Node& node, std::string name, std::string source)
      : node_(node), name_(std::move(name)), source_(std::move(source)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(name_, "must be a mapping");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw Error(ErrorKind::kUsage, source_ + ": " + key + " " + what);
  }

  void number(const char* key, double& out) {
    if (const YAML::Node v = take(key); given(v)) {
      if (!v.IsScalar()) fail(full(key), "must be a number");
      try {
        out = v.as<double>();
      } catch (const YAML::Exception&) {
        fail(full(key), "must be a number (got '" + v.Scalar() + "')");
      }
      if (!std::isfinite(out)) fail(full(key), "must be finite");
    }
  }
  void integer(const char* key, int& out) {
    double d = out;
    number(key, d);
    if (d != std::floor(d) || std::fabs(d) > 1e9) fail(full(key), "must be a whole number");
    out = static_cast<int>(d);
  }
  void boolean(const char* key, bool& out) {
    if (const YAML::Node v = take(key); given(v)) {
      try {
        out = v.as<bool>();
      } catch (const YAML::Exception&) {
        fail(full(key), "must be true or false");
      }
    }
  }
  void text(const char* key, std::string& out) {
    if (const YAML::Node v = take(key); given(v)) {
      if (!v.IsScalar()) fail(full(key), "must be a string");
      out = v.Scalar();
    }
  }
  /// A limit: [min, max] (either end null = unbounded), a number, or null = not checked.
  void range(const char* key, std::optional<Range>& out) {
    if (!has(key)) return;
    const YAML::Node v = take(key);
    if (v.IsNull()) {
      out.reset();
      return;
    }
    if (!v.IsSequence() || v.size() != 2) fail(full(key), "must be [min, max] or null");
    Range r;
    r.lo = end(v[0], full(key) + "[0]", -capture::kInf);
    r.hi = end(v[1], full(key) + "[1]", capture::kInf);
    out = r;
  }
  void scalarLimit(const char* key, std::optional<double>& out) {
    if (!has(key)) return;
    const YAML::Node v = take(key);
    if (v.IsNull()) {
      out.reset();
      return;
    }
    double d = 0.0;
    try {
      d = v.as<double>();
    } catch (const YAML::Exception&) {
      fail(full(key), "must be a number or null");
    }
    out = d;
  }
  /// A list of exactly N numbers, or null = not given.
  template <std::size_t N>
  void numbers(const char* key, std::size_t n, std::optional<std::array<double, N>>& out) {
    if (!has(key)) return;
    const YAML::Node v = take(key);
    if (v.IsNull()) {
      out.reset();
      return;
    }
    if (!v.IsSequence() || v.size() != n)
      fail(full(key), "must be a list of " + std::to_string(n) + " numbers or null");
    std::array<double, N> a{};
    for (std::size_t i = 0; i < n; ++i) {
      try {
        a[i] = v[i].as<double>();
      } catch (const YAML::Exception&) {
        fail(full(key), "must be a list of " + std::to_string(n) + " numbers");
      }
      if (!std::isfinite(a[i])) fail(full(key), "must be finite");
    }
    out = a;
  }
  Section sub(const char* key) { return Section(take(key), full(key), source_); }
  /// A key that is present with a value (null means: keep the default).
  static bool given(const YAML::Node& v) { return v.IsDefined() && !v.IsNull(); }
  /// Call last: any key not read is unknown.
  void done() const {
    if (!node_ || !node_.IsMap()) return;
    std::set<std::string> seen;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar())
        fail(name_.empty() ? "the configuration" : name_, "has a key that is not a name");
      const std::string k = kv.first.Scalar();
      if (!read_.count(k)) fail(full(k), "is not a known key");
      // yaml-cpp keeps both of a repeated key and reads the first: say so instead.
      if (!seen.insert(k).second) fail(full(k), "is given twice");
    }
  }

 private:
  std::string full(const std::string& key) const { return name_.empty() ? key : name_ + "." + key; }
  // Const lookups: yaml-cpp's non-const operator[] may insert the key.
  bool has(const char* key) const {
    const YAML::Node& n = node_;
    return n && n.IsMap() && n[key];
  }
  YAML::Node take(const char* key) {
    read_[key] = true;
    const YAML::Node& n = node_;
    if (!n || !n.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    return n[key];
  }
  double end(const YAML::Node& v, const std::string& key, double open) const {
    if (v.IsNull()) return open;
    try {
      return v.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "must be a number or null");
    }
  }

  YAML::Node node_;
  std::string name_, source_;
  std::map<std::string, bool> read_;
};

}  // namespace

capture::CaptureOptions Config::defaultCaptureOptions() {
  capture::CaptureOptions c;
  c.limits = capture::defaultRobotLimits();
  return c;
}

void Config::validate() const {
  perception.validate();
  FOOTHOLDS_REQUIRE(
      std::isfinite(terrain_tolerance) && terrain_tolerance > 0.0 && terrain_tolerance <= 1.0,
      "terrain.tolerance must be in (0, 1]");
  capture.swing.validate("swing.");  // its own section, not capture's
  try {
    capture.validate();
  } catch (const Error& e) {
    throw Error(e.kind(), std::string("capture.") + e.what());
  }
  FOOTHOLDS_REQUIRE(
      report.width >= 64 && report.width <= 16384 && report.height >= 64 && report.height <= 16384,
      "report.width and report.height must be in [64, 16384]");
  FOOTHOLDS_REQUIRE(recording.fixed_frame.empty() == recording.base_frame.empty(),
                    "recording.fixed_frame and recording.base_frame go together");
  FOOTHOLDS_REQUIRE(std::isfinite(recording.push_speed), "recording.push_speed must be finite");
  FOOTHOLDS_REQUIRE(recording.fuse >= 1 && recording.fuse <= 1000,
                    "recording.fuse must be in [1, 1000]");
  FOOTHOLDS_REQUIRE(std::isfinite(atlas.raster_resolution) && atlas.raster_resolution >= 0.001 &&
                        atlas.raster_resolution <= 1.0,
                    "atlas.raster_resolution must be in [0.001, 1] m");
}

Config parseConfigNodes(const std::string& text, const std::string& source);

Config parseConfig(const std::string& text, const std::string& source) {
  try {
    return parseConfigNodes(text, source);
  } catch (const YAML::Exception& e) {  // any other surprise from the YAML library
    throw Error(ErrorKind::kInput, source + ": malformed YAML: " + e.what());
  }
}

Config parseConfigNodes(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorKind::kInput, source + ": malformed YAML: " + e.what());
  }
  if (root && !root.IsNull() && !root.IsMap())
    throw Error(ErrorKind::kInput, source + ": the configuration must be a YAML mapping");
  Config c;
  Section top(root, "", source);
  {
    Section s = top.sub("frame");
    perception::FrameOptions& fr = c.perception.frame;
    s.numbers("pose", 7, fr.pose);
    s.numbers("up", 3, fr.up);
    s.boolean("level", fr.level);
    s.done();
  }
  {
    Section s = top.sub("perception");
    perception::FilterOptions& f = c.perception.filter;
    s.number("crop_radius", f.crop_radius);
    s.number("crop_behind", f.crop_behind);
    s.number("crop_margin", f.crop_margin);
    s.number("crop_depth", f.crop_depth);
    s.boolean("crop", f.crop);
    s.number("voxel_size", f.voxel_size);
    s.integer("outlier_neighbors", f.outlier_neighbors);
    s.number("outlier_stddev", f.outlier_stddev);
    s.boolean("drop_zero_points", f.drop_zero_points);
    s.boolean("flying_pixels", f.flying_pixels);
    s.number("veil_angle", f.veil_angle);
    s.integer("min_support", f.min_support);
    s.integer("min_points_per_voxel", f.min_points_per_voxel);
    s.boolean("surfaces", f.surfaces.enabled);
    s.number("surface_column", f.surfaces.column);
    s.number("surface_band", f.surfaces.band);
    s.integer("surface_min_points", f.surfaces.min_points);
    s.number("surface_core_ratio", f.surfaces.core_ratio);
    s.number("surface_layer_ratio", f.surfaces.layer_ratio);
    s.number("surface_sparse_ratio", f.surfaces.sparse_ratio);
    s.number("surface_ghost_ratio", f.surfaces.ghost_ratio);
    s.number("surface_grazing_angle", f.surfaces.grazing_angle);
    s.number("surface_max_top_tilt", f.surfaces.max_top_tilt);
    s.number("surface_max_unseen_share", f.surfaces.max_unseen_share);
    s.done();
  }
  {
    Section s = top.sub("octomap");
    perception::OctomapOptions& o = c.perception.octomap;
    s.number("resolution", o.resolution);
    s.number("max_range", o.max_range);
    s.boolean("ray_casting", o.ray_casting);
    s.number("prob_hit", o.prob_hit);
    s.number("prob_miss", o.prob_miss);
    s.number("clamping_min", o.clamping_min);
    s.number("clamping_max", o.clamping_max);
    s.done();
  }
  {
    Section s = top.sub("slice");
    perception::SliceOptions& o = c.perception.slice;
    s.number("half_width", o.half_width);
    s.number("step", o.step);
    s.number("max_gap", o.max_gap);
    s.boolean("edges", o.edges);
    s.number("edge_min_height", o.edge_min_height);
    s.number("max_half_width", o.max_half_width);
    s.integer("min_points", o.min_points);
    s.number("bridge_height", o.bridge_height);
    s.number("bridge_max_length", o.bridge_max_length);
    s.done();
  }
  {
    Section s = top.sub("terrain");
    s.number("tolerance", c.terrain_tolerance);
    s.done();
  }
  {
    Section s = top.sub("capture");
    capture::CaptureOptions& o = c.capture;
    std::string method = capture::methodName(o.method);
    s.text("method", method);
    try {
      o.method = capture::parseMethod(method);
    } catch (const Error& e) {
      throw Error(ErrorKind::kUsage, source + ": capture.method: " + e.what());
    }
    s.number("resolution", o.resolution);
    s.number("gravity", o.gravity);
    s.integer("max_steps", o.max_steps);
    {
      Section l = s.sub("limits");
      l.range("com_height", o.limits.com_height);
      l.range("leg_length", o.limits.leg_length);
      l.range("leg_force_g", o.limits.leg_force_g);
      l.scalarLimit("friction", o.limits.friction);
      l.scalarLimit("max_slope", o.limits.max_slope);
      l.scalarLimit("edge_margin", o.limits.edge_margin);
      l.scalarLimit("clearance", o.limits.clearance);
      l.done();
    }
    {
      Section sh = s.sub("shooting");
      capture::ShootingOptions& so = o.shooting;
      sh.number("dt", so.dt);
      sh.number("position_tolerance", so.position_tolerance);
      sh.number("velocity_tolerance", so.velocity_tolerance);
      sh.number("horizon", so.horizon);
      sh.integer("max_iterations", so.max_iterations);
      std::optional<Range> search = so.com_height_search;
      sh.range("com_height_search", search);
      if (search) so.com_height_search = *search;
      sh.done();
    }
    s.done();
  }
  {
    // The swing (capture/swing.h): on when a time or a speed law is given.
    Section s = top.sub("swing");
    capture::SwingOptions& w = c.capture.swing;
    std::string model = capture::swingModelName(w.model);
    s.text("model", model);
    try {
      w.model = capture::parseSwingModel(model);
    } catch (const Error& e) {
      throw Error(ErrorKind::kUsage, source + ": swing.model: " + e.what());
    }
    s.scalarLimit("time", w.time);
    s.number("min_time", w.min_time);
    s.scalarLimit("max_speed", w.max_speed);
    s.number("height", w.height);
    s.number("clearance", w.clearance);
    s.scalarLimit("max_step", w.max_step);
    s.done();
    w.enabled = w.time.has_value() || w.max_speed.has_value();
  }
  {
    Section s = top.sub("report");
    s.integer("width", c.report.width);
    s.boolean("images", c.report.images);
    s.integer("height", c.report.height);
    s.done();
  }
  {
    Section s = top.sub("atlas");
    s.number("raster_resolution", c.atlas.raster_resolution);
    s.done();
  }
  {
    Section s = top.sub("recording");
    s.text("fixed_frame", c.recording.fixed_frame);
    s.text("base_frame", c.recording.base_frame);
    s.numbers("com_offset", 3, c.recording.com_offset);
    s.text("odom_topic", c.recording.odom_topic);
    s.number("push_speed", c.recording.push_speed);
    s.integer("fuse", c.recording.fuse);
    s.done();
  }
  top.done();
  try {
    c.validate();
  } catch (const Error& e) {
    throw Error(e.kind(), source + ": " + e.what());
  }
  return c;
}

Config loadConfig(const std::string& path) { return parseConfig(readFile(path), path); }

std::string defaultConfigYaml() {
  return R"(# footholds configuration: every key is optional; these are the defaults.
# Lengths in metres, angles in degrees.

frame:                   # the cloud's frame (at most one of pose, up, level; null = not given)
  pose: null             # [x, y, z, qx, qy, qz, qw]: the cloud's frame in the z-up world
                         # (world = R p + t); the sensor is at (x, y, z) unless --sensor-origin
  up: null               # [x, y, z]: the up direction in the cloud's frame (e.g. from an IMU);
                         # the world is the cloud's frame rotated to make it +z
  level: false           # level the cloud by its dominant plane (sample consensus)
                         # with none of these, a PCD VIEWPOINT other than the identity is the pose

perception:              # filtering of the recorded cloud (PCL)
  crop: true             # crop to the region that matters (false: use the whole cloud)
  crop_radius: 4.0       # keep points up to this far ahead of the CoM along the push
  crop_behind: 0.5       # ... and this far behind it
  crop_margin: 0.05      # the corridor reaches this far beyond the sliced region
  crop_depth: 3.0        # keep points down to this far below the CoM (and none above it)
  voxel_size: 0.02       # voxel-grid leaf; 0 turns the voxel grid off
  outlier_neighbors: 20  # statistical outlier removal: neighbours (mean K); 0 turns it off
  outlier_stddev: 2.0    # ... and the standard-deviation multiplier
  drop_zero_points: true # returns at exactly (0, 0, 0) of the cloud's frame are invalid markers
  flying_pixels: true    # organized clouds (HEIGHT > 1): drop mixed pixels at depth edges,
                         # low-signal haze and isolated returns, from the image neighbours
  veil_angle: 6.0        # ... a neighbour this close (deg) to the line of sight is a depth jump
  min_support: 2         # ... a pixel needs this many of its 4 neighbours on its own surface
  min_points_per_voxel: 1  # voxel-grid leaves with fewer points are dropped (sparse haze)
  surfaces: true         # keep only layers a sensor could see as surfaces, column by column:
                         # drop haze and ghost returns over a surface, and tops seen from below
  surface_column: 0.04   # ... a column's horizontal cell
  surface_band: 0.01     # ... a surface's points lie within this of each other in height
  surface_min_points: 3  # ... points a band needs to be a surface
  surface_core_ratio: 0.2   # ... and this fraction of the column's densest band
  surface_layer_ratio: 0.15 # ... without a sensor origin: a layer with fewer points than this
                            # fraction of a surface beneath it (and sparser per area) is not solid
  surface_sparse_ratio: 0.3 # ... with one: a layer over a surface returning less than this
                            # fraction of what a real surface would at its range and incidence
  surface_ghost_ratio: 2.5  # ... with a sensor origin: a layer over a surface returning more
                            # than this many times what a real surface could at its range and
                            # incidence is a ghost
  surface_grazing_angle: 85.0  # ... and one seen at an incidence beyond this (deg) over a
                               # surface seen at a clearly steeper one is low-signal haze
  surface_max_top_tilt: 50.0  # ... a layer tilted more than this (deg) is a wall, not a top
  surface_max_unseen_share: 0.05  # ... solid tops facing away from the sensor holding more
                                  # than this share of the points: no single scan from it
                                  # (a fused map), the rules needing the origin are off

octomap:                 # fusion into an OctoMap
  resolution: 0.02       # voxel edge
  max_range: 6.0         # rays longer than this are truncated; 0 or less: unlimited
  ray_casting: true      # carve free space from --sensor-origin (occupied-only without one)
  prob_hit: 0.7          # sensor model: occupancy probability of a hit
  prob_miss: 0.4         # ... and of a ray passing through
  clamping_min: 0.1192   # log-odds clamping thresholds (as probabilities)
  clamping_max: 0.971

slice:                   # the height profile along the push plane
  half_width: 0.05       # strip half-width across the plane
  step: 0.02             # sample spacing along the plane
  max_gap: 0.06          # longer stretches with nothing occupied split the profile
  edges: true            # place steps and surface ends from the points (below the bin size)
  edge_min_height: 0.04  # a height change at least this large is a step (a vertical riser)
  max_half_width: 0.25   # sparse clouds: the strip is widened (doubled) up to this half-width
  min_points: 200        # ... while it holds fewer points than this
  bridge_height: 0.03    # a gap the sensor's rays cross at most this high over the line joining
                         # its sides (none under it) is inferred ground; 0: off
  bridge_max_length: 2.0 # no gap longer than this is bridged

terrain:                 # polygonal terrain from the profile (CGAL)
  tolerance: 0.01        # maximum deviation of every sample from its polyline

capture:                 # the capture-point solver
  method: exact          # exact (closed form) or shooting (the paper's Algorithms 1-3)
  resolution: 0.01       # candidate grid spacing along the push
  gravity: 9.81          # m/s^2
  max_steps: 1           # capture in up to this many steps, 1-3 (--max-steps); > 1 needs a swing
  limits:                # the default robot profile: a human-sized biped. null = unchecked
    com_height: [0.6, 1.1]   # CoM height above the foothold at rest (paper eq. (12))
    leg_length: [0.3, 1.3]   # CoM-foothold distance at touchdown and at rest
    leg_force_g: [0.0, 3.0]  # leg force along the motion, in units of body weight
    friction: 0.8            # friction coefficient of the foothold
    max_slope: 30.0          # steepest foothold segment, degrees
    edge_margin: 0.03        # least distance from the foothold to its segment's ends
    clearance: 0.3           # least height of the CoM path above the terrain
  shooting:              # used by method: shooting
    dt: 0.001                # RK4 step, s
    position_tolerance: 0.001
    velocity_tolerance: 0.001
    horizon: 5.0             # s
    max_iterations: 60
    com_height_search: [0.01, 10.0]  # searched when no com_height limit is set

swing:                   # the swing: each foothold from the CoM's state when the foot lands
  model: pendulum        # the fall about the stance foot: pendulum (rigid leg) or lip
  time: null             # a fixed swing time, s (--swing-time); null: no swing unless max_speed
  min_time: 0.0          # or the law T = min_time + |xb - start| / max_speed (--swing-min-time)
  max_speed: null        # the swing foot's speed for the law, m/s (--swing-max-speed)
  height: 0.1            # the swing foot's apex over the higher end of its way, m
  clearance: 0.02        # its least height over the terrain at mid-swing, m
  max_step: null         # the longest step, from a swing's start to its foothold, m (--swing-max-step)

report:                  # report.png, the side view
  width: 1280
  height: 720
  images: true           # false: no report.png / topdown.png, footholds.json only (--no-images)

atlas:                   # footholds atlas (every push direction and speed)
  raster_resolution: 0.02  # cell edge of the raster layers, m (--raster-resolution)

recording:               # the robot's state from a recording (ROS 1 bag, ROS 2 recording)
  fixed_frame: ""        # the run's world frame, e.g. odom; empty: --com and --vel (--fixed-frame)
  base_frame: ""         # the robot's base frame, e.g. base_link (--base-frame)
  # com_offset: [0, 0, 0]  # the CoM in the base frame, m (--com-offset)
  odom_topic: ""         # nav_msgs/Odometry topic for the velocity; empty: TF differenced (--odom-topic)
  push_speed: 0.0        # push added along the base's heading, m/s (--push-speed)
  fuse: 1                # each message's map fuses the last K clouds of its topic (--fuse)
)";
}

}  // namespace footholds::pipeline
