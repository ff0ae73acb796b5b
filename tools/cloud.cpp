// The cloud commands (slice, run, batch): the footholds-cloud.so module (tools/cloud.h).
#include "tools/cloud.h"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <ostream>
#include <tuple>

#include "common/error.h"
#include "perception/perception.h"
#include "pipeline/atlas.h"
#include "pipeline/batch.h"
#include "pipeline/files.h"
#include "pipeline/mcap_output.h"
#include "pipeline/profile_io.h"
#include "pipeline/run.h"
#include "tools/args.h"

namespace footholds::tools {

perception::PushPlane CloudArgs::plane() const {
  std::optional<std::pair<double, double>> dir;
  if (!direction.empty()) {
    const std::vector<double> d = parseNumbers(direction, 2, "--direction", "DX,DY");
    dir = std::make_pair(d[0], d[1]);
  }
  FOOTHOLDS_REQUIRE(!com.empty(),
                    "--com is required (or --fixed-frame and --base-frame, on a "
                    "recording, to read it from the robot's base frame)");
  FOOTHOLDS_REQUIRE(!vel.empty(), "--vel is required");
  return perception::PushPlane::make(parseVec3(com, "--com"), parseVec3(vel, "--vel"), dir);
}

std::optional<perception::RecordingFrames> CloudArgs::recording(const pipeline::Config& c) const {
  perception::RecordingFrames f;
  f.fixed_frame = fixed_frame.empty() ? c.recording.fixed_frame : fixed_frame;
  f.base_frame = base_frame.empty() ? c.recording.base_frame : base_frame;
  const bool asked = !com_offset.empty() || !odom_topic.empty() || push_speed || fuse;
  if (!f.given()) {
    FOOTHOLDS_REQUIRE(!asked,
                      "--com-offset, --odom-topic, --push-speed and --fuse need "
                      "--fixed-frame and --base-frame");
    return std::nullopt;
  }
  FOOTHOLDS_REQUIRE(com.empty(),
                    "--com and --fixed-frame: the CoM comes from the base frame "
                    "(place it with --com-offset)");
  if (!com_offset.empty()) {
    f.com_offset = parseVec3(com_offset, "--com-offset");
  } else if (c.recording.com_offset) {
    const auto& o = *c.recording.com_offset;
    f.com_offset = {o[0], o[1], o[2]};
  }
  f.odom_topic = odom_topic.empty() ? c.recording.odom_topic : odom_topic;
  f.fuse = fuse.value_or(c.recording.fuse);
  if (push_speed) {
    f.push_speed = push_speed;
  } else if (!vel.empty()) {
    f.push_velocity = parseVec3(vel, "--vel");
  } else if (c.recording.push_speed != 0.0) {
    f.push_speed = c.recording.push_speed;
  }
  FOOTHOLDS_REQUIRE(!(push_speed && !vel.empty()),
                    "give the push as --push-speed or as --vel, not both");
  if (!direction.empty()) parseNumbers(direction, 2, "--direction", "DX,DY");
  pipeline::checkRecordingRequest(cloud, c, f);  // before any work, as runPipeline checks it
  return f;
}
std::optional<perception::Vec3> CloudArgs::origin() const {
  if (sensor_origin.empty()) return std::nullopt;
  return parseVec3(sensor_origin, "--sensor-origin");
}
std::optional<perception::BagQuery> CloudArgs::bag() const {
  if (topic.empty() && !time) return std::nullopt;
  if (!isRecording(cloud))
    throw Error(ErrorKind::kUsage, std::string(topic.empty() ? "--time" : "--topic") +
                                       " is for a recording (a ROS bag .bag, .mcap, .db3 or a "
                                       "rosbag2 folder); '" +
                                       cloud + "' is not one");
  if (time && !std::isfinite(*time)) throw Error(ErrorKind::kUsage, "--time must be finite");
  return perception::BagQuery{topic, time, std::nullopt};
}

pipeline::Config CloudArgs::loadConfig() const {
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
  // The swing flags over the config's `swing` section.
  capture::SwingOptions& w = c.capture.swing;
  if (!swing_model.empty()) {
    try {
      w.model = capture::parseSwingModel(swing_model);
    } catch (const Error& e) {
      throw Error(ErrorKind::kUsage, std::string("--swing-model: ") + e.what());
    }
  }
  if (swing_time && swing_max_speed)
    throw Error(ErrorKind::kUsage,
                "--swing-time and --swing-max-speed: give one (a fixed swing time, or the law)");
  if (swing_time) w.time = *swing_time, w.max_speed.reset();
  if (swing_max_speed) w.max_speed = *swing_max_speed, w.time.reset();
  if (swing_min_time) w.min_time = *swing_min_time;
  if (swing_height) w.height = *swing_height;
  if (swing_clearance) w.clearance = *swing_clearance;
  if (swing_max_step) w.max_step = *swing_max_step;
  if (max_steps) c.capture.max_steps = *max_steps;
  w.enabled = w.time.has_value() || w.max_speed.has_value();
  if ((!stance.empty() || !swing_start.empty()) && !w.enabled)
    throw Error(ErrorKind::kUsage,
                "--stance and --swing-start need a swing: give --swing-time or --swing-max-speed "
                "(or swing.time / swing.max_speed in the configuration)");
  try {
    w.validate("--swing-");
  } catch (const Error& e) {
    std::string m = e.what();
    for (const auto& [key, flag] :
         {std::pair<std::string, std::string>{"--swing-min_time", "--swing-min-time"},
          {"--swing-max_speed", "--swing-max-speed"},
          {"--swing-max_step", "--swing-max-step"}})
      if (m.find(key) != std::string::npos) m.replace(m.find(key), key.size(), flag);
    throw Error(ErrorKind::kUsage, m);
  }
  if (c.capture.max_steps < 1 || c.capture.max_steps > 3)
    throw Error(ErrorKind::kUsage, "--max-steps must be 1, 2 or 3 (capture.max_steps)");
  if (c.capture.max_steps > 1 && !w.enabled)
    throw Error(ErrorKind::kUsage,
                "--max-steps " + std::to_string(c.capture.max_steps) +
                    " needs a swing: give --swing-time or --swing-max-speed (the steps between "
                    "take time)");
  return c;
}

std::optional<perception::Vec3> CloudArgs::stanceFoot() const {
  if (stance.empty()) return std::nullopt;
  return parseVec3(stance, "--stance");
}

std::optional<perception::Vec3> CloudArgs::swingStart() const {
  if (swing_start.empty()) return std::nullopt;
  return parseVec3(swing_start, "--swing-start");
}

namespace {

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
  if (!args.save_octomap.empty()) r.map->saveBinary(args.save_octomap);  // first: it may fail
  pipeline::writeFileAtomically(args.out, pipeline::profileJson(plane, r, args.cloud));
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

int runRunOne(const CloudArgs& args, bool verbose, std::ostream& err,
              pipeline::RunOutcome* outcome = nullptr, pipeline::McapOutput* mcap = nullptr);

/// --mcap: the file, checked before any work (nothing without the flag).
std::optional<pipeline::McapOutput> mcapOutput(const std::string& path) {
  if (path.empty()) return std::nullopt;
  return pipeline::McapOutput(path);
}

/// Writes the MCAP file and says so.
void finishMcap(std::optional<pipeline::McapOutput>& mcap, bool quiet, std::ostream& err) {
  if (!mcap) return;
  mcap->write();
  if (!quiet)
    err << "footholds: mcap: " << mcap->messages() << " messages -> " << mcap->path() << "\n";
}

/// A bag without --time: one run per message, into DIR/msg-NNNN.
int runRun(const CloudArgs& args, bool verbose, std::ostream& err) {
  std::optional<pipeline::McapOutput> mcap = mcapOutput(args.mcap);
  if (!isRecording(args.cloud) || args.time) {
    const int rc = runRunOne(args, verbose, err, nullptr, mcap ? &*mcap : nullptr);
    finishMcap(mcap, args.quiet, err);
    return rc;
  }
  if (args.topic.empty())
    throw Error(ErrorKind::kUsage, "reading the recording '" + args.cloud + "' needs --topic");
  // Check the flags before the work.
  if (!args.recording(args.loadConfig()).has_value()) args.plane();
  const std::vector<perception::BagMessage> msgs =
      perception::listBagMessages(args.cloud, args.topic);
  std::size_t failed = 0;
  pipeline::BatchSummary sum;
  for (const perception::BagMessage& m : msgs) {
    CloudArgs one = args;
    char sub[32];
    std::snprintf(sub, sizeof sub, "msg-%04zu", m.index);
    one.out = args.out + "/" + sub;
    one.message = m.index;
    pipeline::RunOutcome o;
    o.id = sub;
    // A message that cannot be read or run (an empty cloud; with the robot's state, no
    // transform at its stamp) is an error for that message, not for the recording: the others
    // are run, and the exit code says some failed.
    try {
      runRunOne(one, verbose, err, &o, mcap ? &*mcap : nullptr);
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::kInternal) throw;
      ++failed;
      o.status = "failed";
      o.error = oneLine(e.what());
      err << "footholds: error: " << sub << ": " << o.error << "\n";
    }
    sum.runs.push_back(o);
  }
  // DIR/summary.csv and DIR/index.html over the messages, as a batch writes them.
  pipeline::makeOutputDirectory(args.out);
  pipeline::writeBatchIndex(args.out, "", sum);
  finishMcap(mcap, args.quiet, err);
  if (failed > 0) {
    err << "footholds: " << failed << " of " << msgs.size() << " message(s) failed\n";
    return 4;
  }
  return 0;
}

int runRunOne(const CloudArgs& args, bool verbose, std::ostream& err, pipeline::RunOutcome* outcome,
              pipeline::McapOutput* mcap) {
  const auto started = std::chrono::steady_clock::now();
  pipeline::RunRequest req;
  req.cloud = args.cloud;
  req.config = args.loadConfig();
  req.recording = args.recording(req.config);
  if (req.recording) {
    if (!args.direction.empty()) {
      const std::vector<double> d = parseNumbers(args.direction, 2, "--direction", "DX,DY");
      req.direction = std::make_pair(d[0], d[1]);
    }
  } else {
    const perception::PushPlane plane = args.plane();  // validates --com, --vel, --direction
    req.com = plane.com();
    req.vel = plane.velocity();
    if (!args.direction.empty()) req.direction = std::make_pair(plane.dx(), plane.dy());
  }
  req.sensor_origin = args.origin();
  req.stance = args.stanceFoot();
  req.swing_start = args.swingStart();
  req.bag = args.bag();
  if (req.bag && args.message) req.bag->message = args.message;
  req.keep_free_space = !args.save_octomap.empty();  // nothing else reads the free space
  // The last result outlives the command: the process exits without tearing it down (its
  // occupancy map alone takes milliseconds to free); the next run of a loop frees it.
  static std::unique_ptr<pipeline::RunResult> last;
  last.reset();
  last = std::make_unique<pipeline::RunResult>(pipeline::runPipeline(req));
  const pipeline::RunResult& r = *last;
  // The map first: a run whose --save-octomap fails writes nothing else.
  if (!args.save_octomap.empty()) r.perception.map->saveBinary(args.save_octomap);
  pipeline::writeRunOutputs(args.out, req, r);
  if (mcap) mcap->addRun(req, r);
  if (outcome) {
    pipeline::recordOutcome(r, outcome);
    outcome->ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count();
  }
  printWarnings(r.warnings, err);
  if (verbose && !args.quiet) {
    const perception::PerceptionResult& p = r.perception;
    const auto& c = p.counts;
    err << "footholds:   load     " << fmtMs(p.timings.load_ms) << ": " << p.format << ", "
        << p.points << " points\n";
    err << "footholds:   frame    " << fmtMs(p.timings.frame_ms) << ": " << p.frame.source << ", "
        << c.zero_points << " invalid (0, 0, 0) returns, strip half-width " << p.half_width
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

/// The shared warnings in full; of the directions' warnings the first, and how many more.
void printAtlasWarnings(const pipeline::Atlas& a, std::ostream& err) {
  const std::size_t shared = a.perception.warnings.size();
  for (std::size_t i = 0; i < a.warnings.size() && i <= shared; ++i)
    err << "footholds: warning: " << oneLine(a.warnings[i]) << "\n";
  if (a.warnings.size() > shared + 1)
    err << "footholds: warning: ... and " << a.warnings.size() - shared - 1
        << " more warning(s) of other directions: atlas.json \"warnings\"\n";
}

int runAtlasCommand(const CloudArgs& args, const AtlasArgs& at, bool verbose, std::ostream& err) {
  pipeline::AtlasRequest req;
  req.cloud = args.cloud;
  FOOTHOLDS_REQUIRE(!args.com.empty(), "--com is required");
  req.com = parseVec3(args.com, "--com");
  // An empty list given is an error, not the default directions.
  req.directions = !at.direction_list_given && at.direction_list.empty()
                       ? pipeline::evenDirections(at.directions)
                       : pipeline::parseDirectionList(at.direction_list);
  req.speeds = pipeline::parseSpeeds(at.speeds);
  req.vz = at.vz;
  req.sensor_origin = args.origin();
  req.stance = args.stanceFoot();
  req.swing_start = args.swingStart();
  req.bag = args.bag();
  req.config = args.loadConfig();
  req.carve_free_space = !args.save_octomap.empty();
  if (at.raster_resolution) {
    req.config.atlas.raster_resolution = *at.raster_resolution;
    if (!std::isfinite(*at.raster_resolution) || *at.raster_resolution < 0.001 ||
        *at.raster_resolution > 1.0)
      throw Error(ErrorKind::kUsage, "--raster-resolution must be in [0.001, 1] m");
  }
  std::optional<pipeline::McapOutput> mcap = mcapOutput(args.mcap);
  const pipeline::Atlas a = pipeline::buildAtlas(req);
  if (!args.save_octomap.empty()) a.perception.map->saveBinary(args.save_octomap);
  pipeline::writeAtlasOutputs(args.out, req, a);
  if (mcap) mcap->addAtlas(req, a);
  finishMcap(mcap, args.quiet, err);
  printAtlasWarnings(a, err);
  std::size_t captured = 0;
  for (const pipeline::AtlasPush& p : a.pushes) captured += p.feasible > 0 ? 1 : 0;
  if (verbose && !args.quiet) {
    const perception::PerceptionResult& p = a.perception;
    const auto& c = p.counts;
    double slice = 0.0;
    for (const pipeline::AtlasDirection& d : a.directions) slice += d.slice.slice_ms;
    err << "footholds:   load     " << fmtMs(p.timings.load_ms) << ": " << p.format << ", "
        << p.points << " points\n";
    err << "footholds:   frame    " << fmtMs(p.timings.frame_ms) << ": " << p.frame.source << "\n";
    if (p.filtered)
      err << "footholds:   filter   " << fmtMs(p.timings.filter_ms) << ": finite " << c.finite
          << ", flying pixels " << c.flying_pixels << ", in the corridors " << c.cropped
          << ", voxel grid " << c.voxelized << ", outlier removal " << c.inliers << "\n";
    err << "footholds:   octomap  " << fmtMs(p.timings.octomap_ms) << ": " << p.map_leaves
        << " leaves\n";
    err << "footholds:   slice    " << fmtMs(slice) << ": " << a.directions.size()
        << " push planes\n";
    err << "footholds:   simplify " << fmtMs(a.simplify_ms) << "\n";
    err << "footholds:   capture  " << fmtMs(a.capture_ms) << ": " << a.pushes.size()
        << " pushes\n";
    err << "footholds:   raster   " << fmtMs(a.raster_ms) << ": " << a.raster.width << " x "
        << a.raster.height << " cells of " << a.raster.resolution << " m\n";
    err << "footholds:   report   " << fmtMs(a.report_ms) << "\n";
  }
  if (!args.quiet) {
    err << "footholds: atlas: " << a.perception.points << " points, " << a.directions.size()
        << " directions x " << a.speeds.size() << " speeds, " << captured << " of "
        << a.pushes.size() << " pushes captured, " << a.feasibleCount() << " feasible footholds, "
        << fmtMs(a.totalMs()) << " -> " << args.out << "/atlas.json\n";
  }
  return 0;
}

int runBatchCommand(const BatchArgs& args, std::ostream& err) {
  if (args.merge && (!args.shard.empty() || args.resume))
    throw Error(ErrorKind::kUsage, "batch --merge runs nothing: it takes no --shard or --resume");
  std::pair<int, int> shard{0, 1};  // a usage error before the manifest is read
  if (!args.shard.empty()) shard = pipeline::parseShard(args.shard);
  const std::vector<pipeline::ManifestRow> rows = pipeline::loadManifest(args.manifest);
  if (args.merge) {
    const pipeline::BatchSummary s = pipeline::mergeBatchShards(rows, args.out);
    if (!args.quiet)
      err << "footholds: batch --merge: " << s.runs.size() << " runs: " << s.ok << " ok, "
          << s.resumed << " already complete, " << s.failed << " failed -> " << s.index_html
          << "\n";
    return s.failed > 0 ? 4 : 0;
  }
  pipeline::BatchOptions opt;
  opt.out = args.out;
  opt.jobs = args.jobs;
  opt.resume = args.resume;
  opt.quiet = args.quiet;
  opt.no_images = args.no_images;
  opt.mcap = args.mcap;
  opt.processes = args.processes;
  opt.progress_bar = ::isatty(2) != 0;
  std::tie(opt.shard, opt.shards) = shard;
  const pipeline::BatchSummary s = pipeline::runBatch(rows, opt, err);
  if (!args.quiet) {
    char t[32];
    std::snprintf(t, sizeof t, "%.1f s", s.wall_ms / 1000.0);
    err << "footholds: batch: " << s.runs.size() << " runs: " << s.ok << " ok, " << s.resumed
        << " already complete, " << s.failed << " failed, " << t << " -> " << s.index_html << "\n";
  }
  return s.failed > 0 ? 4 : 0;
}

/// The heap on transparent huge pages: a run allocates thousands of small blocks (OctoMap's
/// nodes, the filters' working sets), megabytes of fresh memory whose first touch costs more
/// than the work on it where 4 KiB faults are slow. The heap grows 64 MiB at a time, and
/// that extent is advised (the process's own heap: this is the CLI, not the library). It is
/// not trimmed below it while the command runs: a trim would give the advised pages back, and
/// the heap would grow again on fresh 4 KiB ones. FOOTHOLDS_HUGE_PAGES=0 leaves the allocator
/// alone.
void adviseHeap() {
  const char* env = std::getenv("FOOTHOLDS_HUGE_PAGES");
  if (env && std::string(env) == "0") return;
  constexpr std::size_t kPad = std::size_t{64} << 20;
  if (mallopt(M_TOP_PAD, static_cast<int>(kPad)) != 1) return;
  (void)mallopt(M_TRIM_THRESHOLD, static_cast<int>(2 * kPad));
  // Blocks up to 32 MiB (glibc's largest mmap threshold) come from that heap too, not from
  // fresh mappings of 4 KiB pages: an image, its height map, a file's decompressed data.
  (void)mallopt(M_MMAP_THRESHOLD, 32 << 20);
  // Grow the heap now (blocks below the mmap threshold come from it, first from what is free
  // at its top: as many as it takes to make it grow by the pad), then advise what it grew by.
  const auto before = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::vector<void*> blocks;
  while (reinterpret_cast<std::uintptr_t>(sbrk(0)) == before && blocks.size() < 256)
    blocks.push_back(std::malloc(64 << 10));
  const auto top = reinterpret_cast<std::uintptr_t>(sbrk(0));
  for (void* b : blocks) std::free(b);
  const std::uintptr_t page = 4096, begin = (before + page - 1) & ~(page - 1);
  if (top > begin) (void)::madvise(reinterpret_cast<void*>(begin), top - begin, MADV_HUGEPAGE);
}

}  // namespace

}  // namespace footholds::tools

extern "C" {
/// The module's entry point and version (tools/cloud.h).
__attribute__((visibility("default"))) int footholds_cloud_main(
    const footholds::tools::CloudCommand& command, std::ostream& err) {
  using footholds::tools::CloudCommand;
  footholds::tools::adviseHeap();
  switch (command.kind) {
    case CloudCommand::Kind::kSlice:
      return footholds::tools::runSlice(command.cloud, err);
    case CloudCommand::Kind::kRun:
      return footholds::tools::runRun(command.cloud, command.verbose, err);
    case CloudCommand::Kind::kBatch:
      return footholds::tools::runBatchCommand(command.batch, err);
    case CloudCommand::Kind::kAtlas:
      return footholds::tools::runAtlasCommand(command.cloud, command.atlas, command.verbose, err);
  }
  return static_cast<int>(footholds::ErrorKind::kInternal);
}
__attribute__((visibility("default"))) extern const char* const footholds_cloud_version;
const char* const footholds_cloud_version = FOOTHOLDS_VERSION;
}
