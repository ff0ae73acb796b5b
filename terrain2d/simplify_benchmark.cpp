// Simplification time per sample for runs of 100, 1,000 and 10,000 samples (a noisy
// staircase with sine bumps, 1 cm spacing, tolerance 1 cm): CGAL's Polyline_simplification_2
// (the library's simplifyRun) against a plain recursive Douglas-Peucker written here as the
// baseline. Prints the ratio CGAL / Douglas-Peucker, both measured in this run.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "terrain2d/simplify.h"

namespace {

using footholds::capture::Point2;

std::vector<Point2> profile(int n) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> noise(-0.003, 0.003);
  std::vector<Point2> run;
  for (int i = 0; i < n; ++i) {
    const double s = 0.01 * i;
    run.push_back({s, 0.15 * std::floor(s / 0.3) + 0.02 * std::sin(3.0 * s) + noise(rng)});
  }
  return run;
}

/// The baseline: Douglas-Peucker, keeping a vertex when its distance to the chord exceeds tol.
void douglasPeucker(const std::vector<Point2>& p, std::size_t i, std::size_t j, double tol,
                    std::vector<char>& keep) {
  if (j <= i + 1) return;
  const double ex = p[j].x - p[i].x, ez = p[j].z - p[i].z, l2 = ex * ex + ez * ez;
  double worst = -1.0;
  std::size_t at = i;
  for (std::size_t k = i + 1; k < j; ++k) {
    double t = l2 > 0 ? ((p[k].x - p[i].x) * ex + (p[k].z - p[i].z) * ez) / l2 : 0.0;
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const double d = std::hypot(p[k].x - p[i].x - t * ex, p[k].z - p[i].z - t * ez);
    if (d > worst) worst = d, at = k;
  }
  if (worst > tol) {
    keep[at] = 1;
    douglasPeucker(p, i, at, tol, keep);
    douglasPeucker(p, at, j, tol, keep);
  }
}

std::vector<Point2> dp(const std::vector<Point2>& p, double tol) {
  std::vector<char> keep(p.size(), 0);
  keep.front() = keep.back() = 1;
  douglasPeucker(p, 0, p.size() - 1, tol, keep);
  std::vector<Point2> out;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (keep[k]) out.push_back(p[k]);
  return out;
}

void BM_Cgal(benchmark::State& st) {
  const auto run = profile(static_cast<int>(st.range(0)));
  footholds::terrain2d::SimplifyOptions opt;
  std::size_t v = 0;
  for (auto _ : st) {
    const auto poly = footholds::terrain2d::simplifyRun(run, opt);
    v = poly.size();
    benchmark::DoNotOptimize(poly.data());
  }
  st.counters["vertices"] = static_cast<double>(v);
  st.counters["per_sample"] = benchmark::Counter(
      static_cast<double>(run.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_DouglasPeucker(benchmark::State& st) {
  const auto run = profile(static_cast<int>(st.range(0)));
  std::size_t v = 0;
  for (auto _ : st) {
    const auto poly = dp(run, 0.01);
    v = poly.size();
    benchmark::DoNotOptimize(poly.data());
  }
  st.counters["vertices"] = static_cast<double>(v);
  st.counters["per_sample"] = benchmark::Counter(
      static_cast<double>(run.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_Cgal)->Arg(100)->Arg(1000)->Arg(10000);
BENCHMARK(BM_DouglasPeucker)->Arg(100)->Arg(1000)->Arg(10000);

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        t_[r.benchmark_name()] = r.real_accumulated_time / static_cast<double>(r.iterations);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%8s %16s %16s %12s\n", "samples", "cgal[ns/sample]", "dp[ns/sample]",
                "cgal/dp");
    for (int n : {100, 1000, 10000}) {
      const std::string c = "BM_Cgal/" + std::to_string(n);
      const std::string d = "BM_DouglasPeucker/" + std::to_string(n);
      if (!t_.count(c) || !t_.count(d)) continue;
      std::printf("%8d %16.1f %16.1f %11.1fx\n", n, t_[c] * 1e9 / n, t_[d] * 1e9 / n, t_[c] / t_[d]);
    }
  }

 private:
  std::map<std::string, double> t_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
