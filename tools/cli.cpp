#include "tools/cli.h"

#include <dlfcn.h>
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
#include "pipeline/capture_io.h"
#include "pipeline/config.h"
#include "pipeline/files.h"
#include "pipeline/profile_io.h"
#include "pipeline/terrain_io.h"
#include "terrain2d/simplify.h"
#include "tools/args.h"
#include "tools/cloud.h"
#include "tools/library_output.h"
#include "tools/verify.h"

#ifdef FOOTHOLDS_CLOUD_LINKED
extern "C" int footholds_cloud_main(const footholds::tools::CloudCommand& command,
                                    std::ostream& err);
#endif
#ifdef FOOTHOLDS_VERIFY_LINKED
extern "C" int footholds_verify_main(const footholds::tools::VerifyArgs& args, std::ostream& err);
#endif

namespace footholds::tools {
namespace {

/// The input flags of the cloud commands (their meaning: tools/cloud.h, docs/INTERFACES.md).
void addInputFlags(CLI::App* app, CloudArgs& a) {
  app->add_option("cloud", a.cloud,
                  "Recorded cloud (.pcd, .ply), OctoMap (.bt, .ot), ROS 1 bag (.bag) or ROS 2 "
                  "recording (.mcap, .db3, rosbag2 folder), the recordings with --topic")
      ->required();
  app->add_option("--com", a.com, "CoM position in the world frame [m] (required)")
      ->type_name("X,Y,Z");
  app->add_option("--sensor-origin", a.sensor_origin,
                  "Sensor position: enables ray casting (free space)")
      ->type_name("X,Y,Z");
  app->add_option("--pose", a.pose,
                  "The pose of the cloud's frame in the z-up world (world = R p + t); the "
                  "sensor is at X,Y,Z unless --sensor-origin")
      ->type_name("X,Y,Z,QX,QY,QZ,QW");
  app->add_option("--up", a.up,
                  "The up direction in the cloud's frame (e.g. from an IMU); the world is the "
                  "cloud's frame rotated to make it +z")
      ->type_name("X,Y,Z");
  app->add_flag("--level", a.level,
                "Level the cloud by its dominant plane (sample consensus), as --up does");
  app->add_option("--config", a.config, "Configuration YAML (footholds config --defaults)");
  app->add_option("--save-octomap", a.save_octomap,
                  "Also save the fused map: .ot (full OctoMap format) or .bt (binary)");
  app->add_option("--topic", a.topic, "A recording's sensor_msgs/PointCloud2 topic");
  app->add_option("--time", a.time,
                  "The recording's message nearest to this time [s since its first message]");
  app->add_flag("--quiet,-q", a.quiet, "No summary line on stderr");
}

/// The swing flags of run and atlas (config section `swing`).
void addSwingFlags(CLI::App* app, CloudArgs& a) {
  app->add_option("--stance", a.stance,
                  "With a swing: the stance foot in the world [m] (default: the terrain point "
                  "below the CoM)")
      ->type_name("X,Y,Z");
  app->add_option("--swing-start", a.swing_start,
                  "With a swing: where the swing foot starts, in the world [m] (default: the "
                  "stance foot)")
      ->type_name("X,Y,Z");
  app->add_option("--swing-time", a.swing_time,
                  "A swing of this time [s]: each foothold from the CoM's state when the foot "
                  "lands (swing.time)");
  app->add_option("--swing-max-speed", a.swing_max_speed,
                  "Or the swing-time law T = min_time + |xb - start| / this [m/s] "
                  "(swing.max_speed)");
  app->add_option("--swing-min-time", a.swing_min_time,
                  "The law's least swing time [s] (swing.min_time)");
  app->add_option("--swing-model", a.swing_model,
                  "The fall about the stance foot: pendulum (rigid leg, default) or lip "
                  "(swing.model)");
  app->add_option("--swing-height", a.swing_height,
                  "The swing foot's apex over the higher end of its way [m] (swing.height)");
  app->add_option("--swing-clearance", a.swing_clearance,
                  "The swing foot's least height over the terrain at mid-swing [m] "
                  "(swing.clearance)");
  app->add_option("--swing-max-step", a.swing_max_step,
                  "The longest step, from a swing's start to its foothold [m] (swing.max_step)");
  app->add_option("--max-steps", a.max_steps,
                  "Capture in up to N steps, 1-3 (capture.max_steps; more than 1 needs a swing): "
                  "each candidate gains the least steps that stop the robot from it")
      ->type_name("N");
}

/// The flags of slice and run: the input's, and the push (--vel, --direction).
void addCloudFlags(CLI::App* app, CloudArgs& a) {
  addInputFlags(app, a);
  app->add_option("--vel", a.vel,
                  "CoM velocity [m/s] (required; with --fixed-frame: the push, added)")
      ->type_name("VX,VY,VZ");
  app->add_option("--direction", a.direction, "Push direction (default: the horizontal velocity)")
      ->type_name("DX,DY");
}

/// The directory of the running binary (for the cloud module beside it).
std::string binaryDir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<std::size_t>(n));
  const std::size_t slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

/// Opens a module of the binary (`what` names it in messages), checking its version. Looked
/// for beside the binary (a build tree), else where `cmake --install` puts it
/// (FOOTHOLDS_MODULE_DIR, relative to the binary's folder). It stays loaded until exit.
[[maybe_unused]] void* openModule(const std::string& file, const std::string& what) {
  const std::string dir = binaryDir();
  std::string tried;
  for (const std::string& path :
       {dir + "/" + file, dir + "/" + FOOTHOLDS_MODULE_DIR + "/" + file}) {
    if (::access(path.c_str(), F_OK) != 0) {
      tried += (tried.empty() ? "" : ", ") + path;
      continue;
    }
    void* module = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!module)
      throw Error(ErrorKind::kInternal,
                  "cannot load " + what + " " + path + ": " + oneLine(::dlerror()));
    const auto* version =
        reinterpret_cast<const char* const*>(::dlsym(module, kCloudVersionSymbol));
    if (!version || std::string(*version) != FOOTHOLDS_VERSION)
      throw Error(ErrorKind::kInternal,
                  what + " " + path + " is version " + (version ? *version : "(unknown)") +
                      ", this footholds is " + FOOTHOLDS_VERSION + ": reinstall footholds");
    return module;
  }
  throw Error(ErrorKind::kInternal,
              what + " " + file + " is missing (looked for " + tried + "): reinstall footholds");
}

/// Runs a cloud command in its module: footholds-cloud-bag.so for ROS bags and batch runs
/// (whose manifests may name bags), footholds-cloud.so otherwise (no ROS library loaded).
int runCloudModule(const CloudCommand& command, std::ostream& err) {
#ifdef FOOTHOLDS_CLOUD_LINKED
  return footholds_cloud_main(command, err);  // FOOTHOLDS_CLOUD_MODULE=OFF: in the binary
#else
#ifdef FOOTHOLDS_BAG_MODULE
  const bool bags = command.kind == CloudCommand::Kind::kBatch || isRos1Bag(command.cloud.cloud);
#else
  const bool bags = false;
#endif
  void* module =
      openModule(bags ? "footholds-cloud-bag.so" : "footholds-cloud.so", "the cloud module");
  const auto main = reinterpret_cast<CloudMain>(::dlsym(module, kCloudMainSymbol));
  if (!main) throw Error(ErrorKind::kInternal, "the cloud module has no entry point");
  return main(command, err);
#endif
}

/// `footholds verify`, in footholds-verify.so (or linked in; or, without DART, refused).
int runVerifyCommand(const VerifyArgs& args, std::ostream& err) {
#if defined(FOOTHOLDS_VERIFY_LINKED)
  return footholds_verify_main(args, err);
#elif defined(FOOTHOLDS_HAVE_VERIFY)
  void* module = openModule("footholds-verify.so", "the verify module");
  const auto main = reinterpret_cast<VerifyMain>(::dlsym(module, kVerifyMainSymbol));
  if (!main) throw Error(ErrorKind::kInternal, "the verify module has no entry point");
  return main(args, err);
#else
  (void)args;
  (void)err;
  throw Error(ErrorKind::kInternal,
              "verify needs the physics engine DART, and this footholds was built without it: "
              "install libdart-dev and build footholds again");
#endif
}

/// With --verbose: what the libraries printed (library_output.h), at most 50 lines.
void listLibraryOutput(const CloudCommand& command, std::ostream& err) {
  if (!command.verbose || command.cloud.quiet) return;
  constexpr std::size_t kShown = 50;
  const LibraryLines lib = libraryOutput(kShown);
  if (lib.total == 0) return;
  err << "footholds: the libraries printed " << lib.total << " line(s):\n";
  for (const std::string& line : lib.first) err << "  " << line << "\n";
  if (lib.total > lib.first.size())
    err << "  ... and " << lib.total - lib.first.size() << " more\n";
}

/// A cloud command; with --verbose, then what the libraries printed (before the error line
/// when it fails).
int runCloudCommand(const CloudCommand& command, std::ostream& err) {
  int code = 0;
  try {
    code = runCloudModule(command, err);
  } catch (...) {
    listLibraryOutput(command, err);
    throw;
  }
  listLibraryOutput(command, err);
  return code;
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
  terrain2d::InferredTerrain inferred;
  const capture::Terrain terrain = terrain2d::simplifyProfile(profile, opt, &st, &unc, &inferred);
  pipeline::writeFileAtomically(args.out,
                                pipeline::terrainJson(terrain, opt.tolerance, st, unc, &inferred));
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
  // Streamed, one candidate at a time: a fine grid's result is never held in memory.
  if (args.output.empty()) {
    pipeline::writeCaptureResult(out, problem, request, report);
  } else {
    pipeline::writeStreamAtomically(args.output, [&](std::ostream& o) {
      pipeline::writeCaptureResult(o, problem, request, report);
    });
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

  CloudCommand slc;
  slc.kind = CloudCommand::Kind::kSlice;
  CloudArgs& sl = slc.cloud;
  CLI::App* slice = app.add_subcommand(
      "slice", "Height profile of the push plane from a recorded cloud (perception only)");
  addCloudFlags(slice, sl);
  slice->add_option("--out", sl.out, "Profile file to write (footholds.profile/1)")->required();

  CloudCommand ruc;
  CloudArgs& ru = ruc.cloud;
  CLI::App* runc = app.add_subcommand(
      "run", "The whole pipeline on a recorded cloud: foothold map (JSON) and image reports");
  addCloudFlags(runc, ru);
  runc->add_option("--out", ru.out, "Output directory: footholds.json, report.png, topdown.png")
      ->required();
  runc->add_flag("--verbose,-v", ruc.verbose, "Also print each stage's details");
  runc->add_option("--fixed-frame", ru.fixed_frame,
                   "On a recording: the world frame; each cloud is placed in it with the TF tree "
                   "at its stamp (recording.fixed_frame)");
  runc->add_option("--base-frame", ru.base_frame,
                   "On a recording: the robot's base frame, which gives the CoM and its velocity "
                   "(recording.base_frame)");
  runc->add_option("--com-offset", ru.com_offset,
                   "The CoM in the base frame [m] (default 0,0,0; recording.com_offset)")
      ->type_name("X,Y,Z");
  runc->add_option("--odom-topic", ru.odom_topic,
                   "A nav_msgs/Odometry topic for the velocity (default: the base frame's poses "
                   "differenced; recording.odom_topic)");
  runc->add_option("--push-speed", ru.push_speed,
                   "The push: this speed along the base's heading, added to the recorded velocity "
                   "[m/s] (recording.push_speed)");
  runc->add_option("--fuse", ru.fuse,
                   "On a recording: each message's map fuses the last K clouds of its topic, each "
                   "placed at its own stamp (default 1; recording.fuse)")
      ->type_name("K");
  addSwingFlags(runc, ru);
  runc->add_option("--mcap", ru.mcap,
                   "Also write the results as a ROS 2 MCAP file (markers, points, grid_map) for "
                   "Foxglove and RViz; on a recording, one file over every message")
      ->type_name("FILE");
  bool no_images = false;
  runc->add_flag("--no-images", no_images,
                 "Write footholds.json only, no report.png / topdown.png (report.images: false)");

  CloudCommand atc;
  atc.kind = CloudCommand::Kind::kAtlas;
  CloudArgs& at = atc.cloud;
  AtlasArgs& aa = atc.atlas;
  CLI::App* atlas = app.add_subcommand(
      "atlas",
      "The capture atlas: footholds for every push direction and speed at once (JSON, raster "
      "layers, PLY, images)");
  addInputFlags(atlas, at);
  addSwingFlags(atlas, at);
  atlas->add_option("--speeds", aa.speeds, "Push speeds [m/s]: MIN:MAX:STEP, or one speed")
      ->type_name("MIN:MAX:STEP")
      ->required();
  CLI::Option* ndirs =
      atlas->add_option("--directions", aa.directions,
                        "N push directions evenly spaced from +x counter-clockwise (default 36)");
  CLI::Option* dlist =
      atlas->add_option("--direction-list", aa.direction_list, "The push directions, listed")
          ->type_name("DX,DY;DX,DY;...");
  ndirs->excludes(dlist);
  dlist->each([&aa](const std::string&) { aa.direction_list_given = true; });
  atlas->add_option("--vz", aa.vz, "The CoM's vertical velocity, for every push [m/s] (default 0)");
  atlas->add_option("--raster-resolution", aa.raster_resolution,
                    "Cell edge of the raster layers [m] (atlas.raster_resolution, default 0.02)");
  atlas
      ->add_option("--out", at.out,
                   "Output directory: atlas.json, raster.json + raster_*.png, atlas.ply, "
                   "atlas.png, polar.png")
      ->required();
  atlas->add_flag("--verbose,-v", atc.verbose, "Also print each stage's details");
  atlas
      ->add_option("--mcap", at.mcap,
                   "Also write the atlas as a ROS 2 MCAP file (markers, points, the raster as a "
                   "grid_map) for Foxglove and RViz")
      ->type_name("FILE");
  bool atlas_no_images = false;
  atlas->add_flag("--no-images", atlas_no_images,
                  "No atlas.png / polar.png (report.images: false); the raster is written");

  bool defaults = false;
  std::string check;
  CLI::App* config =
      app.add_subcommand("config", "Configuration: print the defaults, or check a file");
  config->add_flag("--defaults", defaults,
                   "Print the full default configuration (YAML, commented)");
  config->add_option("--check", check, "Validate a configuration file");
  config->require_option(1);

  CloudCommand bac;
  bac.kind = CloudCommand::Kind::kBatch;
  BatchArgs& ba = bac.batch;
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
  batch->add_flag("--mcap", ba.mcap,
                  "Every run also writes footholds.mcap (ROS 2 MCAP: markers, points, grid_map) "
                  "into its folder");
  batch->add_flag("--merge", ba.merge,
                  "Run nothing: combine the shards' summary-K-of-N.csv in --out into summary.csv "
                  "and index.html, as one unsharded batch writes them");
  batch->add_flag("--processes", ba.processes,
                  "Each worker a process of its own (default: threads of this process); a run "
                  "that crashes its worker then fails alone");

  VerifyArgs ve;
  bool chosen_flag = false;
  CLI::App* verify = app.add_subcommand(
      "verify",
      "Replay footholds in a physics engine (DART): does the robot come to rest? verify.json, "
      "verify.png");
  verify
      ->add_option("input", ve.input,
                   "A run's output folder or its footholds.json, or a capture problem file")
      ->required();
  verify->add_option("--out", ve.out, "Output directory: verify.json, verify.png")->required();
  CLI::Option* v_chosen =
      verify->add_flag("--chosen", chosen_flag, "Replay the chosen step (capture.chosen; default)");
  CLI::Option* v_cand =
      verify->add_option("--candidate", ve.candidate, "Replay candidate K (its index in the map)")
          ->type_name("K");
  CLI::Option* v_plan =
      verify
          ->add_option("--plan", ve.plan,
                       "Replay candidate K's plan of more than one step (a map or problem "
                       "solved with max_steps > 1): its steps between, then the last capture")
          ->type_name("K");
  CLI::Option* v_feas =
      verify->add_flag("--all-feasible", ve.all_feasible, "Replay every feasible candidate");
  CLI::Option* v_all = verify->add_flag(
      "--all", ve.all, "Replay every candidate (the agreement of feasible and infeasible)");
  v_chosen->excludes(v_cand)->excludes(v_feas)->excludes(v_all)->excludes(v_plan);
  v_cand->excludes(v_feas)->excludes(v_all)->excludes(v_plan);
  v_plan->excludes(v_feas)->excludes(v_all);
  v_feas->excludes(v_all);
  verify->add_option("--time-step", ve.time_step,
                     "The engine's time step [s] (default 0.0001; DART loses orbital energy in "
                     "proportion to it)");
  verify->add_flag("--no-images", ve.no_images, "Write verify.json only, no verify.png");
  verify->add_flag("--quiet,-q", ve.quiet, "No summary line on stderr");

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
    if (slice->parsed()) return runCloudCommand(slc, err);
    if (terrain->parsed()) return runTerrain(te, err);
    if (runc->parsed()) {
      ru.no_images = no_images;
      return runCloudCommand(ruc, err);
    }
    if (batch->parsed()) return runCloudCommand(bac, err);
    if (verify->parsed()) return runVerifyCommand(ve, err);
    if (atlas->parsed()) {
      at.no_images = atlas_no_images;
      return runCloudCommand(atc, err);
    }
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
    err << "footholds: error: " << oneLine(e.what()) << libraryOutputNote() << "\n";
    return e.exitCode();
  } catch (const std::exception& e) {
    err << "footholds: error: internal error (a bug, please report it): " << oneLine(e.what())
        << libraryOutputNote() << "\n";
    return static_cast<int>(ErrorKind::kInternal);
  }
}

}  // namespace footholds::tools
