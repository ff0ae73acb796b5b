#include "pipeline/terrain_io.h"

#include <nlohmann/json.hpp>

#include "pipeline/json_util.h"

namespace footholds::pipeline {
namespace {

nlohmann::json terrainArray(const capture::Terrain& terrain) {
  nlohmann::json t = nlohmann::json::array();
  for (const capture::Polyline& line : terrain) {
    nlohmann::json l = nlohmann::json::array();
    for (const capture::Point2& p : line) l.push_back({p.x, p.z});
    t.push_back(std::move(l));
  }
  return t;
}

}  // namespace

std::string terrainJson(const capture::Terrain& terrain, double tolerance,
                        const terrain2d::SimplifyStats& stats,
                        const capture::VertexUncertainty& uncertainty) {
  nlohmann::json doc;
  doc["schema"] = "footholds.terrain/1";
  doc["tolerance"] = tolerance;
  doc["terrain"] = terrainArray(terrain);
  if (!uncertainty.empty()) doc["vertex_uncertainty"] = uncertainty;
  doc["stats"] = {{"runs", stats.runs},
                  {"samples", stats.samples},
                  {"vertices", stats.vertices},
                  {"dropped_runs", stats.dropped_runs},
                  {"risers_snapped", stats.risers_snapped},
                  {"steps", stats.steps},
                  {"max_deviation", stats.max_deviation}};
  return dumpJson(doc, 2) + "\n";
}

std::string terrainArrayJson(const capture::Terrain& terrain) {
  return dumpJson(terrainArray(terrain));
}

}  // namespace footholds::pipeline
