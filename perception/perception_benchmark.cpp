// Perception benchmark: on the real clouds and a 300k-point synthetic one, each stage's time
// as a ratio to the load time, and the speed-up of cropping over the naive approach (the
// whole voxelized cloud into the OctoMap with ray casting), checking that both give the same
// profile. Times are medians over repetitions, all measured in this run.
//   perception_benchmark [--real DIR] [--reps N] [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/error.h"
#include "datasets/scenes.h"
#include "perception/frames.h"
#include "perception/perception.h"

namespace {

using namespace footholds;
using perception::PerceptionOptions;
using perception::PushPlane;
using perception::Vec3;

struct Case {
  std::string name, path;
  Vec3 com, vel;
  std::optional<Vec3> origin;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double timeMs(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Timed {
  double load = 0, filter = 0, octomap = 0, slice = 0;
  [[nodiscard]] double total() const { return load + filter + octomap + slice; }
  terrain2d::HeightProfile profile;
  std::size_t fused = 0, points = 0;
};

Timed runOnce(const Case& c, const PerceptionOptions& opt) {
  Timed t;
  const PushPlane plane = PushPlane::make(c.com, c.vel);
  std::optional<perception::LoadedInput> in;
  t.load = timeMs([&] { in = perception::loadInput(c.path); });
  std::optional<perception::PointCloud> f;
  perception::PointCloud cropped;
  t.filter = timeMs([&] {
    f = perception::filterCloud(*in->cloud, plane, opt.filter, opt.slice, nullptr, {}, &cropped);
  });
  std::optional<perception::OccupancyMap> map;
  const perception::RayClip clip{&plane, &opt.filter, &opt.slice};
  t.octomap = timeMs([&] {
    map = perception::buildOccupancyMap(*f, c.origin, opt.octomap, nullptr,
                                        opt.filter.crop ? &clip : nullptr);
  });
  t.slice = timeMs(
      [&] { t.profile = perception::sliceProfile(*map, &cropped, plane, opt.filter, opt.slice); });
  t.fused = f->size();
  t.points = in->points;
  return t;
}

Timed medianRun(const Case& c, const PerceptionOptions& opt, int reps) {
  std::vector<double> l, fi, o, s;
  Timed last;
  for (int i = 0; i < reps; ++i) {
    last = runOnce(c, opt);
    l.push_back(last.load), fi.push_back(last.filter), o.push_back(last.octomap),
        s.push_back(last.slice);
  }
  last.load = median(l), last.filter = median(fi), last.octomap = median(o), last.slice = median(s);
  return last;
}

/// Largest height difference over the samples of two profiles, or -1 when their sample
/// positions differ. (Heights can differ by float rounding: PCL's voxel grid sums the points
/// of a leaf in an order that depends on the rest of the cloud.)
double profileDifference(const terrain2d::HeightProfile& a, const terrain2d::HeightProfile& b) {
  if (a.runs.size() != b.runs.size()) return -1.0;
  double d = 0.0;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    if (a.runs[i].size() != b.runs[i].size()) return -1.0;
    for (std::size_t j = 0; j < a.runs[i].size(); ++j) {
      if (a.runs[i][j].x != b.runs[i][j].x) return -1.0;
      d = std::max(d, std::fabs(a.runs[i][j].z - b.runs[i][j].z));
      if (std::getenv("BENCH_DEBUG") && a.runs[i][j].z != b.runs[i][j].z)
        std::fprintf(stderr, "  s %.3f crop %.5f naive %.5f\n", a.runs[i][j].x, a.runs[i][j].z,
                     b.runs[i][j].z);
    }
  }
  return d;
}

/// The cost of the frame, artefact and edge steps on one cloud (medians over reps), each
/// measured as the difference of the stage with the step on and off.
struct StepCosts {
  double load = 0, tilt = 0, level = 0, artefacts = 0, edges = 0, voxel = 0;
};

StepCosts stepCosts(const Case& c, int reps, const perception::FrameOptions& frame) {
  std::vector<double> l, t, lv, a, e, v;
  const PushPlane plane = PushPlane::make(c.com, c.vel);
  for (int i = 0; i < reps; ++i) {
    std::optional<perception::LoadedInput> in;
    l.push_back(timeMs([&] { in = perception::loadInput(c.path); }));
    perception::FrameInfo info;
    std::optional<perception::PointCloud> world;
    const double to_world = timeMs(
        [&] { world = perception::cloudToWorld(*in->cloud, frame, in->viewpoint, true, &info); });
    t.push_back(timeMs([&] { (void)perception::dominantPlaneTilt(*world); }));
    perception::FrameOptions lev;
    lev.level = true;
    lv.push_back(timeMs([&] {
      try {
        (void)perception::cloudToWorld(*in->cloud, lev, std::nullopt, true, &info);
      } catch (const Error&) {  // no dominant plane: the time to find that out
      }
    }));
    (void)to_world;
    const Vec3 origin = c.origin.value_or(Vec3{});
    auto filterMs = [&](const PerceptionOptions& o, perception::PointCloud* cropped) {
      return timeMs([&] {
        (void)perception::filterCloud(*world, plane, o.filter, o.slice, nullptr, origin, cropped);
      });
    };
    // (Outlier removal off in these: it is slower on more points, which would hide the
    // voxel grid's own cost.)
    PerceptionOptions on, no_fly, no_vox;
    for (PerceptionOptions* o : {&on, &no_fly, &no_vox}) o->filter.outlier_neighbors = 0;
    no_fly.filter.flying_pixels = false;
    no_vox.filter.voxel_size = 0.0;
    perception::PointCloud cropped;
    const double f_on = filterMs(on, &cropped);
    a.push_back(std::max(0.0, f_on - filterMs(no_fly, nullptr)));
    v.push_back(std::max(0.0, f_on - filterMs(no_vox, nullptr)));
    const perception::PointCloud f =
        perception::filterCloud(*world, plane, on.filter, on.slice, nullptr, origin);
    const perception::OccupancyMap map =
        perception::buildOccupancyMap(f, c.origin, on.octomap, nullptr, nullptr);
    PerceptionOptions no_edges;
    no_edges.slice.edges = false;
    const double s_on =
        timeMs([&] { (void)perception::sliceProfile(map, &cropped, plane, on.filter, on.slice); });
    const double s_off = timeMs([&] {
      (void)perception::sliceProfile(map, &cropped, plane, no_edges.filter, no_edges.slice);
    });
    e.push_back(std::max(0.0, s_on - s_off));
  }
  return {median(l), median(t), median(lv), median(a), median(e), median(v)};
}

}  // namespace

int main(int argc, char** argv) {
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
      std::fprintf(stderr, "usage: perception_benchmark [--real DIR] [--reps N] [--quick]\n");
      return 2;
    }
  }
  std::vector<Case> cases = {
      {"ori_stairs",
       real + "/ori_entrance_stairs_06.pcd",
       {1.6, 0.85, 1.5},
       {1, 0, 0},
       Vec3{-0.029, -0.006, 0.988}},
      {"drc_tilted",
       real + "/drc_tilted_steps.pcd",
       {0.8, 0.0, 1.0},
       {1, 0, 0},
       Vec3{0.248, 0.012, 1.806}},
      {"drc_blocks",
       real + "/drc_cinder_blocks_close.pcd",
       {0.5, 0.0, 1.0},
       {1, 0, 0},
       Vec3{-0.029, -0.006, 0.088}},
      {"grid_stairs",
       real + "/quadruped_grid_stairs.pcd",
       {-0.2, 0.0, 0.3},
       {1, 0, 0},
       std::nullopt},  // no sensor origin recorded: occupied-only in both modes
  };
  if (quick) {  // a smoke test: the two smallest clouds, one repetition
    cases = {cases[0], cases[3]};
  } else {
    // A 300k-point synthetic cloud: stairs seen by a 640x480 depth camera, yaw 30 deg.
    const datasets::BenchmarkFrame b =
        datasets::writeBenchmarkFrame("/tmp/footholds_bench_synthetic_300k.pcd");
    const auto d = b.direction;
    cases.push_back({"synthetic", b.path, {0, 0, 1.0}, {d.first, d.second, 0}, b.sensor_origin});
  }

  std::printf("%-12s %8s %9s | %8s %8s %8s | %9s %9s %8s %8s\n", "cloud", "points", "load[ms]",
              "filter/L", "octo/L", "slice/L", "crop[ms]", "naive[ms]", "speedup", "same");
  bool all_same = true;
  for (const Case& c : cases) {
    PerceptionOptions def;  // the default pipeline (outlier removal on)
    const Timed d = medianRun(c, def, reps);
    // Cropped vs naive with the same steps; outlier removal off in both, since its global
    // statistics depend on the population the crop changes.
    PerceptionOptions crop = def, naive = def;
    crop.filter.outlier_neighbors = 0;
    naive.filter.outlier_neighbors = 0;
    naive.filter.crop = false;
    const Timed a = medianRun(c, crop, reps);
    const Timed b = medianRun(c, naive, reps);
    const double diff = profileDifference(a.profile, b.profile);
    const bool same = diff >= 0.0 && diff <= 1e-5;
    all_same = all_same && same;
    const double pa = a.total() - a.load, pb = b.total() - b.load;  // perception after load
    std::printf("%-12s %8zu %9.1f | %8.2f %8.2f %8.3f | %9.1f %9.1f %7.1fx %8s\n", c.name.c_str(),
                d.points, d.load, d.filter / d.load, d.octomap / d.load, d.slice / d.load, pa, pb,
                pb / pa, same ? "yes" : (diff < 0 ? "NO(pos)" : "NO(z)"));
  }
  std::printf(
      "\nratios: stage time / load time of the default pipeline; crop and naive: "
      "filter + octomap + slice after loading; 'same': the same samples, heights within 1e-5 m.\n");

  // The frame, artefact and edge steps, as ratios to the load time; the artefact filter and
  // the edge refinement together against the voxel grid. Organized clouds (the Kinect v2
  // frame, a synthetic 640x480 time-of-flight frame) exercise the image-neighbour filter.
  struct Organized {
    Case c;
    perception::FrameOptions frame;
  };
  std::vector<Organized> organized;
  perception::FrameOptions level;
  level.level = true;
  organized.push_back({{"kinect_v2",
                        std::string(FOOTHOLDS_DATASETS) + "/real/kinect_stairs_0000.pcd",
                        {0.1, -0.35, 0.0},
                        {0, 1, 0},
                        std::nullopt},
                       level});
  if (!quick) {
    datasets::DepthCamera cam;
    cam.width = 640, cam.height = 480, cam.organized = true;
    cam.tof.flying_fraction = 0.3, cam.tof.dropout = 0.01;
    const auto pts = datasets::renderDepth(datasets::makeScene("stairs_up"), cam, {});
    const std::string path = "/tmp/footholds_bench_tof_640x480.pcd";
    perception::savePcd(perception::PointCloud(pts, 640, 480), path);
    organized.push_back(
        {{"tof_640x480", path, {0, 0, 1.0}, {1, 0, 0}, Vec3{cam.x, cam.y, cam.z}}, {}});
  }
  std::printf("\n%-12s %9s | %8s %8s %8s %8s %8s | %14s\n", "cloud", "load[ms]", "tilt/L",
              "level/L", "artef/L", "edges/L", "voxel/L", "(art+edg)/vox");
  auto row = [&](const Case& c, const perception::FrameOptions& f) {
    const StepCosts k = stepCosts(c, reps, f);
    std::printf("%-12s %9.1f | %8.3f %8.3f %8.3f %8.3f %8.3f | %14.2f\n", c.name.c_str(), k.load,
                k.tilt / k.load, k.level / k.load, k.artefacts / k.load, k.edges / k.load,
                k.voxel / k.load, (k.artefacts + k.edges) / std::max(1e-9, k.voxel));
  };
  for (const Case& c : cases) row(c, {});
  for (const Organized& o : organized) row(o.c, o.frame);
  std::printf(
      "\nsteps: tilt = the dominant-plane check without a frame option; level = --level; artef = "
      "the image-neighbour filter (organized clouds only; zero elsewhere); edges = edge "
      "refinement in the slice; voxel = the voxel grid (each: stage on minus off).\n");
  return all_same ? 0 : 1;
}
