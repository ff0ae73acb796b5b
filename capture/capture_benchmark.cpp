// Enumeration benchmark (paper Algorithm 3), exact vs shooting, at resolution 0.01, on:
//   Fig9     the paper's Fig. 9 problem (datasets/capture/fig9_uneven.json: its state and
//            uneven terrain of two polylines with risers);
//   Flat2m   the Fig. 9 state over a flat 2 m segment;
//   Stairs   a 7-step staircase;
//   Ridged1k, Ridged   1,000- and 10,000-segment ridged terrains.
// All limits of the default robot profile are checked. Also the terrain index's build on each
// terrain. After the runs it prints, for each terrain, the per-candidate cost, the ratio
// shooting / exact, and the index build as a ratio to one exact enumeration, all measured in
// this run.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "capture/enumerate.h"

namespace footholds::capture {
namespace {

struct Scene {
  const char* name;
  State state;
  Terrain terrain;
};

Terrain flat2m() { return {{{1.0, 0.0}, {3.0, 0.0}}}; }

Terrain stairs7() {
  Polyline p{{-0.5, 0.0}, {0.2, 0.0}};
  double x = 0.2, z = 0.0;
  for (int i = 0; i < 7; ++i) {
    z += 0.15;
    p.push_back({x, z});  // riser
    x += 0.28;
    p.push_back({x, z});  // tread
  }
  return {p};
}

Terrain ridged(int n) {
  Polyline p;
  for (int i = 0; i <= n; ++i) p.push_back({-1.0 + 20.0 / n * i, (i % 2) ? 0.01 : 0.0});
  return {p};
}

/// datasets/capture/fig9_uneven.json (the benchmark links the core alone: no JSON reader).
Terrain fig9Uneven() {
  return {{{0.6, 0.0}, {1.16, 0.0}, {1.16, 0.08}, {1.27, 0.08}, {1.33, 0.02}},
          {{1.36, -0.06}, {1.52, -0.06}, {1.52, 0.04}, {1.70, 0.10}}};
}

const std::vector<Scene>& scenes() {
  static const std::vector<Scene> s = {
      {"Fig9", {1.0, 0.8, 1.0, -0.4}, fig9Uneven()},
      {"Flat2m", {1.0, 0.8, 1.0, -0.4}, flat2m()},
      {"Stairs", {0.0, 1.0, 2.0, 0.0}, stairs7()},
      {"Ridged1k", {0.0, 1.0, 2.0, 0.0}, ridged(1000)},
      {"Ridged", {0.0, 1.0, 2.0, 0.0}, ridged(10000)},
  };
  return s;
}

CaptureOptions robotOptions(Method m) {
  CaptureOptions o;
  o.method = m;
  o.resolution = 0.01;
  o.limits = defaultRobotLimits();
  return o;
}

/// The swing cases: none, a fixed time, or the law (each candidate its own time).
enum class Swing { kNone, kFixed, kLaw };

void BM_Enumerate(benchmark::State& st, const Scene* scene, Method method, Swing swing) {
  const TerrainIndex terrain(scene->terrain);
  CaptureOptions opt = robotOptions(method);
  if (swing != Swing::kNone) {
    opt.swing.enabled = true;
    if (swing == Swing::kFixed) opt.swing.time = 0.3;
    if (swing == Swing::kLaw) opt.swing.min_time = 0.15, opt.swing.max_speed = 3.0;
  }
  std::vector<Candidate> out;
  enumerateCandidates(terrain, scene->state, opt, out);  // warm the buffer
  for (auto _ : st) {
    enumerateCandidates(terrain, scene->state, opt, out);
    benchmark::DoNotOptimize(out.data());
  }
  int feasible = 0;
  for (const Candidate& c : out) feasible += c.feasible();
  st.counters["candidates"] = static_cast<double>(out.size());
  st.counters["feasible"] = feasible;
  st.counters["per_candidate"] = benchmark::Counter(
      static_cast<double>(out.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_IndexBuild(benchmark::State& st, const Scene* scene) {
  for (auto _ : st) {
    const TerrainIndex terrain(scene->terrain);
    benchmark::DoNotOptimize(terrain.segments().data());
  }
  st.counters["segments"] = static_cast<double>(TerrainIndex(scene->terrain).segments().size());
}

/// Console output plus a closing table of ratios, measured in the same run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const auto it = r.counters.find("candidates");
      seconds_[r.benchmark_name()] = r.real_accumulated_time / static_cast<double>(r.iterations);
      if (it != r.counters.end()) candidates_[r.benchmark_name()] = it->second.value;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    // The swing's cost: enumeration with a swing (its fall integrated once, each candidate from
    // its own touchdown) against the instantaneous enumeration on the same terrain.
    std::printf("\n%-8s %12s %12s %12s %12s %12s\n", "terrain", "instant[us]", "fixed[us]",
                "law[us]", "fixed/inst", "law/inst");
    for (const Scene& s : scenes()) {
      const std::string e = std::string("Enumerate/") + s.name + "/exact";
      const std::string f = e + "/swing_fixed", l = e + "/swing_law";
      if (!seconds_.count(e) || !seconds_.count(f) || !seconds_.count(l)) continue;
      std::printf("%-8s %12.2f %12.2f %12.2f %11.2fx %11.2fx\n", s.name, seconds_[e] * 1e6,
                  seconds_[f] * 1e6, seconds_[l] * 1e6, seconds_[f] / seconds_[e],
                  seconds_[l] / seconds_[e]);
    }
    std::printf("\n%-8s %12s %12s %14s %14s %10s %10s %12s\n", "terrain", "exact[us]", "shoot[us]",
                "exact/cand[ns]", "shoot/cand[ns]", "shoot/exact", "index[us]", "index/exact");
    for (const Scene& s : scenes()) {
      const std::string e = std::string("Enumerate/") + s.name + "/exact";
      const std::string h = std::string("Enumerate/") + s.name + "/shooting";
      const std::string b = std::string("IndexBuild/") + s.name;
      if (!seconds_.count(e)) continue;
      const double te = seconds_[e];
      const double th = seconds_.count(h) ? seconds_[h] : NAN;
      const double tb = seconds_.count(b) ? seconds_[b] : NAN;
      std::printf("%-8s %12.2f %12.1f %14.1f %14.1f %10.0fx %10.2f %11.2fx\n", s.name, te * 1e6,
                  th * 1e6, te * 1e9 / std::max(1.0, candidates_[e]),
                  th * 1e9 / std::max(1.0, candidates_[h]), th / te, tb * 1e6, tb / te);
    }
  }

 private:
  std::map<std::string, double> seconds_, candidates_;
};

}  // namespace
}  // namespace footholds::capture

int main(int argc, char** argv) {
  using namespace footholds::capture;
  for (const Scene& s : scenes()) {
    benchmark::RegisterBenchmark((std::string("Enumerate/") + s.name + "/exact").c_str(),
                                 BM_Enumerate, &s, Method::kExact, Swing::kNone);
    benchmark::RegisterBenchmark(
        (std::string("Enumerate/") + s.name + "/exact/swing_fixed").c_str(), BM_Enumerate, &s,
        Method::kExact, Swing::kFixed);
    benchmark::RegisterBenchmark((std::string("Enumerate/") + s.name + "/exact/swing_law").c_str(),
                                 BM_Enumerate, &s, Method::kExact, Swing::kLaw);
    benchmark::RegisterBenchmark((std::string("Enumerate/") + s.name + "/shooting").c_str(),
                                 BM_Enumerate, &s, Method::kShooting, Swing::kNone)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("IndexBuild/") + s.name).c_str(), BM_IndexBuild, &s);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
