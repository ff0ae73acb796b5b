// footholds-report.so: the image renderers (OpenCV), which the cloud module loads only when a
// run writes images (pipeline/report_dispatch.cpp).
#include "pipeline/report_backend.h"

extern "C" __attribute__((visibility("default"))) const footholds::pipeline::detail::ReportBackend*
footholds_report_module() {
  return footholds_report_backend();
}
