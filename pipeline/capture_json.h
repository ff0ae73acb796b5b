// Internal: the capture result as a JSON object, for embedding in footholds.map/1.
#pragma once

#include <array>
#include <functional>
#include <nlohmann/json.hpp>

#include "pipeline/capture_io.h"

namespace footholds::pipeline {

/// Maps a plane point (s, z) to world coordinates.
using WorldMap = std::function<std::array<double, 3>(double s, double z)>;

/// One candidate of footholds.capture/1; with `world`, also "world": [x, y, z]; with `swing`,
/// also "swing_time" and "touchdown"; with max_steps > 1, also "steps" and, for a plan of
/// more than one step, "next_footholds" (and "next_footholds_world") and "second_footholds".
nlohmann::json captureCandidateJson(const capture::Candidate& c, bool shooting,
                                    const WorldMap* world, bool swing = false,
                                    int max_steps = 1);

/// The footholds.capture/1 content; with `world`, each candidate also has "world": [x, y, z].
/// Without `inline_candidates`, "candidates" is kStreamedArray, for writeStreamedJson with
/// captureCandidateJson (json_util.h).
nlohmann::json captureResultObject(const CaptureProblem& problem, const CaptureRequest& request,
                                   const CaptureReport& report, const WorldMap* world,
                                   bool inline_candidates = true);

}  // namespace footholds::pipeline
