// Image reports of a run (OpenCV, included only in report.cpp):
// - the side view of the push plane, as the paper's Fig. 10: terrain polylines, the CoM with
//   its velocity, feasible footholds red and infeasible blue, the CoM paths of the feasible
//   ones (the solver's parabolas, paper eq. (15)), the com_height band, metric axes, a legend
//   and a title line;
// - the top view: the mapped area coloured by height, the push line and the footholds.
#pragma once

#include <cstdint>
#include <vector>

#include "pipeline/run.h"

namespace footholds::pipeline {

struct Atlas;

/// Colours (B, G, R) of the footholds in both images, exact in the PNG.
inline constexpr unsigned char kFeasibleBgr[3] = {0, 0, 255};
inline constexpr unsigned char kInfeasibleBgr[3] = {255, 0, 0};

/// Threads OpenCV may use inside one image (process-wide; 0 = its default). A batch sets 1:
/// its workers are the parallelism.
void setImageThreads(int threads);

/// The side view: u = u0 + k s, v = v0 - k z (plane coordinates).
Image renderSideView(const RunResult& r, const ReportOptions& opt);

/// The top view: u = u0 + k x, v = v0 - k y (world coordinates).
Image renderTopView(const RunResult& r, const ReportOptions& opt);

/// atlas.png: the top view of an atlas: the mapped area in grey by height, every raster cell
/// with a feasible foothold coloured by its speed band (the fastest push it captures), the
/// push directions and the CoM. u = u0 + k x, v = v0 - k y (world coordinates).
Image renderAtlasView(const Atlas& atlas, const ReportOptions& opt);

/// polar.png: every push of the atlas as a sector (angle = its direction, radius = its speed),
/// red when at least one foothold is feasible, pale blue otherwise; the legend and, per speed,
/// how many directions are captured beside it. A push's point: u = u0 + k v cos(angle),
/// v = v0 - k v sin(angle).
Image renderPolarView(const Atlas& atlas, const ReportOptions& opt);

/// A 16-bit greyscale PNG (libpng), `cells` row by row from the top.
std::vector<unsigned char> encodeGray16(int width, int height,
                                        const std::vector<std::uint16_t>& cells);

}  // namespace footholds::pipeline
