// The end-to-end run (`footholds run`): a recorded cloud -> push-plane profile (perception)
// -> polygonal terrain (terrain2d) -> capture points (capture) -> foothold map and reports.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "capture/enumerate.h"
#include "perception/perception.h"
#include "perception/recording_state.h"
#include "pipeline/capture_io.h"
#include "pipeline/config.h"
#include "terrain2d/simplify.h"

namespace footholds::pipeline {

struct RunRequest {
  std::string cloud;
  perception::Vec3 com, vel;
  std::optional<perception::Vec3> sensor_origin;
  /// With a swing (config.capture.swing): the stance foot and the swing foot's start in the
  /// world (default: the terrain point below the CoM; the stance foot).
  std::optional<perception::Vec3> stance, swing_start;
  std::optional<std::pair<double, double>> direction;
  std::optional<perception::BagQuery> bag;  ///< which message, when the cloud is a recording
  /// The robot's state from the recording (--fixed-frame, --base-frame, ...): the cloud's
  /// frame from TF, the CoM and its velocity from the base frame; `com` and `vel` unused (the
  /// push is in the frames' push_speed / push_velocity).
  std::optional<perception::RecordingFrames> recording;
  Config config;
  /// Render the two images on two threads (a batch turns this off: its workers are the
  /// parallelism).
  bool parallel_report = true;
  /// The occupancy map (RunResult::perception.map) keeps the free space its rays cross, for a
  /// caller that saves it (--save-octomap) or queries it. False: the map holds the occupied
  /// voxels only (perception::FreeSpace::kCount), the results are the same, in less time.
  bool keep_free_space = true;
};

/// A PNG image and how plane or world coordinates map to its pixels.
struct Image {
  std::vector<unsigned char> png;
  int width = 0, height = 0;
  double px_per_m = 0.0;      ///< metres to pixels
  double u0 = 0.0, v0 = 0.0;  ///< pixel of the origin: u = u0 + k a, v = v0 - k b
  std::string title;          ///< the image's title line
};

struct RunResult {
  perception::PushPlane plane;
  perception::PerceptionResult perception;
  perception::PerceptionOptions perception_options;
  terrain2d::SimplifyStats simplify;
  terrain2d::InferredTerrain inferred;  ///< the terrain's inferred ground (bridged gaps)
  CaptureProblem problem;               ///< the 2D capture problem on the simplified terrain
  CaptureReport capture;
  double simplify_ms = 0.0, capture_ms = 0.0, report_ms = 0.0;
  Image side, top;  ///< report.png (plane s, z) and topdown.png (world x, y)
  /// The state read from the recording, when the request asked for it.
  std::optional<perception::RecordedState> recorded;
  /// The perception's warnings and the run's own (footholds.json `warnings`).
  std::vector<std::string> warnings;
  [[nodiscard]] int feasibleCount() const;
  [[nodiscard]] double totalMs() const;
};

/// A request for the robot's state from a recording, checked before any work: the frames
/// (RecordingFrames::validate), a recording as the input, no frame option beside them.
/// @throws Error (usage).
void checkRecordingRequest(const std::string& cloud, const Config& config,
                           const perception::RecordingFrames& frames);

/// A CoM inside or under the ground is a bad --com: the recorded surface lies just above it in
/// its column (within 0.1 m horizontally, 1 m up) and nothing supports it from below (within
/// 0.15 m horizontally, down to `depth`). Checks an occupancy-map input (clouds are checked
/// by perception::filterCloud in its first pass). @throws Error (usage).
void checkComAboveMap(const perception::PerceptionResult& p, const perception::PushPlane& plane,
                      double depth);

/// A sensor origin below the ground under it (or below all the ground of `profile`) is most
/// likely a wrong --sensor-origin or frame: the warning, if so.
std::optional<std::string> sensorBelowTerrain(const perception::PerceptionResult& p,
                                              const terrain2d::HeightProfile& profile,
                                              const perception::PushPlane& plane);

/// Runs everything in memory; nothing is written. @throws Error: input (cloud problems),
/// usage (invalid flags or config, CoM below the terrain).
RunResult runPipeline(const RunRequest& request);

/// The same on an input already loaded (request.cloud and request.bag are not read again;
/// `load_ms`: how long loading took, for the timings).
RunResult runPipeline(const perception::LoadedInput& input, double load_ms,
                      const RunRequest& request);

/// The footholds.map/1 document.
std::string footholdsMapJson(const RunRequest& request, const RunResult& result);

/// Writes the footholds.map/1 document to `out`, one candidate at a time (footholdsMapJson's
/// bytes, without holding them).
void writeFootholdsMap(std::ostream& out, const RunRequest& request, const RunResult& result);

/// Writes footholds.json, report.png and topdown.png (and the `extra` files, {name, content},
/// before footholds.json) into `dir` (created if missing) as one set: the folder is locked while
/// it is written, footholds.json comes last, an earlier run's images are removed when this run
/// has none, and nothing changes when a file cannot be written (docs/INTERFACES.md, "Output
/// folders"). @throws Error (input) when the directory is unusable or a file cannot be written.
void writeRunOutputs(const std::string& dir, const RunRequest& request, const RunResult& result,
                     const std::vector<std::pair<std::string, std::string>>& extra = {});

}  // namespace footholds::pipeline
