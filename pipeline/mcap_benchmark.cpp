// What `--mcap` adds to a run over the bundled ROS 2 walk (datasets/ros2/walk_zstd.mcap, every
// cloud, the robot's state from TF), both measured in this run:
//  - in one process (the library, as the CLI calls it): the runs of every message, against the
//    same runs plus their MCAP messages and the file's bytes (McapOutput), median of the reps;
//  - as a user runs it: `footholds run ... --no-images` against the same with `--mcap FILE`,
//    each a fresh process, the two interleaved, median of the reps.
// Prints each ratio (the target: at most 1.10).
//   mcap_benchmark [--reps N] [--quick]
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "perception/point_cloud.h"
#include "perception/recording_state.h"
#include "pipeline/mcap_output.h"
#include "pipeline/run.h"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The wall time of one fresh process [ms]; exits on failure.
double spawnMs(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto t0 = Clock::now();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) {
    std::fprintf(stderr, "mcap_benchmark: cannot start %s\n", argv[0]);
    std::exit(1);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  const double ms = msSince(t0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "mcap_benchmark: %s failed\n", args[0].c_str());
    std::exit(1);
  }
  return ms;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace footholds;
  int reps = 11;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--quick")) {
      reps = 1;
    } else {
      std::fprintf(stderr, "usage: mcap_benchmark [--reps N] [--quick]\n");
      return 2;
    }
  }
  const std::string walk = std::string(FOOTHOLDS_REAL_DATA) + "/../ros2/walk_zstd.mcap";
  const std::string topic = "/camera/points";
  const std::vector<perception::BagMessage> msgs = perception::listBagMessages(walk, topic);
  pipeline::RunRequest base;
  base.cloud = walk;
  base.config.report.images = false;
  base.keep_free_space = false;
  perception::RecordingFrames frames;
  frames.fixed_frame = "odom";
  frames.base_frame = "base_link";
  frames.com_offset = {0.05, 0.0, 0.5};
  frames.push_speed = 1.0;
  base.recording = frames;

  std::vector<double> plain, with;
  std::size_t bytes = 0, messages = 0;
  for (int r = 0; r < reps; ++r) {
    for (int pass = 0; pass < 2; ++pass) {
      const auto t0 = Clock::now();
      pipeline::McapOutput out;
      for (const perception::BagMessage& m : msgs) {
        pipeline::RunRequest req = base;
        req.bag = perception::BagQuery{topic, std::nullopt, m.index};
        const pipeline::RunResult res = pipeline::runPipeline(req);
        if (pass == 1) out.addRun(req, res);
      }
      if (pass == 1) {
        messages = out.messages();
        bytes = out.bytes().size();
      }
      (pass == 0 ? plain : with).push_back(msSince(t0));
    }
  }
  const double a = median(plain), b = median(with);
  std::printf("mcap_benchmark: the ROS 2 walk, %zu clouds, in one process (median of %d):\n",
              msgs.size(), reps);
  std::printf("  runs %.2f ms, runs + MCAP %.2f ms (%zu messages, %zu bytes): ratio %.3f\n", a, b,
              messages, bytes, b / a);

  const std::string dir = "/tmp/footholds_mcap_benchmark_" + std::to_string(::getpid());
  std::vector<std::string> run = {
      FOOTHOLDS_CLI, "run",          walk,        "--topic",      topic,        "--fixed-frame",
      "odom",        "--base-frame", "base_link", "--com-offset", "0.05,0,0.5", "--push-speed",
      "1.0",         "--no-images",  "-q",        "--out",        dir + "/out"};
  std::vector<std::string> run_mcap = run;
  run_mcap.insert(run_mcap.end(), {"--mcap", dir + "/walk.mcap"});
  std::vector<double> cli_plain, cli_with;
  spawnMs(run);  // warm the page cache and the modules
  for (int r = 0; r < reps; ++r) {
    cli_plain.push_back(spawnMs(run));
    cli_with.push_back(spawnMs(run_mcap));
  }
  const double c = median(cli_plain), d = median(cli_with);
  std::printf(
      "  as commands (fresh processes, interleaved, median of %d): run %.2f ms, "
      "run --mcap %.2f ms: ratio %.3f\n",
      reps, c, d, d / c);
  std::printf("  target: at most 1.10\n");
  const std::string rm = "rm -rf '" + dir + "'";
  return std::system(rm.c_str()) == 0 ? 0 : 1;
}
