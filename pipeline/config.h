// The run configuration (YAML, docs/INTERFACES.md "Configuration"): every key optional,
// defaults documented in defaultConfigYaml(); unknown keys and out-of-range values are errors
// naming the key.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "capture/enumerate.h"
#include "perception/options.h"

namespace footholds::pipeline {

struct ReportOptions {
  int width = 1280;  ///< side-view image width [px]
  int height = 720;  ///< side-view image height [px]
  bool images = true;  ///< render report.png and topdown.png (false: footholds.json only)
};

/// `footholds atlas` (config section `atlas`).
struct AtlasOptions {
  double raster_resolution = 0.02;  ///< the raster's cell edge [m], in [0.001, 1]
};

/// The robot's state from a recording (config section `recording`; the flags --fixed-frame,
/// --base-frame, --com-offset, --odom-topic, --push-speed override it).
struct RecordingOptions {
  std::string fixed_frame;  ///< empty: the state comes from --com and --vel
  std::string base_frame;
  std::optional<std::array<double, 3>> com_offset;  ///< the CoM in the base frame [m]
  std::string odom_topic;   ///< empty: the base frame's poses differenced
  double push_speed = 0.0;  ///< added along the base's heading [m/s]
  int fuse = 1;             ///< clouds fused per message's map, in [1, 1000]
};

struct Config {
  perception::PerceptionOptions perception;  ///< sections perception, octomap, slice
  double terrain_tolerance = 0.01;           ///< section terrain: max deviation [m]
  capture::CaptureOptions capture = defaultCaptureOptions();  ///< section capture
  ReportOptions report;
  AtlasOptions atlas;
  RecordingOptions recording;

  /// The capture defaults of a run: the default robot profile, a human-sized biped
  /// (CoM about 0.95 m high standing, legs up to 1.3 m).
  static capture::CaptureOptions defaultCaptureOptions();
  void validate() const;  ///< @throws Error (usage) naming the key
};

/// Parses a YAML configuration; `source` names it in messages. @throws Error: input
/// (malformed YAML, not a mapping), usage (unknown key, wrong type, value out of range).
Config parseConfig(const std::string& text, const std::string& source);

/// readFile + parseConfig.
Config loadConfig(const std::string& path);

/// The full default configuration, every key with its default and a comment (what
/// `footholds config --defaults` prints). Parsing it gives Config{}.
std::string defaultConfigYaml();

}  // namespace footholds::pipeline
