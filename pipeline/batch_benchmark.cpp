// Batch throughput: 20 synthetic clouds (the generator's scenes at several yaws) run with 1
// and with 2 workers; prints runs per second and the speed-up, both measured in this run.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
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
  // 1 worker, then 2 as threads of this process and as processes; the CPU time (user, system)
  // against the wall time says whether the workers ran or waited.
  struct Mode {
    const char* name;
    int jobs;
    bool processes;
    double wall = 0, user = 0, sys = 0;
  } modes[] = {{"1 worker", 1, false}, {"2 threads", 2, false}, {"2 processes", 2, true}};
  auto cpu = [] {
    rusage self{}, kids{};
    ::getrusage(RUSAGE_SELF, &self);
    ::getrusage(RUSAGE_CHILDREN, &kids);
    auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
    return std::make_pair(s(self.ru_utime) + s(kids.ru_utime), s(self.ru_stime) + s(kids.ru_stime));
  };
  // Each mode twice, in turn, the faster kept: the first batch in a process also pays for
  // growing its heap, which would flatter the modes after it.
  for (int rep = 0; rep < 2; ++rep)
    for (Mode& m : modes) {
      pipeline::BatchOptions opt;
      opt.out = dir + "/out-" + std::to_string(m.jobs) + (m.processes ? "p" : "t");
      opt.jobs = m.jobs;
      opt.processes = m.processes;
      opt.quiet = true;
      const auto c0 = cpu();
      const auto t0 = std::chrono::steady_clock::now();
      const pipeline::BatchSummary s = pipeline::runBatch(rows, opt, std::cerr);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto c1 = cpu();
      if (rep == 0 || wall < m.wall)
        m.wall = wall, m.user = c1.first - c0.first, m.sys = c1.second - c0.second;
      if (s.failed) std::fprintf(stderr, "batch_benchmark: %d runs failed\n", s.failed);
    }
  // The machine's own ceiling: the 1-worker batch twice at once, as two independent processes
  // (nothing shared but the machine): twice the work in this wall time.
  double both = 0;
  {
    const auto t0 = std::chrono::steady_clock::now();
    pid_t kids[2];
    for (int k = 0; k < 2; ++k) {
      kids[k] = ::fork();
      if (kids[k] == 0) {
        pipeline::BatchOptions opt;
        opt.out = dir + "/ceiling" + std::to_string(k);
        opt.jobs = 1;
        opt.quiet = true;
        (void)pipeline::runBatch(rows, opt, std::cerr);
        std::_Exit(0);
      }
    }
    for (pid_t k : kids) ::waitpid(k, nullptr, 0);
    both = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::printf("%d synthetic clouds (images on):\n", n);
  for (const Mode& m : modes)
    std::printf(
        "  %-12s %6.2f s  %5.1f runs/s  speed-up %.2fx  CPU %.0f%% (user %.2f s, system %.2f s)\n",
        m.name, m.wall, n / m.wall, modes[0].wall / m.wall, 100.0 * (m.user + m.sys) / m.wall,
        m.user, m.sys);
  std::printf("  %-12s %6.2f s for twice the work: the machine's ceiling for 2 workers %.2fx\n",
              "2 x 1 worker", both, 2.0 * modes[0].wall / both);
  double load[3] = {0, 0, 0};
  if (::getloadavg(load, 3) > 0)
    std::printf("machine load average: %.2f %.2f %.2f\n", load[0], load[1], load[2]);
  return 0;
}
