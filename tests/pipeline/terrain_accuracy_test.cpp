// Terrain a robot can stand on: synthetic depth frames of scenes with exact profiles, at
// several yaws, offsets, noise levels and time-of-flight artefact settings, through
// perception, simplification and capture. Step edges are checked against the truth below
// the voxel size (bias and worst case), the terrain against the exact profile in 2D, and no
// feasible foothold may lie within edge_margin of a true edge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/error.h"
#include "datasets/scenes.h"
#include "perception/frames.h"
#include "perception/perception.h"
#include "pipeline/capture_io.h"
#include "pipeline/config.h"
#include "terrain2d/simplify.h"

namespace footholds {
namespace {

using datasets::DepthCamera;
using datasets::Placement;
using datasets::Scene;

struct Outcome {
  capture::Terrain terrain;
  capture::VertexUncertainty uncertainty;
  std::vector<capture::Candidate> candidates;
  perception::PerceptionResult perception;
};

/// The scene's frame seen by `cam`, the CoM standing com_height above the ground at local
/// x = com_x, pushed along local +x at each of `speeds` (one capture each).
Outcome runScene(const Scene& scene, const DepthCamera& cam, const Placement& place,
                 const pipeline::Config& config = {}, double com_x = 0.0,
                 const std::vector<double>& speeds = {1.3}) {
  perception::LoadedInput in;
  in.format = "pcd";
  const auto pts = datasets::renderDepth(scene, cam, place);
  in.points = pts.size();
  in.cloud = cam.organized ? perception::PointCloud(pts, static_cast<std::size_t>(cam.width),
                                                    static_cast<std::size_t>(cam.height))
                           : perception::PointCloud(pts);
  const perception::Vec3 com =
      place.toWorld(com_x, 0.0, scene.com_height + scene.height(com_x, 0.0));
  const auto dir = place.direction();
  const perception::PushPlane plane =
      perception::PushPlane::make(com, {1.3 * dir.first, 1.3 * dir.second, 0.0});
  const perception::Vec3 origin = place.toWorld(cam.x, cam.y, cam.z);
  Outcome o;
  o.perception = perception::runPerception(in, 0.0, plane, origin, config.perception);
  terrain2d::SimplifyOptions so;
  so.tolerance = config.terrain_tolerance;
  o.terrain = terrain2d::simplifyProfile(o.perception.profile, so, nullptr, &o.uncertainty);
  for (double v : speeds) {
    pipeline::CaptureProblem problem;
    problem.state = {0.0, com.z, v, 0.0};
    problem.terrain = o.terrain;
    problem.vertex_uncertainty = o.uncertainty;
    problem.options = config.capture;
    for (capture::Candidate c : pipeline::solveCaptureProblem(problem, {}).candidates) {
      c.x += com_x;  // in the scene's local frame, as the truth
      o.candidates.push_back(c);
    }
  }
  for (capture::Polyline& l : o.terrain)
    for (capture::Point2& q : l) q.x += com_x;
  return o;
}

/// Where the terrain says the surface changes: vertical segments and polyline ends.
struct Feature {
  double x, u;
};
std::vector<Feature> features(const Outcome& o) {
  std::vector<Feature> f;
  for (std::size_t p = 0; p < o.terrain.size(); ++p) {
    const capture::Polyline& l = o.terrain[p];
    f.push_back({l.front().x, o.uncertainty[p].front()});
    f.push_back({l.back().x, o.uncertainty[p].back()});
    for (std::size_t i = 0; i + 1 < l.size(); ++i)
      if (l[i].x == l[i + 1].x && std::fabs(l[i].z - l[i + 1].z) > 0.03)
        f.push_back({l[i].x, std::max(o.uncertainty[p][i], o.uncertainty[p][i + 1])});
  }
  return f;
}

/// Dense points of the exact profile along y = 0, with its vertical steps.
std::vector<capture::Point2> truthPoints(const Scene& scene, double s0, double s1) {
  std::vector<capture::Point2> t;
  double prev = std::nan("");
  for (double s = s0; s <= s1; s += 0.001) {
    const double h = scene.height(s, 0.0);
    if (std::isnan(h)) continue;
    if (!std::isnan(prev) && std::fabs(h - prev) > 1e-9)
      for (double z = std::min(h, prev); z <= std::max(h, prev); z += 0.001) t.push_back({s, z});
    t.push_back({s, h});
    prev = h;
  }
  return t;
}

struct Tally {
  std::vector<double> riser_errors;  // signed [m]
  std::vector<double> near_errors;   // of the risers within 2.5 m of the camera
  int beyond_uncertainty = 0;        // risers farther off than their reported uncertainty
  std::vector<double> terrain_errors;
  int unsafe = 0, feasible = 0, uncovered = 0, on_face = 0, candidates = 0;
  void add(const Scene& scene, const Outcome& o, double edge_margin, const std::string& what) {
    const std::vector<Feature> f = features(o);
    // Risers where the terrain reaches one side of them at least (within 0.15 m).
    for (double x : scene.steps_x) {
      bool before = false, after = false;
      for (const capture::Polyline& l : o.terrain) {
        before = before || (l.front().x <= x - 0.05 && l.back().x >= x - 0.15);
        after = after || (l.front().x <= x + 0.15 && l.back().x >= x + 0.05);
      }
      if ((!before && !after) || x > 3.0) continue;
      double best = 1e9, u = 0.0;
      for (const Feature& q : f)
        if (std::fabs(q.x - x) < std::fabs(best)) best = q.x - x, u = q.u;
      if (std::fabs(best) > 0.05) {
        ++uncovered;
        ADD_FAILURE() << what << ": no edge within 5 cm of the riser at " << x;
        continue;
      }
      riser_errors.push_back(best);
      if (std::getenv("FOOTHOLDS_VERBOSE"))
        std::printf("  riser at %.2f: %+.2f cm (uncertainty %.2f cm)\n", x, 100 * best, 100 * u);
      if (x - DepthCamera{}.x <= 2.5) near_errors.push_back(best);
      // The edge of the upper surface (its nosing) may err towards that surface only within
      // its uncertainty: that way a foothold near it would stand on air. (Erring away from
      // it, the tread is taken to end sooner: safe, and bounded by the worst error.)
      const bool upper_after = scene.height(x + 0.01, 0.0) > scene.height(x - 0.01, 0.0);
      const double unsafe_error = upper_after ? -best : best;
      if (unsafe_error > std::max(u, 0.003)) {
        ++beyond_uncertainty;
        ADD_FAILURE() << what << ": the riser at " << x << " is " << best
                      << " m off towards its upper surface, its uncertainty says " << u;
      }
    }
    const std::vector<capture::Point2> truth = truthPoints(scene, -1.0, 6.0);
    for (const capture::Polyline& l : o.terrain)
      for (std::size_t i = 0; i + 1 < l.size(); ++i) {
        const double len = std::hypot(l[i + 1].x - l[i].x, l[i + 1].z - l[i].z);
        const int n = std::max(1, static_cast<int>(len / 0.005));
        for (int k = 0; k < n; ++k) {
          const double t = static_cast<double>(k) / n;
          const double x = l[i].x + t * (l[i + 1].x - l[i].x);
          const double z = l[i].z + t * (l[i + 1].z - l[i].z);
          double d = 1e9;
          for (const capture::Point2& q : truth) d = std::min(d, std::hypot(q.x - x, q.z - z));
          terrain_errors.push_back(d);
        }
      }
    for (const capture::Candidate& c : o.candidates) {
      // No candidate, feasible or not, on a riser face: between a step's two levels.
      for (double x : scene.steps_x) {
        if (std::fabs(c.x - x) > 0.02) continue;
        const double a = scene.height(x - 0.03, 0.0), b = scene.height(x + 0.03, 0.0);
        if (c.z > std::min(a, b) + 0.03 && c.z < std::max(a, b) - 0.03) {
          ++on_face;
          ADD_FAILURE() << what << ": a candidate at (" << c.x << ", " << c.z
                        << ") lies on the riser face at " << x;
        }
      }
      ++candidates;
      if (!c.feasible()) continue;
      ++feasible;
      for (double x : scene.steps_x) {
        if (std::fabs(c.x - x) < edge_margin) {
          ++unsafe;
          ADD_FAILURE() << what << ": feasible foothold at " << c.x << " is " << std::fabs(c.x - x)
                        << " m from the true edge at " << x;
        }
      }
    }
  }
  void report(const char* title) const {
    double mean = 0.0, worst = 0.0;
    for (double e : riser_errors) mean += e, worst = std::max(worst, std::fabs(e));
    if (!riser_errors.empty()) mean /= static_cast<double>(riser_errors.size());
    std::vector<double> t = terrain_errors;
    std::sort(t.begin(), t.end());
    const double p95 = t.empty() ? 0.0 : t[t.size() * 95 / 100];
    std::printf(
        "%s: %zu risers, mean signed error %+.2f cm, worst %.2f cm; terrain 95%% within %.2f cm; "
        "%d feasible footholds, %d within the edge margin of a true edge\n",
        title, riser_errors.size(), 100 * mean, 100 * worst, 100 * p95, feasible, unsafe);
  }
  [[nodiscard]] double mean() const {
    double m = 0.0;
    for (double e : riser_errors) m += e;
    return riser_errors.empty() ? 0.0 : m / static_cast<double>(riser_errors.size());
  }
  [[nodiscard]] double worst(bool near = false) const {
    double w = 0.0;
    for (double e : near ? near_errors : riser_errors) w = std::max(w, std::fabs(e));
    return w;
  }
  [[nodiscard]] double p95() const {
    std::vector<double> t = terrain_errors;
    std::sort(t.begin(), t.end());
    return t.empty() ? 1e9 : t[t.size() * 95 / 100];
  }
};

/// A 640 x 480 depth frame (307,200 pixels, as the 300k-point frames).
DepthCamera frameCamera(std::uint64_t seed, double noise) {
  DepthCamera cam;
  cam.width = 640;
  cam.height = 480;
  cam.range_noise = noise;
  cam.seed = seed;
  return cam;
}

TEST(TerrainAccuracy, RisersAndTerrainAgainstTheExactProfileAtManyYaws) {
  const pipeline::Config config;
  const double margin = *config.capture.limits.edge_margin;
  Tally all;
  std::uint64_t seed = 100;
  for (const char* name : {"stairs_up", "stairs_down", "blocks", "ditch"}) {
    const Scene scene = datasets::makeScene(name);
    for (const Placement& place : {Placement{0.0, 0.0, 0.0}, Placement{30.0, 0.37, -0.21},
                                   Placement{-100.0, -1.3, 2.2}, Placement{73.0, 5.1, 0.4}}) {
      const Outcome o = runScene(scene, frameCamera(++seed, 0.005), place, config, 0.8,
                                 {1.5, 2.0, 2.5, 3.0, 3.5});
      const std::string what = std::string(name) + " at yaw " + std::to_string(place.yaw_deg);
      Tally one;
      one.add(scene, o, margin, what);
      if (std::getenv("FOOTHOLDS_VERBOSE")) {
        one.report(what.c_str());
        for (const capture::Polyline& l : o.terrain) {
          std::printf("  polyline:");
          for (const capture::Point2& q : l) std::printf(" (%.3f %.3f)", q.x, q.z);
          std::printf("\n");
        }
      }
      all.add(scene, o, margin, what);
    }
  }
  all.report("5 mm range noise");
  ASSERT_GE(all.riser_errors.size(), 50u);
  EXPECT_LE(std::fabs(all.mean()), 0.005);
  EXPECT_LE(all.worst(), 0.01);
  EXPECT_EQ(all.beyond_uncertainty, 0);
  EXPECT_LE(all.p95(), 0.015);
  EXPECT_EQ(all.unsafe, 0);
  EXPECT_EQ(all.on_face, 0);
  EXPECT_GT(all.candidates, 1000);
  EXPECT_GT(all.feasible, 50);
}

TEST(TerrainAccuracy, OtherNoiseLevelsAndTimeOfFlightArtefacts) {
  const pipeline::Config config;
  const double margin = *config.capture.limits.edge_margin;
  struct Case {
    const char* scene;
    double yaw, noise;
    bool tof;
  };
  Tally all;
  std::uint64_t seed = 300;
  for (const Case& c :
       {Case{"stairs_up", 15.0, 0.002, false}, Case{"stairs_down", -60.0, 0.008, false},
        Case{"blocks", 160.0, 0.008, false}, Case{"stairs_up", 45.0, 0.005, true},
        Case{"stairs_down", -135.0, 0.005, true}, Case{"blocks", 100.0, 0.005, true}}) {
    const Scene scene = datasets::makeScene(c.scene);
    DepthCamera cam = frameCamera(++seed, c.noise);
    if (c.tof) {
      cam.organized = true;
      cam.tof.flying_fraction = 0.5;
      cam.tof.dropout = 0.01;
    }
    const Outcome o =
        runScene(scene, cam, Placement{c.yaw, -0.7, 0.9}, config, 0.8, {1.5, 2.0, 2.5, 3.0, 3.5});
    all.add(scene, o, margin,
            std::string(c.scene) + " noise " + std::to_string(c.noise) +
                (c.tof ? " with artefacts" : ""));
  }
  all.report("2-8 mm noise, time-of-flight artefacts");
  ASSERT_GE(all.riser_errors.size(), 20u);
  EXPECT_LE(std::fabs(all.mean()), 0.005);
  // Where mixed pixels replaced a nosing's last row, the nosing comes out early (the safe way:
  // the tread is taken to end sooner), by up to two rows.
  EXPECT_LE(all.worst(), 0.02);
  EXPECT_EQ(all.beyond_uncertainty, 0);
  EXPECT_LE(all.p95(), 0.015);
  EXPECT_EQ(all.unsafe, 0);
}

/// Heights of the profile's samples at s in [a, b] (their median).
double levelAt(const terrain2d::HeightProfile& p, double a, double b) {
  std::vector<double> z;
  for (const auto& run : p.runs)
    for (const capture::Point2& q : run)
      if (q.x >= a && q.x <= b) z.push_back(q.z);
  if (z.empty()) return std::nan("");
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

TEST(Frames, ACameraFrameCloudWithItsPoseGivesTheWorldFrameTerrain) {
  const Scene scene = datasets::makeScene("stairs_up");
  const Placement place{37.0, 1.2, -0.4};
  DepthCamera cam = frameCamera(7, 0.005);
  cam.width = 320, cam.height = 240;
  const Outcome world = runScene(scene, cam, place);
  cam.camera_frame = true;
  pipeline::Config posed;
  posed.perception.frame.pose = datasets::cameraPose(cam, place);
  const Outcome framed = runScene(scene, cam, place, posed);
  EXPECT_EQ(framed.perception.frame.source, "pose");
  ASSERT_EQ(world.terrain.size(), framed.terrain.size());
  ASSERT_GE(world.terrain.size(), 1u);
  // Every vertex of one terrain within 1 cm of the other's polyline.
  for (std::size_t p = 0; p < world.terrain.size(); ++p)
    EXPECT_LE(terrain2d::maxDeviation(world.terrain[p], framed.terrain[p]), 0.01) << p;
  EXPECT_TRUE(framed.perception.warnings.empty());
  // The same cloud without a frame option: its ground is 55 degrees off horizontal.
  perception::LoadedInput in;
  in.format = "pcd";
  in.cloud = perception::PointCloud(datasets::renderDepth(scene, cam, place));
  const perception::PushPlane plane = perception::PushPlane::make({0, 0, 1}, {0, 0, 1}, {{1, 0}});
  try {
    const perception::PerceptionResult r = perception::runPerception(in, 0.0, plane, {}, {});
    ASSERT_FALSE(r.warnings.empty());
    EXPECT_NE(r.warnings.front().find("from horizontal"), std::string::npos);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("from horizontal"), std::string::npos) << e.what();
  }
}

TEST(Frames, UpAndLevelMakeATiltedCloudZUp) {
  const Scene scene = datasets::makeScene("flat");
  DepthCamera cam = frameCamera(9, 0.003);
  cam.width = 200, cam.height = 150;
  std::vector<perception::Point3f> pts = datasets::renderDepth(scene, cam, {});
  // Tilt the whole cloud by 20 degrees about x: up becomes (0, -sin 20, cos 20).
  const double a = 20.0 * 3.14159265358979323846 / 180.0;
  for (perception::Point3f& q : pts) {
    const double y = q.y, z = q.z;
    q.y = static_cast<float>(std::cos(a) * y - std::sin(a) * z);
    q.z = static_cast<float>(std::sin(a) * y + std::cos(a) * z);
  }
  const perception::PointCloud tilted(pts);
  ASSERT_TRUE(perception::dominantPlaneTilt(tilted));
  EXPECT_NEAR(*perception::dominantPlaneTilt(tilted), 20.0, 0.5);
  perception::FrameOptions up;
  up.up = std::array<double, 3>{0.0, -std::sin(a), std::cos(a)};
  perception::FrameInfo info;
  const perception::PointCloud w = perception::cloudToWorld(tilted, up, std::nullopt, true, &info);
  EXPECT_NEAR(*perception::dominantPlaneTilt(w), 0.0, 0.2);
  perception::FrameOptions level;
  level.level = true;
  const perception::PointCloud l =
      perception::cloudToWorld(tilted, level, std::nullopt, true, &info);
  EXPECT_EQ(info.source, "level");
  EXPECT_NEAR(*perception::dominantPlaneTilt(l), 0.0, 0.2);
}

TEST(Artifacts, TimeOfFlightHazeFlyingPixelsAndInvalidMarkersAreRemoved) {
  const Scene scene = datasets::makeScene("stairs_up");
  DepthCamera cam = frameCamera(21, 0.005);
  cam.width = 320, cam.height = 240;
  cam.organized = true;
  cam.tof.flying_fraction = 0.6;
  cam.tof.haze_fraction = 0.5;
  cam.tof.dropout = 0.02;
  // The top rows look beyond the scene: their low-signal returns, 1.5-3 m along the ray,
  // hang 0.2-0.8 m above the stairs (as in the Kinect v2 frame of datasets/README.md).
  cam.tof.haze_range = 3.0;
  cam.tof.haze_min = 1.5;
  cam.tof.haze_max = 3.0;
  const Outcome o = runScene(scene, cam, {});
  const perception::FilterCounts& c = o.perception.counts;
  EXPECT_GT(c.zero_points, 1000u);
  EXPECT_GT(c.flying_pixels, 200u);
  // Each tread within 2 cm of its height (the CoM stands at s = 0, local x = 0).
  const double treads[][3] = {
      {0.6, 1.4, 0.0}, {1.55, 1.75, 0.15}, {1.85, 2.05, 0.30}, {2.15, 2.35, 0.45}};
  for (const auto& t : treads) {
    const double z = levelAt(o.perception.profile, t[0], t[1]);
    ASSERT_FALSE(std::isnan(z)) << t[0];
    EXPECT_NEAR(z, t[2], 0.02) << "tread at " << t[0];
  }
  // The surface rules alone (no image-neighbour test) keep the haze off the treads too.
  pipeline::Config rules_only;
  rules_only.perception.filter.flying_pixels = false;
  const Outcome alone = runScene(scene, cam, {}, rules_only);
  EXPECT_GT(alone.perception.counts.haze_points + alone.perception.counts.unseen_top_points, 100u);
  for (const auto& t : treads) {
    const double z = levelAt(alone.perception.profile, t[0], t[1]);
    ASSERT_FALSE(std::isnan(z)) << t[0];
    EXPECT_NEAR(z, t[2], 0.02) << "surface rules alone: tread at " << t[0];
  }
  // Without either the haze and mixed pixels become terrain.
  pipeline::Config off;
  off.perception.filter.flying_pixels = false;
  off.perception.filter.surfaces.enabled = false;
  const Outcome raw = runScene(scene, cam, {}, off);
  double worst = 0.0;
  for (const auto& t : treads) {
    const double z = levelAt(raw.perception.profile, t[0], t[1]);
    if (!std::isnan(z)) worst = std::max(worst, std::fabs(z - t[2]));
  }
  std::printf("tread error with the artefact filter off: %.3f m\n", worst);
  EXPECT_GT(worst, 0.05);  // the test has teeth: the artefacts are there to remove
}

TEST(Sparse, ALidarScanWidensTheStripAndSaysSo) {
  const Scene scene = datasets::makeScene("flat");
  datasets::SpinningLidar lidar;
  lidar.rings = 16;
  perception::LoadedInput in;
  in.format = "pcd";
  in.cloud = perception::PointCloud(datasets::renderLidar(scene, lidar, {}));
  const perception::PushPlane plane = perception::PushPlane::make({0.0, 0.0, 1.0}, {1.0, 0.2, 0.0});
  const perception::PerceptionOptions opt;
  const perception::PerceptionResult r =
      perception::runPerception(in, 0.0, plane, perception::Vec3{0.0, 0.0, 1.8}, opt);
  EXPECT_GT(r.half_width, opt.slice.half_width);
  EXPECT_LE(r.half_width, opt.slice.max_half_width);
  bool said = false;
  for (const std::string& w : r.warnings) said = said || w.find("widened") != std::string::npos;
  EXPECT_TRUE(said);
  // Off: the strip stays, and an empty result names the keys to change.
  perception::PerceptionOptions narrow;
  narrow.slice.max_half_width = 0.0;
  narrow.slice.max_gap = 0.0;
  const perception::PerceptionResult n =
      perception::runPerception(in, 0.0, plane, perception::Vec3{0.0, 0.0, 1.8}, narrow);
  EXPECT_EQ(n.half_width, narrow.slice.half_width);
  if (n.profile.sampleCount() < 2) {
    ASSERT_FALSE(n.warnings.empty());
    EXPECT_NE(n.warnings.back().find("slice.max_half_width"), std::string::npos);
  }
}

TEST(RealData, KinectFrameLevelledHasItsFloorTreadsAndNoInvalidReturns) {
  perception::LoadedInput in =
      perception::loadInput(std::string(FOOTHOLDS_DATASETS) + "/real/kinect_stairs_0000.pcd");
  ASSERT_TRUE(in.cloud);
  EXPECT_EQ(in.cloud->height(), 424u);
  perception::PerceptionOptions opt;
  opt.frame.level = true;
  const perception::PushPlane plane =
      perception::PushPlane::make({0.1, -0.35, 0.0}, {0.0, 1.0, 0.0});
  const perception::PerceptionResult r = perception::runPerception(in, 0.0, plane, {}, opt);
  EXPECT_EQ(r.counts.zero_points, 109u);  // datasets/README.md: 109 invalid returns at (0, 0, 0)
  ASSERT_TRUE(r.world);
  EXPECT_LT(*perception::dominantPlaneTilt(*r.world), 1.0);  // the floor is horizontal
  // Floor, two treads and the level above, as measured on the levelled cloud.
  const terrain2d::HeightProfile& p = r.profile;
  ASSERT_FALSE(p.steps.empty());
  std::vector<terrain2d::ProfileStep> steps;
  for (const auto& list : p.steps) steps.insert(steps.end(), list.begin(), list.end());
  ASSERT_GE(steps.size(), 3u);
  EXPECT_NEAR(steps[0].z_before, -0.965, 0.02);
  EXPECT_NEAR(steps[0].z_after, -0.888, 0.02);
  EXPECT_NEAR(steps[1].z_after, -0.789, 0.02);
  EXPECT_NEAR(steps[1].s - steps[0].s, 0.30, 0.03);
  // Without a frame the camera-frame cloud is recognised as tilted.
  const perception::PerceptionOptions none;
  try {
    const perception::PerceptionResult raw = perception::runPerception(in, 0.0, plane, {}, none);
    ASSERT_FALSE(raw.warnings.empty());
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--level"), std::string::npos) << e.what();
  }
}

// --- Real time-of-flight haze: kinect_stairs_0001 (datasets/README.md) ---------------------

/// The frame's recorded facts along the line through (0.3, 0.2) along +x (datasets/README.md).
constexpr double kHazyTreads[] = {0.000, 0.095, 0.196, 0.304, 0.403, 0.523};
constexpr double kHazyRisers[] = {0.245, 0.523, 0.797, 1.064, 1.348};
double hazyTruth(double s) {
  std::size_t k = 0;
  while (k < 5 && s >= kHazyRisers[k]) ++k;
  return kHazyTreads[k];
}

struct HazyRun {
  perception::PerceptionResult perception;
  capture::Terrain terrain;
  capture::VertexUncertainty uncertainty;
  std::vector<capture::Candidate> candidates;
};

/// The frame run as the command: `--com 0.3,0.2,1.0 --vel 1.0,0,0` with its pose;
/// organized as recorded, or with its invalid returns removed (unorganized).
HazyRun runHazy(bool organized, const pipeline::Config& base = {}) {
  perception::LoadedInput in =
      perception::loadInput(std::string(FOOTHOLDS_DATASETS) + "/real/kinect_stairs_0001.pcd");
  if (!organized) {
    std::vector<perception::Point3f> pts;
    for (const perception::Point3f& q : in.cloud->points())
      if (!(q.x == 0.f && q.y == 0.f && q.z == 0.f)) pts.push_back(q);
    in.cloud = perception::PointCloud(pts);
  }
  pipeline::Config config = base;
  config.perception.frame.pose =
      std::array<double, 7>{0.0, 0.0, 0.56503, 0.487378, 0.530427, -0.445452, 0.531680};
  const perception::PushPlane plane = perception::PushPlane::make({0.3, 0.2, 1.0}, {1.0, 0, 0});
  HazyRun o;
  o.perception = perception::runPerception(in, 0.0, plane, {}, config.perception);
  terrain2d::SimplifyOptions so;
  so.tolerance = config.terrain_tolerance;
  o.terrain = terrain2d::simplifyProfile(o.perception.profile, so, nullptr, &o.uncertainty);
  pipeline::CaptureProblem problem;
  problem.state = {0.0, 1.0, 1.0, 0.0};
  problem.terrain = o.terrain;
  problem.vertex_uncertainty = o.uncertainty;
  problem.options = config.capture;
  o.candidates = pipeline::solveCaptureProblem(problem, {}).candidates;
  return o;
}

/// Heights of the terrain's non-vertical segments at s (several where polylines overlap).
std::vector<double> terrainAt(const capture::Terrain& t, double s) {
  std::vector<double> z;
  for (const capture::Polyline& l : t)
    for (std::size_t i = 0; i + 1 < l.size(); ++i)
      if (l[i + 1].x > l[i].x && s >= l[i].x && s <= l[i + 1].x)
        z.push_back(l[i].z + (s - l[i].x) / (l[i + 1].x - l[i].x) * (l[i + 1].z - l[i].z));
  return z;
}

struct HazyScore {
  std::vector<double> tread_errors;  // median terrain height on each tread less its height
  std::vector<double> riser_errors;  // nearest vertical segment or end less the riser's s
  double within = 0.0;               // share of the visible line within 3 cm
  int feasible_near_edges = 0;
};

HazyScore scoreHazy(const HazyRun& o) {
  HazyScore sc;
  double lo = 0.0;
  for (std::size_t k = 0; k < 6; ++k) {
    const double a = (k == 0 ? 0.1 : kHazyRisers[k - 1]) + 0.03;
    const double b = (k == 5 ? 1.42 : kHazyRisers[k]) - 0.03;
    std::vector<double> z;
    for (double s = a; s <= b; s += 0.005)
      for (double v : terrainAt(o.terrain, s)) z.push_back(v);
    if (z.empty()) {
      sc.tread_errors.push_back(1e9);
      continue;
    }
    std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
    sc.tread_errors.push_back(z[z.size() / 2] - kHazyTreads[k]);
    (void)lo;
  }
  std::vector<double> edges;  // vertical segments and polyline ends
  for (const capture::Polyline& l : o.terrain) {
    edges.push_back(l.front().x);
    edges.push_back(l.back().x);
    for (std::size_t i = 0; i + 1 < l.size(); ++i)
      if (l[i].x == l[i + 1].x && std::fabs(l[i + 1].z - l[i].z) > 0.05) edges.push_back(l[i].x);
  }
  for (double r : kHazyRisers) {
    double best = 1e9;
    for (double e : edges)
      if (std::fabs(e - r) < std::fabs(best)) best = e - r;
    sc.riser_errors.push_back(best);
  }
  // The visible line: 1 cm bins of s where the raw points (in the pose's frame) saw the true
  // surface, within 1 cm of its height, in the strip.
  const std::vector<perception::Point3f> world = o.perception.world->points();
  std::vector<int> seen(160, 0);
  for (const perception::Point3f& q : world) {
    if (std::fabs(q.y - 0.2) > 0.05) continue;
    const double s = q.x - 0.3;
    if (s < 0.0 || s >= 1.6) continue;
    if (std::fabs(q.z - hazyTruth(s)) <= 0.01) seen[static_cast<std::size_t>(s * 100.0)] += 1;
  }
  int visible = 0, good = 0;
  for (std::size_t b = 0; b < seen.size(); ++b) {
    if (seen[b] < 2) continue;
    ++visible;
    const double s = (static_cast<double>(b) + 0.5) / 100.0;
    bool ok = false;
    for (double z : terrainAt(o.terrain, s)) ok = ok || std::fabs(z - hazyTruth(s)) <= 0.03;
    good += ok ? 1 : 0;
  }
  sc.within = visible ? static_cast<double>(good) / visible : 0.0;
  const double margin = *pipeline::Config{}.capture.limits.edge_margin;
  for (const capture::Candidate& c : o.candidates) {
    if (!c.feasible()) continue;
    for (double r : kHazyRisers)
      if (std::fabs(c.x - r) < margin) ++sc.feasible_near_edges;
    if (std::fabs(c.z - hazyTruth(c.x)) > 0.03) ++sc.feasible_near_edges;
  }
  return sc;
}

void expectHazyTargets(const HazyRun& o, const char* what) {
  const HazyScore sc = scoreHazy(o);
  std::printf("%s: treads", what);
  for (double e : sc.tread_errors) std::printf(" %+.1f", 100 * e);
  std::printf(" cm; risers");
  for (double e : sc.riser_errors) std::printf(" %+.1f", 100 * e);
  std::printf(" cm; %.0f%% of the visible line within 3 cm; haze %zu, unseen tops %zu\n",
              100 * sc.within, o.perception.counts.haze_points,
              o.perception.counts.unseen_top_points);
  for (std::size_t k = 0; k < sc.tread_errors.size(); ++k)
    EXPECT_LE(std::fabs(sc.tread_errors[k]), 0.02) << what << ": tread " << k;
  for (std::size_t k = 0; k < sc.riser_errors.size(); ++k)
    EXPECT_LE(std::fabs(sc.riser_errors[k]), 0.015) << what << ": riser " << k;
  EXPECT_GE(sc.within, 0.85) << what;
  EXPECT_EQ(sc.feasible_near_edges, 0) << what;
  EXPECT_GT(o.perception.counts.haze_points + o.perception.counts.unseen_top_points, 200u) << what;
}

TEST(RealData, HazyKinectFrameHasItsTreadsAndRisersOrganized) {
  expectHazyTargets(runHazy(true), "kinect_stairs_0001 organized");
}

TEST(RealData, HazyKinectFrameHasItsTreadsAndRisersUnorganized) {
  expectHazyTargets(runHazy(false), "kinect_stairs_0001 unorganized");
}

TEST(RealData, HazyKinectFrameWithoutTheSurfaceRulesFloatsOnTheHaze) {
  // The test has teeth: without the rules the terrain is put on the haze.
  pipeline::Config off;
  off.perception.filter.surfaces.enabled = false;
  const HazyScore sc = scoreHazy(runHazy(true, off));
  double worst = 0.0;
  for (double e : sc.tread_errors) worst = std::max(worst, std::fabs(e));
  EXPECT_GT(worst, 0.2);
  EXPECT_LT(sc.within, 0.6);
}

// --- Synthetic sensor artefacts: ghost returns, a haze layer, mixed pixels -----------------

/// Median height of the terrain's non-vertical segments on s in [a, b], or NaN.
double terrainLevel(const capture::Terrain& t, double a, double b) {
  std::vector<double> z;
  for (double s = a; s <= b; s += 0.005)
    for (double v : terrainAt(t, s)) z.push_back(v);
  if (z.empty()) return std::nan("");
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

struct ArtefactCase {
  const char* scene;
  Placement place;
  double cam_z, pitch;
  bool organized;
};

/// A 640 x 480 time-of-flight frame with every artefact of issue 21: low-signal ghost returns
/// on the upper rows (a random short range where the true range is long or nothing is seen),
/// mixed pixels at half the depth edges, dropouts, and, for a camera below the CoM, a sparse
/// haze layer floating from the sensor's height to 0.25 m above it.
DepthCamera artefactCamera(const ArtefactCase& c, std::uint64_t seed) {
  DepthCamera cam = frameCamera(seed, 0.005);
  cam.z = c.cam_z;
  cam.pitch_deg = c.pitch;
  cam.organized = c.organized;
  cam.tof.flying_fraction = 0.5;
  cam.tof.dropout = 0.01;
  cam.tof.haze_fraction = 0.5;
  cam.tof.haze_rows = 0.4;
  cam.tof.haze_range = 3.5;
  cam.tof.haze_min = 0.4;
  cam.tof.haze_max = 2.5;
  if (c.cam_z < 1.0) {
    cam.tof.layer_fraction = 0.25;
    cam.tof.layer_lo = c.cam_z;
    cam.tof.layer_hi = c.cam_z + 0.25;
  }
  return cam;
}

TEST(SensorArtefacts, GhostReturnsHazeAndMixedPixelsOnStairsAtManyPoses) {
  const pipeline::Config config;
  const double margin = *config.capture.limits.edge_margin;
  std::vector<ArtefactCase> cases;
  const Placement places[] = {
      {0.0, 0.0, 0.0}, {40.0, 0.6, -1.1}, {-120.0, -2.0, 0.7}, {75.0, 3.3, 1.9}};
  int k = 0;
  for (const char* name : {"stairs_down", "stairs_up"})
    for (const Placement& p : places) {
      cases.push_back({name, p, 1.3, k % 2 ? 28.0 : 42.0, k % 3 != 0});
      ++k;
    }
  // A low camera under the CoM, looking up the stairs (as the real hazy frame).
  for (const Placement& p : places) cases.push_back({"stairs_up", p, 0.55, 8.0, (k++ % 2) == 0});
  Tally all, down;
  std::vector<double> tread_errors;
  std::uint64_t seed = 500;
  std::size_t dropped = 0;
  for (const ArtefactCase& c : cases) {
    const Scene scene = datasets::makeScene(c.scene);
    const DepthCamera cam = artefactCamera(c, ++seed);
    const Outcome o = runScene(scene, cam, c.place, config, 0.8, {1.5, 2.0, 2.5, 3.0});
    dropped += o.perception.counts.haze_points + o.perception.counts.unseen_top_points;
    char what[160];
    std::snprintf(what, sizeof what, "%s, camera at %.2f m pitched %.0f deg, yaw %.0f%s", c.scene,
                  c.cam_z, c.pitch, c.place.yaw_deg, c.organized ? " (organized)" : "");
    Tally one;
    one.add(scene, o, margin, what);
    all.add(scene, o, margin, what);
    if (std::string(c.scene) == "stairs_down") down.add(scene, o, margin, what);
    // Every tread the terrain reaches within 2 cm of its height.
    for (std::size_t q = 0; q + 1 < scene.steps_x.size(); ++q) {
      const double a = scene.steps_x[q] + 0.04, b = scene.steps_x[q + 1] - 0.04;
      const double z = terrainLevel(o.terrain, a, b);
      if (std::isnan(z) || b > 3.0) continue;
      tread_errors.push_back(z - scene.height(0.5 * (a + b), 0.0));
      EXPECT_LE(std::fabs(tread_errors.back()), 0.02) << what << ": tread at " << a;
    }
    if (std::getenv("FOOTHOLDS_VERBOSE")) {
      std::printf("haze %zu unseen %zu origin share %.2f cropped %zu\n",
                  o.perception.counts.haze_points, o.perception.counts.unseen_top_points,
                  o.perception.counts.origin_rejected_share, o.perception.counts.cropped);
      one.report(what);
      for (const capture::Polyline& l : o.terrain) {
        std::printf("  polyline:");
        for (const capture::Point2& q : l) std::printf(" (%.3f %.3f)", q.x, q.z);
        std::printf("\n");
      }
    }
  }
  all.report("ghost returns, haze layer, mixed pixels");
  down.report("  of which stairs down");
  ASSERT_GE(tread_errors.size(), 30u);
  EXPECT_GT(dropped, 1000u);  // the artefacts were there, and were dropped
  EXPECT_LE(all.p95(), 0.02);
  EXPECT_EQ(all.unsafe, 0);
  EXPECT_EQ(all.beyond_uncertainty, 0);
  ASSERT_GE(down.riser_errors.size(), 10u);
  EXPECT_LE(down.worst(), 0.015);
  EXPECT_LE(std::fabs(down.mean()), 0.005);
}

TEST(SensorArtefacts, ThinRealSurfacesSeenFromAboveStay) {
  // A table top 0.7 m over the floor and a handrail (its top 0.9 m up, 4 cm wide, along the
  // push line), each seen from a camera above it, with the ghost returns and mixed pixels of
  // the test above: a thin, dense layer seen from above is a surface, and stays.
  const pipeline::Config config;
  struct Case {
    const char* scene;
    double x0, x1, z;
  };
  std::uint64_t seed = 700;
  for (const Case& c : {Case{"table", 1.45, 2.15, 0.70}, Case{"handrail", 1.0, 2.3, 0.90}})
    for (const Placement& place : {Placement{0.0, 0.0, 0.0}, Placement{-65.0, 1.4, -0.8}})
      for (bool organized : {true, false}) {
        const Scene scene = datasets::makeScene(c.scene);
        const DepthCamera cam = artefactCamera({c.scene, place, 1.6, 40.0, organized}, ++seed);
        const Outcome o = runScene(scene, cam, place, config, 0.0, {1.5});
        const std::string what = std::string(c.scene) + " at yaw " + std::to_string(place.yaw_deg) +
                                 (organized ? " organized" : "");
        const double z = terrainLevel(o.terrain, c.x0, c.x1);
        ASSERT_FALSE(std::isnan(z)) << what;
        EXPECT_NEAR(z, c.z, 0.02) << what;
        // And the whole span is terrain at that height: no piece of it was dropped.
        int covered = 0, total = 0;
        for (double s = c.x0; s <= c.x1; s += 0.01, ++total)
          for (double v : terrainAt(o.terrain, s)) covered += std::fabs(v - c.z) <= 0.02 ? 1 : 0;
        EXPECT_GE(covered, total * 9 / 10) << what;
      }
}

TEST(Frames, ATiltedCameraFrameWarnsOnceALevelCloudDoesNot) {
  // Camera-frame clouds (no --pose) pitched 30-60 deg: the dominant plane is tilted, one
  // warning names --pose, --up and --level; the same frames in the world frame say nothing.
  int warned = 0, cases = 0;
  for (const char* name : {"flat", "stairs_up", "stairs_down"})
    for (double pitch : {30.0, 50.0, 60.0}) {
      const Scene scene = datasets::makeScene(name);
      DepthCamera cam = frameCamera(900 + cases, 0.005);
      cam.width = 320, cam.height = 240;
      cam.pitch_deg = pitch;
      cam.camera_frame = true;
      perception::LoadedInput in;
      in.format = "pcd";
      in.cloud = perception::PointCloud(datasets::renderDepth(scene, cam, {}));
      // A push plane through points of the camera-frame cloud: the run finds terrain in it.
      const perception::PushPlane plane =
          perception::PushPlane::make({0.0, -1.5, 0.0}, {0.0, 0.0, 1.0}, {{0.0, 1.0}});
      ++cases;
      try {
        const perception::PerceptionResult r = perception::runPerception(in, 0.0, plane, {}, {});
        int n = 0;
        for (const std::string& w : r.warnings)
          n += w.find("--pose, --up or --level") != std::string::npos ? 1 : 0;
        EXPECT_EQ(n, 1) << name << " pitched " << pitch;
        warned += n;
      } catch (const Error& e) {
        // Nothing near the plane: the error line carries the warning instead.
        EXPECT_NE(std::string(e.what()).find("--pose, --up or --level"), std::string::npos)
            << name << " pitched " << pitch << ": " << e.what();
        ++warned;
      }
      cam.camera_frame = false;
      in.cloud = perception::PointCloud(datasets::renderDepth(scene, cam, {}));
      const perception::PushPlane level =
          perception::PushPlane::make({0.0, 0.0, scene.com_height}, {1.0, 0.0, 0.0});
      const perception::PerceptionResult r =
          perception::runPerception(in, 0.0, level, perception::Vec3{cam.x, cam.y, cam.z}, {});
      for (const std::string& w : r.warnings)
        EXPECT_EQ(w.find("from horizontal"), std::string::npos) << name << ": " << w;
    }
  EXPECT_EQ(warned, cases);
}

}  // namespace
}  // namespace footholds
