// Benchmark of `footholds atlas` (the pipeline library, as the CLI calls it): an atlas of
// 36 directions x 10 speeds as a ratio to one `run` on the same cloud, images off in both,
// both measured in this run (median of the repetitions); then the atlas's stages, each as a
// ratio to that run, and writing its files (atlas.json, raster, PLY) likewise. Then the same
// as commands, as a user runs them: `footholds atlas ... --no-images` against `footholds run
// ... --no-images`, wall time of each process (start-up, loading and writing included).
// Then a 2-step atlas (capture/steps.h) of 16 directions x 10 speeds against the one-step
// atlas of the same pushes (--steps: that alone).
//   atlas_benchmark [--reps N] [--quick] [--steps]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "datasets/scenes.h"
#include "perception/point_cloud.h"
#include "pipeline/atlas.h"
#include "pipeline/run.h"

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace footholds;
  int reps = 5;
  bool quick = false, steps_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--quick")) {
      quick = true, reps = 1;
    } else if (!std::strcmp(argv[i], "--steps")) {
      steps_only = true;
    } else {
      std::fprintf(stderr, "usage: atlas_benchmark [--reps N] [--quick] [--steps]\n");
      return 2;
    }
  }
  struct Case {
    std::string name, cloud;
    perception::Vec3 com;
    std::optional<perception::Vec3> origin;
  };
  std::vector<Case> cases = {{"ori_stairs",
                              std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd",
                              {1.6, 0.85, 1.5},
                              perception::Vec3{-0.029, -0.006, 0.988}}};
  if (!quick && !steps_only) {
    // The 300k-point frame of run_benchmark: stairs seen by a depth camera.
    const datasets::BenchmarkFrame b =
        datasets::writeBenchmarkFrame("/tmp/footholds_atlas_benchmark_synthetic.pcd");
    cases.push_back({"synthetic", b.path, {0, 0, 1.0}, b.sensor_origin});
  }
  const int ndir = quick ? 8 : 36, nspeed = quick ? 3 : 10;
  if (!steps_only) {
    std::printf("atlas of %d directions x %d speeds vs one run (images off), median of %d\n\n",
                ndir, nspeed, reps);
    std::printf("%-11s %8s %9s %9s %7s | %6s %6s %7s %6s %6s %8s %7s %6s | %6s\n", "cloud",
                "points", "run[ms]", "atlas[ms]", "ratio", "load", "frame", "filter", "octo",
                "slice", "simplify", "capture", "raster", "write");
  }
  for (const Case& c : cases) {
    if (steps_only) break;
    pipeline::AtlasRequest areq;
    areq.cloud = c.cloud;
    areq.com = c.com;
    areq.sensor_origin = c.origin;
    areq.directions = pipeline::evenDirections(ndir);
    for (int i = 0; i < nspeed; ++i) areq.speeds.push_back(0.4 + 0.2 * i);
    areq.config.report.images = false;
    pipeline::RunRequest rreq;
    rreq.cloud = c.cloud;
    rreq.com = c.com;
    rreq.sensor_origin = c.origin;
    rreq.vel = {areq.speeds[static_cast<std::size_t>(nspeed / 2)], 0.0, 0.0};
    rreq.config.report.images = false;
    std::vector<double> run, atlas, st[9], write;
    std::size_t points = 0;
    for (int i = 0; i < reps; ++i) {
      auto t0 = Clock::now();
      const pipeline::RunResult r = pipeline::runPipeline(rreq);
      run.push_back(msSince(t0));
      t0 = Clock::now();
      const pipeline::Atlas a = pipeline::buildAtlas(areq);
      atlas.push_back(msSince(t0));
      points = a.perception.points;
      double slice = 0.0;
      for (const pipeline::AtlasDirection& d : a.directions) slice += d.slice.slice_ms;
      const auto& p = a.perception.timings;
      const double v[9] = {p.load_ms,     p.frame_ms,   p.filter_ms, p.octomap_ms, slice,
                           a.simplify_ms, a.capture_ms, a.raster_ms, 0.0};
      for (int k = 0; k < 9; ++k) st[k].push_back(v[k]);
      t0 = Clock::now();
      const std::string j = pipeline::atlasJson(areq, a), h = pipeline::rasterJson(a),
                        ply = pipeline::atlasPly(a);
      write.push_back(msSince(t0));
      if (j.empty() || h.empty() || ply.empty()) return 1;
    }
    const double base = median(run);
    std::printf(
        "%-11s %8zu %9.1f %9.1f %6.2fx | %6.2f %6.2f %7.2f %6.2f %6.2f %8.2f %7.2f %6.2f | %6.2f\n",
        c.name.c_str(), points, base, median(atlas), median(atlas) / base, median(st[0]) / base,
        median(st[1]) / base, median(st[2]) / base, median(st[3]) / base, median(st[4]) / base,
        median(st[5]) / base, median(st[6]) / base, median(st[7]) / base, median(write) / base);
  }
  if (!steps_only)
    std::printf(
        "\nratio: atlas / run (target <= 3x). Stage columns: the atlas's stage / one run; write: "
        "atlas.json + raster.json + atlas.ply, in memory (PNG layers not included) / one run.\n");
  {
    // N-step capture (capture/steps.h): a 2-step atlas of 16 directions x 10 speeds on the
    // bundled stairs against the one-step atlas of the same pushes (a 0.25 s swing in both),
    // both measured here.
    const Case& c = cases.front();
    pipeline::AtlasRequest one;
    one.cloud = c.cloud;
    one.com = c.com;
    one.sensor_origin = c.origin;
    one.directions = pipeline::evenDirections(quick ? 4 : 16);
    for (int i = 0; i < (quick ? 3 : 10); ++i) one.speeds.push_back(0.2 + 0.2 * i);
    one.config.report.images = false;
    one.config.capture.swing.enabled = true;
    one.config.capture.swing.time = 0.25;
    pipeline::AtlasRequest two = one;
    two.config.capture.max_steps = 2;
    std::vector<double> t1, t2;
    std::size_t pairs = 0;
    int stopped[3] = {0, 0, 0};
    for (int i = 0; i < reps; ++i) {
      auto t0 = Clock::now();
      const pipeline::Atlas a1 = pipeline::buildAtlas(one);
      t1.push_back(msSince(t0));
      t0 = Clock::now();
      const pipeline::Atlas a2 = pipeline::buildAtlas(two);
      t2.push_back(msSince(t0));
      pairs = a2.step_pairs;
      stopped[0] = stopped[1] = stopped[2] = 0;
      for (const pipeline::AtlasPush& p : a2.pushes) ++stopped[std::min(p.min_steps, 2)];
    }
    std::printf(
        "\n%s: a 2-step atlas of %zu directions x %zu speeds (swing 0.25 s) %.1f ms, the one-step "
        "atlas %.1f ms: %.2fx (target <= 10x); %zu pairs of footholds examined; pushes stopped "
        "in 1 step %d, in 2 %d, not within 2 %d\n",
        c.name.c_str(), one.directions.size(), one.speeds.size(), median(t2), median(t1),
        median(t2) / median(t1), pairs, stopped[1], stopped[2], stopped[0]);
  }
  if (quick || steps_only) return 0;
  // The commands, each process timed whole.
  std::printf("\nas commands (wall time of each process, median of %d):\n", reps);
  std::printf("%-11s %9s %9s %7s\n", "cloud", "run[ms]", "atlas[ms]", "ratio");
  for (const Case& c : cases) {
    char com[96], origin[112] = "";
    std::snprintf(com, sizeof com, " --com %.17g,%.17g,%.17g", c.com.x, c.com.y, c.com.z);
    if (c.origin)
      std::snprintf(origin, sizeof origin, " --sensor-origin %.17g,%.17g,%.17g", c.origin->x,
                    c.origin->y, c.origin->z);
    const std::string cli = std::string(FOOTHOLDS_CLI) + " ";
    const std::string tail = com + std::string(origin) + " --no-images -q --out " +
                             "/tmp/footholds_atlas_benchmark_out >/dev/null 2>&1";
    const std::string run = cli + "run " + c.cloud + " --vel 1.2,0,0" + tail;
    const std::string atlas =
        cli + "atlas " + c.cloud + " --directions 36 --speeds 0.4:2.2:0.2" + tail;
    std::vector<double> tr, ta;
    for (int i = 0; i < reps; ++i) {
      auto t0 = Clock::now();
      if (std::system(run.c_str()) != 0) return 1;
      tr.push_back(msSince(t0));
      t0 = Clock::now();
      if (std::system(atlas.c_str()) != 0) return 1;
      ta.push_back(msSince(t0));
    }
    std::printf("%-11s %9.1f %9.1f %6.2fx\n", c.name.c_str(), median(tr), median(ta),
                median(ta) / median(tr));
  }
  return 0;
}
