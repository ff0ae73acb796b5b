// Image reports of a run (OpenCV, included only in report.cpp):
// - the side view of the push plane, as the paper's Fig. 10: terrain polylines, the CoM with
//   its velocity, feasible footholds red and infeasible blue, the CoM paths of the feasible
//   ones (the solver's parabolas, paper eq. (15)), the com_height band, metric axes, a legend
//   and a title line;
// - the top view: the mapped area coloured by height, the push line and the footholds.
#pragma once

#include "pipeline/run.h"

namespace footholds::pipeline {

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

}  // namespace footholds::pipeline
