// Batch throughput: 20 synthetic clouds (the generator's scenes at several yaws) run with 1
// and with 2 workers; prints runs per second and the speed-up, both measured in this run.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/scenes.h"
#include "pipeline/batch.h"

int main(int argc, char** argv) {
  using namespace footholds;
  const int n = argc > 1 ? std::max(2, std::atoi(argv[1])) : 20;
  const std::string dir = "/tmp/footholds_batch_benchmark";
  std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  std::ostringstream manifest;
  manifest << "cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z,origin_x,origin_y,origin_z\n";
  const auto& names = datasets::sceneNames();
  for (int i = 0; i < n; ++i) {
    const datasets::Scene scene =
        datasets::makeScene(names[static_cast<std::size_t>(i) % names.size()]);
    datasets::DepthCamera cam;
    cam.width = 320, cam.height = 240, cam.seed = static_cast<unsigned>(i + 1);
    const datasets::Placement place{17.0 * i, 0.1 * i, 0.0};
    const std::string pcd = dir + "/scene" + std::to_string(i) + ".pcd";
    perception::savePcd(perception::PointCloud(datasets::renderDepth(scene, cam, place)), pcd);
    const perception::Vec3 com = place.toWorld(0, 0, scene.com_height),
                           o = place.toWorld(cam.x, cam.y, cam.z);
    const auto d = place.direction();
    manifest << pcd << ',' << com.x << ',' << com.y << ',' << com.z << ',' << 1.5 * d.first << ','
             << 1.5 * d.second << ",0," << o.x << ',' << o.y << ',' << o.z << '\n';
  }
  const auto rows = pipeline::parseManifest(manifest.str(), "benchmark", "/");
  double t[3] = {0, 0, 0};
  for (int jobs : {1, 2}) {
    pipeline::BatchOptions opt;
    opt.out = dir + "/out" + std::to_string(jobs);
    opt.jobs = jobs;
    opt.quiet = true;
    const auto t0 = std::chrono::steady_clock::now();
    const pipeline::BatchSummary s = pipeline::runBatch(rows, opt, std::cerr);
    t[jobs] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s.failed) std::fprintf(stderr, "batch_benchmark: %d runs failed\n", s.failed);
  }
  std::printf(
      "%d synthetic clouds: 1 worker %.2f s (%.1f runs/s), 2 workers %.2f s (%.1f runs/s): "
      "speed-up %.2fx\n",
      n, t[1], n / t[1], t[2], n / t[2], t[1] / t[2]);
  return 0;
}
