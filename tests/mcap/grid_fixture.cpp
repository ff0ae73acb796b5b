// Writes an MCAP holding one atlas GridMap of a non-square raster whose cell (col, row) of
// layer L holds 1000 L + 100 row + col (check_mcap.js --grid-formula W,H checks grid_map's
// index conventions on it): mcap_grid_fixture OUT.mcap W H
#include <cstdlib>
#include <iostream>
#include <string>

#include "pipeline/atlas.h"
#include "pipeline/mcap_output.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: mcap_grid_fixture OUT.mcap W H\n";
    return 2;
  }
  using namespace footholds::pipeline;
  const int w = std::atoi(argv[2]), h = std::atoi(argv[3]);
  Atlas a;
  AtlasRaster& r = a.raster;
  r.width = w;
  r.height = h;
  r.resolution = 0.05;
  r.origin_x = 1.0;
  r.origin_y = -2.0;
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  r.min_speed.resize(n);
  r.max_speed.resize(n);
  r.directions.resize(n);
  r.elevation.resize(n);
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      const std::size_t k = r.index(col, row);
      r.min_speed[k] = static_cast<float>(100 * row + col);
      r.max_speed[k] = static_cast<float>(1000 + 100 * row + col);
      r.directions[k] = static_cast<std::uint16_t>(2000 + 100 * row + col);
      r.elevation[k] = static_cast<float>(3000 + 100 * row + col);
    }
  }
  AtlasRequest req;
  McapOutput out(argv[1]);
  out.addAtlas(req, a);
  out.write();
  return 0;
}
