#include "tools/cli.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "perception/perception.h"
#include "pipeline/batch.h"
#include "pipeline/capture_io.h"
#include "pipeline/config.h"
#include "pipeline/files.h"
#include "pipeline/profile_io.h"
#include "pipeline/run.h"
#include "pipeline/terrain_io.h"
#include "terrain2d/simplify.h"

namespace footholds::tools {
namespace {

/// One line: newlines in library messages would break the "one error line" contract.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

/// Parses "A,B,..." into exactly n finite numbers. @throws Error (usage) naming the flag.
std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& flag,
                                 const std::string& form) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(d)) {
      throw Error(ErrorKind::kUsage, flag + " expects " + form + " (got '" + text + "')");
    }
    v.push_back(d);
  }
  if (v.size() != n || (!text.empty() && text.back() == ',')) {
    throw Error(ErrorKind::kUsage, flag + " expects " + form + " (got '" + text + "')");
  }
  return v;
}

perception::Vec3 parseVec3(const std::string& text, const std::string& flag) {
  const std::vector<double> v = parseNumbers(text, 3, flag, "X,Y,Z");
  return {v[0], v[1], v[2]};
}

std::string fmtMs(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f ms", ms);
  return buf;
}

/// Flags shared by the commands that read a recorded cloud.
struct CloudArgs {
  std::string cloud, com, vel, sensor_origin, direction, config, out, save_octomap, topic;
  std::string pose, up;
  bool level = false;
  bool no_images = false;  // run: --no-images
  std::optional<double> time;
  std::optional<std::size_t> message;  // set per message of a bag
  bool quiet = false;

  void add(CLI::App* app) {
    app->add_option("cloud", cloud,
                    "Recorded cloud (.pcd, .ply), OctoMap (.bt, .ot) or ROS 1 bag (.bag, with "
                    "--topic)")
        ->required();
    app->add_option("--com", com, "CoM position in the world frame [m]")
        ->type_name("X,Y,Z")
        ->required();
    app->add_option("--vel", vel, "CoM velocity [m/s]")->type_name("VX,VY,VZ")->required();
    app->add_option("--sensor-origin", sensor_origin,
                    "Sensor position: enables ray casting (free space)")
        ->type_name("X,Y,Z");
    app->add_option("--direction", direction, "Push direction (default: the horizontal velocity)")
        ->type_name("DX,DY");
    app->add_option("--pose", pose,
                    "The pose of the cloud's frame in the z-up world (world = R p + t); the "
                    "sensor is at X,Y,Z unless --sensor-origin")
        ->type_name("X,Y,Z,QX,QY,QZ,QW");
    app->add_option("--up", up,
                    "The up direction in the cloud's frame (e.g. from an IMU); the world is the "
                    "cloud's frame rotated to make it +z")
        ->type_name("X,Y,Z");
    app->add_flag("--level", level,
                  "Level the cloud by its dominant plane (sample consensus), as --up does");
    app->add_option("--config", config, "Configuration YAML (footholds config --defaults)");
    app->add_option("--save-octomap", save_octomap,
                    "Also save the fused map: .ot (full OctoMap format) or .bt (binary)");
    app->add_option("--topic", topic, "A ROS bag's sensor_msgs/PointCloud2 topic");
    app->add_option("--time", time,
                    "The bag message nearest to this time [s since the bag's start]");
    app->add_flag("--quiet,-q", quiet, "No summary line on stderr");
  }
  perception::PushPlane plane() const {
    std::optional<std::pair<double, double>> dir;
    if (!direction.empty()) {
      const std::vector<double> d = parseNumbers(direction, 2, "--direction", "DX,DY");
      dir = std::make_pair(d[0], d[1]);
    }
    return perception::PushPlane::make(parseVec3(com, "--com"), parseVec3(vel, "--vel"), dir);
  }
  std::optional<perception::Vec3> origin() const {
    if (sensor_origin.empty()) return std::nullopt;
    return parseVec3(sensor_origin, "--sensor-origin");
  }
  std::optional<perception::BagQuery> bag() const {
    if (topic.empty() && !time) return std::nullopt;
    const bool is_bag = cloud.size() > 4 && cloud.substr(cloud.size() - 4) == ".bag";
    if (!is_bag)
      throw Error(ErrorKind::kUsage, std::string(topic.empty() ? "--time" : "--topic") +
                                         " is for a ROS bag (.bag); '" + cloud + "' is not one");
    if (time && !std::isfinite(*time)) throw Error(ErrorKind::kUsage, "--time must be finite");
    return perception::BagQuery{topic, time, std::nullopt};
  }
  /// The configuration, with the frame flags in place of its `frame` section when given.
  pipeline::Config loadConfig() const {
    pipeline::Config c = config.empty() ? pipeline::Config{} : pipeline::loadConfig(config);
    if (!pose.empty() || !up.empty() || level) {
      perception::FrameOptions f;
      if (!pose.empty()) {
        const std::vector<double> v = parseNumbers(pose, 7, "--pose", "X,Y,Z,QX,QY,QZ,QW");
        f.pose = std::array<double, 7>{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
      }
      if (!up.empty()) {
        const std::vector<double> v = parseNumbers(up, 3, "--up", "X,Y,Z");
        f.up = std::array<double, 3>{v[0], v[1], v[2]};
      }
      f.level = level;
      try {
        f.validate();
      } catch (const Error& e) {
        std::string m = e.what();
        for (const auto& [key, flag] :
             {std::pair<std::string, std::string>{"frame.pose", "--pose"}, {"frame.up", "--up"}})
          if (m.rfind(key, 0) == 0) m = flag + m.substr(key.size());
        throw Error(ErrorKind::kUsage, m);
      }
      c.perception.frame = f;
    }
    if (no_images) c.report.images = false;
    return c;
  }
};

void printWarnings(const std::vector<std::string>& warnings, std::ostream& err) {
  for (const std::string& w : warnings) err << "footholds: warning: " << oneLine(w) << "\n";
}

int runSlice(const CloudArgs& args, std::ostream& err) {
  const perception::PushPlane plane = args.plane();
  const std::optional<perception::Vec3> origin = args.origin();
  const pipeline::Config config = args.loadConfig();
  const std::optional<perception::BagQuery> bag = args.bag();
  const perception::PerceptionResult r = perception::runPerception(
      args.cloud, plane, origin, config.perception, "", bag ? &*bag : nullptr);
  pipeline::writeFileAtomically(args.out, pipeline::profileJson(plane, r, args.cloud));
  if (!args.save_octomap.empty()) r.map->saveBinary(args.save_octomap);
  printWarnings(r.warnings, err);
  if (!args.quiet) {
    const double total =
        r.timings.load_ms + r.timings.filter_ms + r.timings.octomap_ms + r.timings.slice_ms;
    err << "footholds: slice: " << r.points << " points, " << (r.filtered ? r.filtered->size() : 0)
        << " used, ray casting " << (r.ray_casting ? "on" : "off") << ", " << r.profile.runs.size()
        << " run(s), " << r.profile.sampleCount() << " samples, " << fmtMs(total) << " -> "
        << args.out << "\n";
  }
  return 0;
}

int runRunOne(const CloudArgs& args, bool verbose, std::ostream& err);

/// A bag without --time: one run per message, into DIR/msg-NNNN.
int runRun(const CloudArgs& args, bool verbose, std::ostream& err) {
  const bool is_bag = args.cloud.size() > 4 && args.cloud.substr(args.cloud.size() - 4) == ".bag";
  if (!is_bag || args.time) return runRunOne(args, verbose, err);
  if (args.topic.empty())
    throw Error(ErrorKind::kUsage, "reading the ROS bag '" + args.cloud + "' needs --topic");
  args.plane();  // check the flags before the work
  const std::vector<perception::BagMessage> msgs =
      perception::listBagMessages(args.cloud, args.topic);
  for (const perception::BagMessage& m : msgs) {
    CloudArgs one = args;
    char sub[32];
    std::snprintf(sub, sizeof sub, "/msg-%04zu", m.index);
    one.out = args.out + sub;
    one.message = m.index;
    runRunOne(one, verbose, err);
  }
  return 0;
}

int runRunOne(const CloudArgs& args, bool verbose, std::ostream& err) {
  pipeline::RunRequest req;
  req.cloud = args.cloud;
  const perception::PushPlane plane = args.plane();  // validates --com, --vel, --direction
  req.com = plane.com();
  req.vel = plane.velocity();
  if (!args.direction.empty()) req.direction = std::make_pair(plane.dx(), plane.dy());
  req.sensor_origin = args.origin();
  req.bag = args.bag();
  if (req.bag && args.message) req.bag->message = args.message;
  req.config = args.loadConfig();
  const pipeline::RunResult r = pipeline::runPipeline(req);
  pipeline::writeRunOutputs(args.out, req, r);
  if (!args.save_octomap.empty()) r.perception.map->saveBinary(args.save_octomap);
  printWarnings(r.warnings, err);
  if (verbose && !args.quiet) {
    const perception::PerceptionResult& p = r.perception;
    const auto& c = p.counts;
    err << "footholds:   load     " << fmtMs(p.timings.load_ms) << ": " << p.format << ", "
        << p.points << " points\n";
    err << "footholds:   frame    " << fmtMs(p.timings.frame_ms) << ": " << p.frame.source << ", "
        << p.frame.zero_points << " invalid (0, 0, 0) returns, strip half-width " << p.half_width
        << " m with " << p.strip_points << " points\n";
    if (p.filtered)
      err << "footholds:   filter   " << fmtMs(p.timings.filter_ms) << ": finite " << c.finite
          << ", flying pixels " << c.flying_pixels << ", in the corridor " << c.cropped
          << ", voxel grid " << c.voxelized << ", outlier removal " << c.inliers << "\n";
    err << "footholds:   octomap  " << fmtMs(p.timings.octomap_ms) << ": "
        << (p.filtered ? (p.ray_casting ? "ray casting from the sensor origin"
                                        : "occupied only (no sensor origin)")
                       : "map loaded")
        << ", " << p.map_leaves << " leaves\n";
    err << "footholds:   slice    " << fmtMs(p.timings.slice_ms) << ": " << p.profile.runs.size()
        << " run(s), " << p.profile.sampleCount() << " samples\n";
    char dev[32];
    std::snprintf(dev, sizeof dev, "%.4f", r.simplify.max_deviation);
    err << "footholds:   simplify " << fmtMs(r.simplify_ms) << ": " << r.simplify.vertices
        << " vertices, max deviation " << dev << " m, " << r.simplify.steps << " measured step(s), "
        << r.simplify.risers_snapped << " riser(s) made vertical\n";
    err << "footholds:   capture  " << fmtMs(r.capture_ms) << ": "
        << capture::methodName(r.problem.options.method) << ", " << r.capture.candidates.size()
        << " candidates\n";
    err << "footholds:   report   " << fmtMs(r.report_ms) << "\n";
  }
  if (!args.quiet) {
    err << "footholds: run: " << r.perception.points << " points, "
        << (r.perception.filtered ? r.perception.filtered->size() : 0) << " used, terrain "
        << r.simplify.vertices << " vertices, " << r.capture.candidates.size() << " candidates, "
        << r.feasibleCount() << " feasible, " << fmtMs(r.totalMs()) << " -> " << args.out
        << (r.side.png.empty() ? "/footholds.json" : "/report.png") << "\n";
  }
  return 0;
}

struct BatchArgs {
  std::string manifest, out, shard;
  int jobs = 0;
  bool resume = false, quiet = false, no_images = false;
};

int runBatchCommand(const BatchArgs& args, std::ostream& err) {
  const std::vector<pipeline::ManifestRow> rows = pipeline::loadManifest(args.manifest);
  pipeline::BatchOptions opt;
  opt.out = args.out;
  opt.jobs = args.jobs;
  opt.resume = args.resume;
  opt.quiet = args.quiet;
  opt.no_images = args.no_images;
  opt.progress_bar = ::isatty(2) != 0;
  if (!args.shard.empty()) std::tie(opt.shard, opt.shards) = pipeline::parseShard(args.shard);
  const pipeline::BatchSummary s = pipeline::runBatch(rows, opt, err);
  if (!args.quiet) {
    char t[32];
    std::snprintf(t, sizeof t, "%.1f s", s.wall_ms / 1000.0);
    err << "footholds: batch: " << s.runs.size() << " runs: " << s.ok << " ok, " << s.resumed
        << " already complete, " << s.failed << " failed, " << t << " -> " << s.index_html << "\n";
  }
  return s.failed > 0 ? 4 : 0;
}

struct TerrainArgs {
  std::string profile, out, config;
  std::optional<double> tolerance;
  bool quiet = false;
};

int runTerrain(const TerrainArgs& args, std::ostream& err) {
  const pipeline::Config config =
      args.config.empty() ? pipeline::Config{} : pipeline::loadConfig(args.config);
  terrain2d::SimplifyOptions opt;
  opt.tolerance = args.tolerance.value_or(config.terrain_tolerance);
  if (!std::isfinite(opt.tolerance) || opt.tolerance <= 0.0 || opt.tolerance > 10.0)
    throw Error(ErrorKind::kUsage, "--tolerance must be in (0, 10] m");
  const terrain2d::HeightProfile profile =
      pipeline::parseProfileJson(pipeline::readFile(args.profile), args.profile);
  terrain2d::SimplifyStats st;
  capture::VertexUncertainty unc;
  const capture::Terrain terrain = terrain2d::simplifyProfile(profile, opt, &st, &unc);
  pipeline::writeFileAtomically(args.out, pipeline::terrainJson(terrain, opt.tolerance, st, unc));
  if (!args.quiet) {
    char dev[32];
    std::snprintf(dev, sizeof dev, "%.4f", st.max_deviation);
    err << "footholds: terrain: " << st.samples << " samples in " << st.runs << " run(s) -> "
        << st.vertices << " vertices in " << terrain.size() << " polyline(s), max deviation " << dev
        << " m (tolerance " << opt.tolerance << ") -> " << args.out << "\n";
  }
  return 0;
}

struct CaptureArgs {
  std::string problem;
  std::string method;
  std::optional<double> curvature;
  std::string target;
  std::string output;
  bool quiet = false;
};

int runCapture(const CaptureArgs& args, std::ostream& out, std::ostream& err) {
  pipeline::CaptureProblem problem = pipeline::loadCaptureProblem(args.problem);
  if (!args.method.empty()) problem.options.method = capture::parseMethod(args.method);
  pipeline::CaptureRequest request;
  if (args.curvature) {
    if (!std::isfinite(*args.curvature))
      throw Error(ErrorKind::kUsage, "--curvature must be a finite number");
    request.curvature = args.curvature;
  }
  if (!args.target.empty()) {
    const std::vector<double> t = parseNumbers(args.target, 2, "--target", "X,Z");
    request.target = capture::Point2{t[0], t[1]};
  }
  const pipeline::CaptureReport report = pipeline::solveCaptureProblem(problem, request);
  const std::string doc = pipeline::captureResultJson(problem, request, report);
  if (args.output.empty()) {
    out << doc;
  } else {
    pipeline::writeFileAtomically(args.output, doc);
  }
  if (!args.quiet) {
    int feasible = 0;
    for (const capture::Candidate& c : report.candidates) feasible += c.feasible() ? 1 : 0;
    err << "footholds: capture: " << capture::methodName(problem.options.method) << ", "
        << report.candidates.size() << " candidates, " << feasible << " feasible -> "
        << (args.output.empty() ? std::string("stdout") : args.output) << "\n";
  }
  return 0;
}

}  // namespace

int runCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{
      "footholds: capture-point footholds for a pushed legged robot, from recorded "
      "point clouds"};
  app.set_version_flag("--version", std::string("footholds ") + FOOTHOLDS_VERSION);
  app.require_subcommand(1);

  CaptureArgs cap;
  CLI::App* capture = app.add_subcommand(
      "capture", "Capture points on a 2D polygonal terrain (the capture core alone); JSON out");
  capture->add_option("problem", cap.problem, "Problem file (JSON, see INTERFACES.md)")->required();
  capture->add_option("--method", cap.method, "exact (default) or shooting");
  CLI::Option* curvature = capture->add_option(
      "--curvature", cap.curvature, "Also find the capture point of the path with this a");
  CLI::Option* target =
      capture->add_option("--target", cap.target, "Also find the a that captures there")
          ->type_name("X,Z");
  curvature->excludes(target);
  capture->add_option("--out,--output", cap.output, "Write the result here instead of stdout");
  capture->add_flag("--quiet,-q", cap.quiet, "No summary line on stderr");

  CloudArgs sl;
  CLI::App* slice = app.add_subcommand(
      "slice", "Height profile of the push plane from a recorded cloud (perception only)");
  sl.add(slice);
  slice->add_option("--out", sl.out, "Profile file to write (footholds.profile/1)")->required();

  CloudArgs ru;
  bool verbose = false;
  CLI::App* runc = app.add_subcommand(
      "run", "The whole pipeline on a recorded cloud: foothold map (JSON) and image reports");
  ru.add(runc);
  runc->add_option("--out", ru.out, "Output directory: footholds.json, report.png, topdown.png")
      ->required();
  runc->add_flag("--verbose,-v", verbose, "Also print each stage's details");
  bool no_images = false;
  runc->add_flag("--no-images", no_images,
                 "Write footholds.json only, no report.png / topdown.png (report.images: false)");

  bool defaults = false;
  std::string check;
  CLI::App* config =
      app.add_subcommand("config", "Configuration: print the defaults, or check a file");
  config->add_flag("--defaults", defaults,
                   "Print the full default configuration (YAML, commented)");
  config->add_option("--check", check, "Validate a configuration file");
  config->require_option(1);

  BatchArgs ba;
  CLI::App* batch = app.add_subcommand(
      "batch", "Many runs from a CSV manifest, in parallel, resumable (exit 4 if some failed)");
  batch->add_option("manifest", ba.manifest, "CSV manifest (see the README)")->required();
  batch->add_option("--out", ba.out, "Output directory: one sub-folder per run")->required();
  batch->add_option("--jobs,-j", ba.jobs, "Workers (default: all cores)")
      ->check(CLI::Range(1, 1024));
  batch->add_flag("--resume", ba.resume, "Skip the runs whose outputs are complete");
  batch->add_option("--shard", ba.shard, "Run only every N-th row starting at K (K/N, 0-based)");
  batch->add_flag("--quiet,-q", ba.quiet, "No progress and no summary line");
  batch->add_flag("--no-images", ba.no_images, "Every run writes footholds.json only");

  TerrainArgs te;
  CLI::App* terrain = app.add_subcommand(
      "terrain", "Polygonal terrain from a profile (CGAL simplification with a max deviation)");
  terrain->add_option("profile", te.profile, "Profile file (footholds.profile/1)")->required();
  terrain->add_option("--tolerance", te.tolerance,
                      "Maximum deviation of every sample from its polyline [m] (default 0.01)");
  terrain->add_option("--config", te.config, "Configuration YAML (terrain.tolerance)");
  terrain->add_option("--out", te.out, "Terrain file to write (footholds.terrain/1)")->required();
  terrain->add_flag("--quiet,-q", te.quiet, "No summary line on stderr");

  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
      return app.exit(e, out, err);
    } catch (const CLI::CallForAllHelp& e) {
      return app.exit(e, out, err);
    } catch (const CLI::CallForVersion& e) {
      return app.exit(e, out, err);
    } catch (const CLI::ParseError& e) {
      err << "footholds: error: " << oneLine(e.what()) << " (see footholds --help)\n";
      return static_cast<int>(ErrorKind::kUsage);
    }
    if (capture->parsed()) return runCapture(cap, out, err);
    if (slice->parsed()) return runSlice(sl, err);
    if (terrain->parsed()) return runTerrain(te, err);
    if (runc->parsed()) {
      ru.no_images = no_images;
      return runRun(ru, verbose, err);
    }
    if (batch->parsed()) return runBatchCommand(ba, err);
    if (config->parsed()) {
      if (defaults) {
        out << pipeline::defaultConfigYaml();
      } else {
        pipeline::loadConfig(check);
        err << "footholds: config: " << check << " is valid\n";
      }
      return 0;
    }
    err << "footholds: error: no command given (see footholds --help)\n";
    return static_cast<int>(ErrorKind::kUsage);
  } catch (const Error& e) {
    err << "footholds: error: " << oneLine(e.what()) << "\n";
    return e.exitCode();
  } catch (const std::exception& e) {
    err << "footholds: error: internal error (a bug, please report it): " << oneLine(e.what())
        << "\n";
    return static_cast<int>(ErrorKind::kInternal);
  }
}

}  // namespace footholds::tools
