// Internal JSON helpers of the pipeline (nlohmann::json stays out of public headers).
#pragma once

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "capture/types.h"
#include "perception/perception.h"
#include "perception/push_plane.h"
#include "pipeline/run.h"
#include "terrain2d/simplify.h"

namespace footholds::pipeline {

/// `j` as JSON text (indent as nlohmann's dump: -1 compact). A string that is not UTF-8 (a file
/// name in another encoding, a bag's frame id) is written with U+FFFD for each invalid byte
/// rather than failing the whole document.
std::string dumpJson(const nlohmann::json& j, int indent = -1);

/// The value that marks, in a document given to writeStreamedJson, where its array goes.
inline constexpr const char* kStreamedArray = "\x01footholds-streamed-array";

/// Writes `doc` as doc.dump(indent) would (2: pretty, -1: compact), with its one kStreamedArray
/// value replaced by the array of `n` items `item(i)`, each made and written in turn (a large
/// list of candidates is never held as JSON in memory). The bytes are those of dump(indent) of
/// the whole document.
void writeStreamedJson(std::ostream& out, const nlohmann::json& doc, std::size_t n,
                       const std::function<nlohmann::json(std::size_t)>& item, int indent = 2);

/// Parses JSON; a syntax error is an input Error naming `source` and the position.
nlohmann::json parseJsonDocument(const std::string& text, const std::string& source);

/// {"com": [..], "velocity": [..], "direction": [dx, dy, 0]}
nlohmann::json pushPlaneJson(const perception::PushPlane& plane);

/// {"cloud", "format", "points", "points_used", "filter": {...}, "ray_casting", "map_leaves"}
nlohmann::json inputJson(const perception::PerceptionResult& r, const std::string& cloud);

/// inputJson with the request's bag topic and sensor origin, as a run or an atlas records them
/// (in perception_json.cpp, as the other: the footholds binary links json_util without it).
nlohmann::json inputJson(const perception::PerceptionResult& r, const std::string& cloud,
                         const std::optional<perception::BagQuery>& bag,
                         const std::optional<perception::Vec3>& sensor_origin);

/// An image's record: {"file", "width", "height", "frame", "px_per_m", "origin_px"[, "title"]}.
nlohmann::json imageJson(const Image& im, const char* file, const char* frame);

/// [[[x, z], ...], ...]: the terrain's polylines.
nlohmann::json polylinesJson(const capture::Terrain& terrain);

/// [{"polyline", "s0", "s1", "height"}, ...]: the terrain's inferred ground, polyline by
/// polyline in s order.
nlohmann::json inferredJson(const terrain2d::InferredTerrain& inferred);

/// {"tolerance", "steps", "samples", "vertices", "max_deviation", "risers_snapped"}
nlohmann::json terrainStatsJson(double tolerance, const terrain2d::SimplifyStats& s);

}  // namespace footholds::pipeline
