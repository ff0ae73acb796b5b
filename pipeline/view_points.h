// The points a top view shows (report.png's topdown, atlas.png, atlas.html): internal to the
// pipeline (not an installed header).
#pragma once

#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "perception/perception.h"

namespace footholds::pipeline {

/// The cloud a top view shows: in the world frame, as the push line and the footholds drawn
/// over it (the cloud as loaded only when no world cloud was made).
inline const std::optional<perception::PointCloud>& viewCloud(
    const perception::PerceptionResult& p) {
  return p.world ? p.world : p.input;
}

/// Calls f(point) for each finite point of the views: the world cloud's, read a chunk at a
/// time (a large cloud is not copied), else the map's occupied voxel centres.
template <class F>
void forEachViewPoint(const perception::PerceptionResult& p, F&& f) {
  auto visit = [&f](const perception::Point3f* pts, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(pts[i].x) && std::isfinite(pts[i].y) && std::isfinite(pts[i].z)) f(pts[i]);
  };
  if (const std::optional<perception::PointCloud>& c = viewCloud(p)) {
    std::vector<perception::Point3f> chunk(4096);
    for (std::size_t from = 0, n; (n = c->copy(from, chunk.size(), chunk.data())) > 0; from += n)
      visit(chunk.data(), n);
  } else if (p.map) {
    const std::vector<perception::Point3f> centres = p.map->occupiedCenters();
    visit(centres.data(), centres.size());
  }
}

}  // namespace footholds::pipeline
