// Internal: the image renderers behind report.h. They need OpenCV, which costs a process
// some 15 ms to load (docs/ARCHITECTURE.md, "Start-up"), so the cloud module loads them only
// when a run writes images, from the module footholds-report.so (report_dispatch.cpp); a
// program linked with the pipeline library has them linked in.
#pragma once

#include "pipeline/report.h"

namespace footholds::pipeline::detail {

/// Changes whenever ReportBackend or the types it passes change.
inline constexpr int kReportAbi = 1;

struct ReportBackend {
  int abi;
  void (*threads)(int);
  Image (*side)(const RunResult&, const ReportOptions&);
  Image (*top)(const RunResult&, const ReportOptions&);
  Image (*atlas)(const Atlas&, const ReportOptions&);
  Image (*polar)(const Atlas&, const ReportOptions&);
};

}  // namespace footholds::pipeline::detail

/// The OpenCV renderers (report.cpp).
extern "C" const footholds::pipeline::detail::ReportBackend* footholds_report_backend();
