// The commands that read recorded clouds (slice, run, batch, atlas). They live in a module of their
// own, footholds-cloud.so, that the footholds binary loads only for them: the other commands
// (capture, terrain, config, --version, --help) then start without loading PCL, OctoMap or
// OpenCV (docs/ARCHITECTURE.md, "Start-up").
#pragma once

#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "perception/point_cloud.h"
#include "perception/push_plane.h"
#include "perception/recording_state.h"
#include "pipeline/config.h"

namespace footholds::tools {

/// Flags shared by the commands that read a recorded cloud (parsed by cli.cpp).
struct CloudArgs {
  std::string cloud, com, vel, sensor_origin, direction, config, out, save_octomap, topic;
  std::string pose, up;
  bool level = false;
  // run: the robot's state from the recording (config section `recording`).
  std::string fixed_frame, base_frame, com_offset, odom_topic;
  std::optional<double> push_speed;
  std::optional<int> fuse;
  bool no_images = false;  // run: --no-images
  std::string mcap;        // run, atlas: --mcap FILE
  std::optional<double> time;
  std::optional<std::size_t> message;  // set per message of a bag
  bool quiet = false;
  // run: the swing (config section `swing`; the stance foot and the swing foot's start in the
  // world frame).
  std::string stance, swing_start, swing_model;
  std::optional<double> swing_time, swing_min_time, swing_max_speed, swing_height, swing_clearance;
  std::optional<double> swing_max_step;  ///< --swing-max-step (swing.max_step)
  std::optional<int> max_steps;          ///< --max-steps (capture.max_steps)

  perception::PushPlane plane() const;                 ///< --com, --vel, --direction
  std::optional<perception::Vec3> origin() const;      ///< --sensor-origin
  std::optional<perception::Vec3> stanceFoot() const;  ///< --stance
  std::optional<perception::Vec3> swingStart() const;  ///< --swing-start
  std::optional<perception::BagQuery> bag() const;     ///< --topic, --time (a .bag only)
  /// The configuration, with the frame flags in place of its `frame` section when given.
  pipeline::Config loadConfig() const;
  /// The recording flags over the config's `recording` section: the frames to read the robot's
  /// state with, or nothing (then --com and --vel give it). @throws Error (usage).
  std::optional<perception::RecordingFrames> recording(const pipeline::Config& config) const;
};

struct BatchArgs {
  std::string manifest, out, shard;
  int jobs = 0;
  bool resume = false, quiet = false, no_images = false;
  bool processes = false;  ///< --processes: each worker a process of its own
  bool merge = false;      ///< --merge: combine the shards' summaries, run nothing
  bool mcap = false;       ///< --mcap: each run also writes footholds.mcap into its folder
};

/// The atlas's own flags (its input flags are in CloudArgs; --vel and --direction unused).
struct AtlasArgs {
  std::string speeds;                       ///< --speeds MIN:MAX:STEP
  int directions = 36;                      ///< --directions N
  std::string direction_list;               ///< --direction-list DX,DY;...
  bool direction_list_given = false;        ///< --direction-list was given (even empty)
  double vz = 0.0;                          ///< --vz
  std::optional<double> raster_resolution;  ///< --raster-resolution (atlas.raster_resolution)
};

/// One cloud command, as the command line parsed it.
struct CloudCommand {
  enum class Kind { kSlice, kRun, kBatch, kAtlas } kind = Kind::kRun;
  CloudArgs cloud;       ///< slice, run, atlas
  bool verbose = false;  ///< run --verbose, atlas --verbose
  BatchArgs batch;       ///< batch
  AtlasArgs atlas;       ///< atlas
};

/// The module's entry point (extern "C", looked up by name): runs the command, returns the
/// exit code; errors are thrown as Error (the caller prints them, as for every command).
using CloudMain = int (*)(const CloudCommand& command, std::ostream& err);
inline constexpr const char* kCloudMainSymbol = "footholds_cloud_main";
/// The module's version string (extern "C" const char*): must equal the binary's.
inline constexpr const char* kCloudVersionSymbol = "footholds_cloud_version";

}  // namespace footholds::tools
