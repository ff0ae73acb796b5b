// `footholds verify`'s cost: the replay of one candidate in DART against the budget of 1 s,
// and against one capture enumeration of the same problem (the baseline, measured in the same
// run). Problems: the bundled Fig. 9 terrain (no swing) and stairs up with a 0.1 s swing.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

#include "pipeline/capture_io.h"
#include "sim/verify.h"

namespace footholds::sim {
namespace {

struct Case {
  const char* name;
  const char* file;
};
const Case kCases[] = {{"Fig9", "fig9_uneven.json"}, {"StairsUpSwing", "stairs_up_swing.json"}};

std::string path(const Case& c) { return std::string(FOOTHOLDS_DATASETS) + "/capture/" + c.file; }

void BM_Enumerate(benchmark::State& st, const Case* c) {
  const pipeline::CaptureProblem problem = pipeline::loadCaptureProblem(path(*c));
  for (auto _ : st) {
    const pipeline::CaptureReport r = pipeline::solveCaptureProblem(problem, {});
    benchmark::DoNotOptimize(r.candidates.data());
  }
}

void BM_VerifyOne(benchmark::State& st, const Case* c) {
  const VerifyInput in = loadVerifyInput(path(*c));
  const std::vector<long> k = selectCandidates(in, Selection::kChosen, std::nullopt);
  if (k.empty()) {
    st.SkipWithError("no chosen candidate");
    return;
  }
  const VerifyCandidate& v = in.candidates[static_cast<std::size_t>(k[0])];
  bool captured = false;
  for (auto _ : st) {
    const Result r = replay(in.terrain, in.gravity, in.friction, stepOf(in, v));
    captured = r.captured;
    benchmark::DoNotOptimize(r.film.data());
  }
  st.counters["captured"] = captured ? 1 : 0;
}

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        seconds_[r.benchmark_name()] = r.real_accumulated_time / static_cast<double>(r.iterations);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-14s %14s %14s %16s %14s\n", "problem", "enumerate[ms]", "verify[ms]",
                "verify/enumerate", "of 1 s budget");
    for (const Case& c : kCases) {
      const std::string e = std::string("Enumerate/") + c.name,
                        v = std::string("VerifyOne/") + c.name;
      if (!seconds_.count(e) || !seconds_.count(v)) continue;
      std::printf("%-14s %14.3f %14.1f %15.0fx %13.2fx\n", c.name, seconds_[e] * 1e3,
                  seconds_[v] * 1e3, seconds_[v] / seconds_[e], seconds_[v] / 1.0);
    }
  }

 private:
  std::map<std::string, double> seconds_;
};

}  // namespace
}  // namespace footholds::sim

int main(int argc, char** argv) {
  using namespace footholds::sim;
  for (const Case& c : kCases) {
    benchmark::RegisterBenchmark((std::string("Enumerate/") + c.name).c_str(), BM_Enumerate, &c);
    benchmark::RegisterBenchmark((std::string("VerifyOne/") + c.name).c_str(), BM_VerifyOne, &c)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
}
