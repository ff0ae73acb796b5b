// End-to-end benchmark of `footholds run` (the pipeline library, as the CLI calls it): on the
// real clouds and a 300k-point synthetic one, each stage's median time (the footholds.json
// timings) as a ratio to the load time, all measured in this run.
//   run_benchmark [--real DIR] [--reps N] [--quick]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "datasets/scenes.h"
#include "pipeline/run.h"

namespace {

using footholds::perception::Vec3;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace footholds;
  std::string real = FOOTHOLDS_REAL_DATA;
  int reps = 5;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--real") && i + 1 < argc)
      real = argv[++i];
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc)
      reps = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true, reps = 1;
    else {
      std::fprintf(stderr, "usage: run_benchmark [--real DIR] [--reps N] [--quick]\n");
      return 2;
    }
  }
  struct Case {
    const char* name;
    pipeline::RunRequest req;
  };
  auto request = [](std::string cloud, Vec3 com, Vec3 vel, std::optional<Vec3> origin) {
    pipeline::RunRequest r;
    r.cloud = std::move(cloud), r.com = com, r.vel = vel, r.sensor_origin = origin;
    return r;
  };
  std::vector<Case> cases = {
      {"ori_stairs", request(real + "/ori_entrance_stairs_06.pcd", {1.6, 0.85, 1.5}, {1.2, 0, 0},
                             Vec3{-0.029, -0.006, 0.988})},
      {"drc_tilted", request(real + "/drc_tilted_steps.pcd", {0.8, 0, 1.0}, {1.5, 0, 0},
                             Vec3{0.248, 0.012, 1.806})},
      {"drc_blocks", request(real + "/drc_cinder_blocks_close.pcd", {0.5, 0, 1.0}, {1.5, 0, 0},
                             Vec3{-0.029, -0.006, 0.088})},
      {"grid_stairs",
       request(real + "/quadruped_grid_stairs.pcd", {-0.2, 0, 0.3}, {1.0, 0, 0}, std::nullopt)},
      {"geb079_bt", request(real + "/freiburg_geb079.bt", {0, 0, 1.0}, {1.5, 0, 0}, std::nullopt)},
  };
  if (quick) {
    cases.resize(1);
  } else {
    const datasets::BenchmarkFrame b =
        datasets::writeBenchmarkFrame("/tmp/footholds_run_benchmark_synthetic.pcd");
    const auto d = b.direction;
    cases.push_back({"synthetic", request(b.path, {0, 0, 1.0}, {2.0 * d.first, 2.0 * d.second, 0},
                                          b.sensor_origin)});
  }
  std::printf("%-12s %8s %9s | %7s %7s %7s %8s %8s %7s | %9s %6s\n", "cloud", "points", "load[ms]",
              "filter", "octomap", "slice", "simplify", "capture", "report", "total[ms]", "feas.");
  for (const Case& c : cases) {
    std::vector<double> t[8];
    pipeline::RunResult last;
    for (int i = 0; i < reps; ++i) {
      last = pipeline::runPipeline(c.req);
      const auto& p = last.perception.timings;
      const double v[8] = {p.load_ms,        p.filter_ms,     p.octomap_ms,   p.slice_ms,
                           last.simplify_ms, last.capture_ms, last.report_ms, last.totalMs()};
      for (int k = 0; k < 8; ++k) t[k].push_back(v[k]);
    }
    const double load = std::max(median(t[0]), 1e-3);
    std::printf("%-12s %8zu %9.1f | %7.2f %7.2f %7.3f %8.3f %8.4f %7.2f | %9.1f %6d\n", c.name,
                last.perception.points, load, median(t[1]) / load, median(t[2]) / load,
                median(t[3]) / load, median(t[4]) / load, median(t[5]) / load, median(t[6]) / load,
                median(t[7]), last.feasibleCount());
  }
  std::printf("\nstage columns: median stage time / median load time (%d repetitions).\n", reps);
  return 0;
}
