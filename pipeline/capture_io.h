// The capture problem file and its result (docs/INTERFACES.md, `footholds capture`):
// parsing with validation that names the bad field, solving, and the footholds.capture/1
// result document.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "capture/enumerate.h"
#include "capture/types.h"

namespace footholds::pipeline {

struct CaptureProblem {
  capture::State state;
  capture::Terrain terrain;
  /// Optional, the terrain's shape: how far each vertex may be off [m] (the edge check uses it).
  capture::VertexUncertainty vertex_uncertainty;
  /// Optional, the terrain's shape: how far above it the ground next to each vertex may be
  /// [m] (inferred ground; the clearance check uses it).
  capture::VertexHeightUncertainty vertex_height_uncertainty;
  capture::CaptureOptions options;  ///< gravity, resolution, limits, shooting, method
};

/// Parses a problem document. `source` names it in messages.
/// @throws Error: input (malformed JSON, wrong structure or types, missing fields) or usage
/// (invalid values: non-positive resolution, min > max, unknown keys, ...).
CaptureProblem parseCaptureProblem(const std::string& text, const std::string& source);

/// readFile + parseCaptureProblem.
CaptureProblem loadCaptureProblem(const std::string& path);

/// Optional extra queries of the capture command.
struct CaptureRequest {
  std::optional<double> curvature;        ///< --curvature A: Algorithm 1 for that path
  std::optional<capture::Point2> target;  ///< --target X,Z: Algorithm 2 for that point
};

/// The swing of a problem, as solved (capture::resolveSwing).
struct SwingReport {
  capture::Point2 stance, start;
  double t_max = 0.0;             ///< the longest swing any grid point needs [s]
  double dropped = 0.0;           ///< the velocity the model drops at the push [m/s]
  double force_lost_at = 0.0;     ///< when the stance leg would have to pull (+inf: never) [s]
  double friction_lost_at = 0.0;  ///< when it leaves the friction cone (+inf: never) [s]
  std::optional<capture::State> touchdown;  ///< with a fixed swing time: the CoM's state then
};

struct CaptureReport {
  std::vector<capture::Candidate> candidates;
  capture::StepChoice choice;        ///< the closest and the most robust feasible candidates
  std::optional<SwingReport> swing;  ///< with a swing
  std::optional<capture::TerrainCapture> straight_path;  ///< a = 0, limits ignored
  std::optional<capture::TerrainCapture> capture_point;  ///< for request.curvature
  std::optional<capture::TargetCurvature> target;        ///< for request.target
  std::size_t step_pairs = 0;  ///< with max_steps > 1: the pairs of footholds examined
};

CaptureReport solveCaptureProblem(const CaptureProblem& problem, const CaptureRequest& request);

/// Writes the footholds.capture/1 document (pretty-printed JSON, trailing newline) to `out`,
/// one candidate at a time: its memory does not grow with the candidates.
void writeCaptureResult(std::ostream& out, const CaptureProblem& problem,
                        const CaptureRequest& request, const CaptureReport& report);

/// The footholds.capture/1 document (pretty-printed JSON, trailing newline).
std::string captureResultJson(const CaptureProblem& problem, const CaptureRequest& request,
                              const CaptureReport& report);

}  // namespace footholds::pipeline
