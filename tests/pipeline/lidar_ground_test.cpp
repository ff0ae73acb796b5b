// Ground between the rings (perception/bridge.h): a synthetic spinning lidar of 16 to 128
// beams sees flat ground, a ditch and a curb down at several ranges. The flat ground is
// continuous where the rays bound it within slice.bridge_height and has feasible footholds
// there; every ditch and drop stays a gap, and no feasible foothold lies near a true edge.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/error.h"
#include "datasets/scenes.h"
#include "perception/perception.h"
#include "pipeline/capture_io.h"
#include "pipeline/config.h"
#include "terrain2d/simplify.h"

namespace footholds {
namespace {

using datasets::Scene;
using datasets::SpinningLidar;

/// Lidars as sold: beams over their vertical field of view, the finest 0.2 deg apart.
SpinningLidar lidarOf(int rings, bool fine = false) {
  SpinningLidar l;
  l.rings = rings;
  if (rings == 16) l.fov_lo_deg = -15.0, l.fov_hi_deg = 15.0;          // 2 deg apart
  if (rings == 32) l.fov_lo_deg = -25.0, l.fov_hi_deg = 5.0;           // about 1 deg
  if (rings == 64) l.fov_lo_deg = -24.8, l.fov_hi_deg = 2.0;           // about 0.42 deg
  if (rings == 128) l.fov_lo_deg = -31.0, l.fov_hi_deg = 14.0;         // about 0.35 deg
  if (rings == 128 && fine) l.fov_lo_deg = -20.0, l.fov_hi_deg = 5.0;  // about 0.2 deg
  l.azimuth_step_deg = 0.2;
  l.azimuth_min_deg = -20.0, l.azimuth_max_deg = 20.0;  // the sector over the push corridor
  l.max_range = 14.0;
  l.range_noise = 0.01;
  return l;
}

struct Outcome {
  perception::PerceptionResult perception;
  capture::Terrain terrain;
  terrain2d::InferredTerrain inferred;
  std::vector<capture::Candidate> candidates;
};

/// The lidar `behind` m behind the CoM (local x = 0, standing com_height over the ground),
/// pushed along +x at 1.3 m/s.
Outcome runLidar(const Scene& scene, SpinningLidar lidar, double behind,
                 pipeline::Config config = {}) {
  lidar.x = -behind;
  perception::LoadedInput in;
  in.format = "pcd";
  const auto pts = datasets::renderLidar(scene, lidar);
  in.points = pts.size();
  in.cloud = perception::PointCloud(pts);
  config.perception.octomap.max_range = 0.0;  // the corridor lies beyond the default 6 m
  const perception::Vec3 com{0.0, 0.0, scene.com_height + scene.height(0.0, 0.0)};
  const perception::PushPlane plane = perception::PushPlane::make(com, {1.3, 0.0, 0.0});
  Outcome o;
  o.perception = perception::runPerception(
      in, 0.0, plane, perception::Vec3{lidar.x, lidar.y, lidar.z}, config.perception);
  terrain2d::SimplifyOptions so;
  so.tolerance = config.terrain_tolerance;
  pipeline::CaptureProblem problem;
  o.terrain = terrain2d::simplifyProfile(o.perception.profile, so, nullptr,
                                         &problem.vertex_uncertainty, &o.inferred);
  problem.vertex_height_uncertainty = o.inferred.height_uncertainty;
  problem.state = {0.0, com.z, 1.3, 0.0};
  problem.terrain = o.terrain;
  problem.options = config.capture;
  o.candidates = pipeline::solveCaptureProblem(problem, {}).candidates;
  return o;
}

/// The run of the profile holding s, or -1.
int runAt(const terrain2d::HeightProfile& p, double s) {
  for (std::size_t r = 0; r < p.runs.size(); ++r)
    if (!p.runs[r].empty() && p.runs[r].front().x <= s && p.runs[r].back().x >= s)
      return static_cast<int>(r);
  return -1;
}

/// Every inferred span lies within its height (and the profile's noise) of the true ground,
/// at every bin: no span over a hole, a ditch or a drop.
void expectSpansOnTheGround(const Scene& scene, const terrain2d::HeightProfile& p,
                            const std::string& what) {
  for (std::size_t r = 0; r < p.inferred.size(); ++r)
    for (const terrain2d::InferredSpan& sp : p.inferred[r])
      for (const capture::Point2& q : p.runs[r]) {
        if (q.x <= sp.s0 || q.x >= sp.s1) continue;
        const double truth = scene.height(q.x, 0.0);
        ASSERT_FALSE(std::isnan(truth)) << what;
        EXPECT_LE(std::fabs(q.z - truth), sp.height + 0.01)
            << what << ": inferred ground at s = " << q.x << " is " << q.z << ", the truth "
            << truth << " (span [" << sp.s0 << ", " << sp.s1 << "], height " << sp.height << ")";
      }
}

/// No feasible foothold within edge_margin of a true edge, none over a ditch.
void expectSafeFootholds(const Scene& scene, const Outcome& o, const std::string& what) {
  const double margin = pipeline::Config{}.capture.limits.edge_margin.value_or(0.0);
  for (const capture::Candidate& c : o.candidates) {
    if (!c.feasible()) continue;
    for (double x : scene.steps_x)
      EXPECT_GE(std::fabs(c.x - x), margin) << what << ": feasible foothold at " << c.x;
    EXPECT_NEAR(c.z, scene.height(c.x, 0.0), 0.03) << what << ": feasible foothold at " << c.x;
  }
}

/// The horizontal ranges at which the lidar's rings meet flat ground, nearest first.
std::vector<double> ringRanges(const SpinningLidar& l) {
  std::vector<double> r;
  for (int i = 0; i < l.rings; ++i) {
    const double el = l.fov_lo_deg + (l.fov_hi_deg - l.fov_lo_deg) * i / (l.rings - 1);
    if (el < 0.0) r.push_back(l.z / std::tan(-el * M_PI / 180.0));
  }
  std::sort(r.begin(), r.end());
  return r;
}

TEST(LidarGround, FlatGroundIsContinuousWhereTheRaysBoundIt) {
  const Scene scene = datasets::makeScene("flat");
  const perception::SliceOptions slice;
  int bounded = 0, high = 0, feasible_inferred = 0;
  // On a car's roof (1.8 m) and on a legged robot (0.7 m), whose rings lie farther apart.
  for (double mount : {1.8, 0.7})
    for (int model : {16, 32, 64, 128, 129})
      for (double behind : {2.8, 5.0, 7.0}) {
        const int rings = std::min(model, 128);
        SpinningLidar lidar = lidarOf(rings, model == 129);
        lidar.z = mount;
        char what[96];
        std::snprintf(what, sizeof what, "%d beams%s %.1f m up, %.1f m behind", rings,
                      model == 129 ? " (fine)" : "", mount, behind);
        Outcome o;
        try {
          o = runLidar(scene, lidar, behind);
        } catch (const Error& e) {
          // The sparse lidars see no ground this close: say which, and go on.
          EXPECT_TRUE(mount > 1.0 && (rings == 16 || behind < 3.5)) << what << ": " << e.what();
          continue;
        }
        const terrain2d::HeightProfile& p = o.perception.profile;
        expectSpansOnTheGround(scene, p, what);
        expectSafeFootholds(scene, o, what);
        // Each gap between two rings at 3-10 m, against the bound its rays give exactly: the
        // ray to the farther ring passes h (1 - near / far) over the nearer one.
        const std::vector<double> r = ringRanges(lidar);
        for (std::size_t i = 0; i + 1 < r.size(); ++i) {
          const double near = r[i], far = r[i + 1];
          const double s0 = near - behind, s1 = far - behind;
          if (near < 3.0 || far > 10.0 || s0 < -0.4 || s1 > 3.9) continue;
          if (far - near < slice.max_gap + 0.02) continue;  // the rings join without a gap
          const double bound = mount * (1.0 - near / far);
          const int a = runAt(p, s0 + 0.01), b = runAt(p, s1 - 0.01), m = runAt(p, 0.5 * (s0 + s1));
          if (bound <= 0.02) {
            ++bounded;
            EXPECT_TRUE(a >= 0 && a == b && a == m)
                << what << ": the gap [" << s0 << ", " << s1 << "] bounded within " << bound
                << " m is not bridged";
          } else if (bound > slice.bridge_height + 0.02) {  // the ring's own reach, the noise
            ++high;
            EXPECT_LT(m, 0) << what << ": the gap [" << s0 << ", " << s1 << "] bounded only within "
                            << bound << " m is bridged";
          }
        }
        for (const capture::Candidate& c : o.candidates)
          if (c.feasible() && o.inferred.covers(static_cast<std::size_t>(c.polyline), c.x))
            ++feasible_inferred;
      }
  std::printf(
      "gaps bounded within 2 cm: %d; bounded only above 5 cm: %d; feasible footholds "
      "on inferred ground: %d\n",
      bounded, high, feasible_inferred);
  EXPECT_GE(bounded, 5);  // the test has teeth both ways
  EXPECT_GE(high, 20);
  EXPECT_GT(feasible_inferred, 0);
}

TEST(LidarGround, ADitchAndACurbDownStayGapsAtEveryRange) {
  for (const char* name : {"ditch", "curb_down"}) {
    const Scene scene = datasets::makeScene(name);
    int holes = 0, steps = 0, bridged = 0;
    for (int rings : {32, 64, 128})
      for (double behind : {1.5, 2.6, 4.0, 6.0}) {
        char what[96];
        std::snprintf(what, sizeof what, "%s, %d beams, %.1f m behind", name, rings, behind);
        const Outcome o = runLidar(scene, lidarOf(rings), behind);
        const terrain2d::HeightProfile& p = o.perception.profile;
        expectSpansOnTheGround(scene, p, what);
        expectSafeFootholds(scene, o, what);
        // Nothing at the ground's level over the ditch or past the drop's edge.
        for (const auto& run : p.runs)
          for (const capture::Point2& q : run)
            if (q.x > scene.steps_x.front() + 0.03 && q.x < scene.steps_x.back() - 0.03)
              EXPECT_LT(q.z, scene.height(q.x, 0.0) + 0.05) << what << ": at s = " << q.x;
        holes += o.perception.bridge.holes;
        steps += o.perception.bridge.steps;
        bridged += o.perception.bridge.bridged;
      }
    std::printf("%s: gaps kept as holes %d, as steps %d; gaps bridged elsewhere %d\n", name, holes,
                steps, bridged);
    // Both rules at work: the rays into the ditch, the drop's far side off the slope.
    if (std::string(name) == "ditch") EXPECT_GT(holes, 0);
    if (std::string(name) == "curb_down") EXPECT_GT(steps, 0);
    EXPECT_GT(bridged, 0);
  }
}

}  // namespace
}  // namespace footholds
