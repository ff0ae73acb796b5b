// Internal JSON helpers of the pipeline (nlohmann::json stays out of public headers).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "perception/perception.h"
#include "perception/push_plane.h"

namespace footholds::pipeline {

/// Parses JSON; a syntax error is an input Error naming `source` and the position.
nlohmann::json parseJsonDocument(const std::string& text, const std::string& source);

/// {"com": [..], "velocity": [..], "direction": [dx, dy, 0]}
nlohmann::json pushPlaneJson(const perception::PushPlane& plane);

/// {"cloud", "format", "points", "points_used", "filter": {...}, "ray_casting", "map_leaves"}
nlohmann::json inputJson(const perception::PerceptionResult& r, const std::string& cloud);

}  // namespace footholds::pipeline
