// The footholds.terrain/1 document (`footholds terrain`): polylines in the capture problem's
// `terrain` format.
#pragma once

#include <string>

#include "capture/types.h"
#include "terrain2d/simplify.h"

namespace footholds::pipeline {

/// With `uncertainty` (the terrain's shape), also `vertex_uncertainty`; with inferred ground
/// (`inferred` of a bridged profile), also `vertex_height_uncertainty` and `inferred`.
std::string terrainJson(const capture::Terrain& terrain, double tolerance,
                        const terrain2d::SimplifyStats& stats,
                        const capture::VertexUncertainty& uncertainty = {},
                        const terrain2d::InferredTerrain* inferred = nullptr);

/// The `terrain` value alone, as JSON text (for embedding in other documents).
std::string terrainArrayJson(const capture::Terrain& terrain);

}  // namespace footholds::pipeline
