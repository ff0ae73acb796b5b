// report.h's renderers, from the OpenCV backend (report_backend.h). Compiled twice: into the
// pipeline library, where the backend is linked in (report.cpp), and with
// FOOTHOLDS_REPORT_MODULE into the CLI's cloud module, where it is loaded on first use from
// footholds-report.so beside that module: a run without images loads no OpenCV.
#include <atomic>
#include <mutex>
#include <string>

#include "common/error.h"
#include "pipeline/report_backend.h"

#ifdef FOOTHOLDS_REPORT_MODULE
#include <dlfcn.h>
#endif

namespace footholds::pipeline {
namespace {

std::atomic<int> g_threads{0};

#ifdef FOOTHOLDS_REPORT_MODULE
const detail::ReportBackend* loadBackend() {
  Dl_info self{};
  if (::dladdr(reinterpret_cast<void*>(&loadBackend), &self) == 0 || !self.dli_fname)
    throw Error(ErrorKind::kInternal, "cannot locate the cloud module to find footholds-report.so");
  std::string path = self.dli_fname;
  path = path.substr(0, path.find_last_of('/') + 1) + "footholds-report.so";
  void* module = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!module) {
    const char* e = ::dlerror();
    std::string why = e ? e : "unknown error";
    for (char& c : why)
      if (c == '\n') c = ' ';
    throw Error(ErrorKind::kInternal, "cannot load the image module " + path + ": " + why +
                                          " (reinstall footholds, or run with --no-images)");
  }
  using Entry = const detail::ReportBackend* (*)();
  const auto entry = reinterpret_cast<Entry>(::dlsym(module, "footholds_report_module"));
  const detail::ReportBackend* b = entry ? entry() : nullptr;
  if (!b || b->abi != detail::kReportAbi)
    throw Error(ErrorKind::kInternal,
                "the image module " + path + " does not match this footholds: reinstall footholds");
  return b;
}
#else
const detail::ReportBackend* loadBackend() { return footholds_report_backend(); }
#endif

std::atomic<const detail::ReportBackend*> g_loaded{nullptr};

/// The backend, loaded once (a failed load is retried, and fails the same way, next time).
const detail::ReportBackend& backend() {
  if (const detail::ReportBackend* b = g_loaded.load()) return *b;
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!g_loaded.load()) {
    const detail::ReportBackend* b = loadBackend();
    // OpenCV's own thread count unless one was set (setting it starts its thread pool).
    if (g_threads.load() != 0) b->threads(g_threads.load());
    g_loaded = b;
  }
  return *g_loaded.load();
}

}  // namespace

void setImageThreads(int threads) {
  g_threads = threads;
  if (const detail::ReportBackend* b = g_loaded.load()) {
    b->threads(threads);
  } else {
#ifndef FOOTHOLDS_REPORT_MODULE
    (void)backend();  // linked in: loading it applies the count
#endif
  }
}

Image renderSideView(const RunResult& r, const ReportOptions& opt) {
  return backend().side(r, opt);
}
Image renderTopView(const RunResult& r, const ReportOptions& opt) { return backend().top(r, opt); }
Image renderAtlasView(const Atlas& a, const ReportOptions& opt) { return backend().atlas(a, opt); }
Image renderPolarView(const Atlas& a, const ReportOptions& opt) { return backend().polar(a, opt); }

}  // namespace footholds::pipeline
