#include "pipeline/terrain_io.h"

#include <nlohmann/json.hpp>

#include "pipeline/json_util.h"

namespace footholds::pipeline {
std::string terrainJson(const capture::Terrain& terrain, double tolerance,
                        const terrain2d::SimplifyStats& stats,
                        const capture::VertexUncertainty& uncertainty,
                        const terrain2d::InferredTerrain* inferred) {
  nlohmann::json doc;
  doc["schema"] = "footholds.terrain/1";
  doc["tolerance"] = tolerance;
  doc["terrain"] = polylinesJson(terrain);
  if (!uncertainty.empty()) doc["vertex_uncertainty"] = uncertainty;
  if (inferred && inferred->any()) {
    doc["vertex_height_uncertainty"] = inferred->height_uncertainty;
    doc["inferred"] = inferredJson(*inferred);
  }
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
  return dumpJson(polylinesJson(terrain));
}

}  // namespace footholds::pipeline
