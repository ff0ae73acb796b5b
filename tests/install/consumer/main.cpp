// An outside program using every component of the footholds package through its API on the
// bundled stairs (datasets/real/ori_entrance_stairs_06.pcd), each result checked against the
// recorded facts of that cloud (datasets/README.md) or recomputed through another component.
#include <footholds/capture/enumerate.h>
#include <footholds/perception/perception.h>
#include <footholds/pipeline/run.h>
#include <footholds/terrain2d/simplify.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

namespace fh = footholds;

namespace {

int failures = 0;

void check(bool ok, const std::string& what) {
  if (!ok) {
    std::printf("FAILED: %s\n", what.c_str());
    ++failures;
  }
}

/// Height of the terrain at plane coordinate s (the first segment over it), or NAN.
double terrainZ(const fh::capture::Terrain& t, double s) {
  for (const auto& line : t)
    for (std::size_t i = 1; i < line.size(); ++i)
      if (line[i - 1].x <= s && s <= line[i].x && line[i].x > line[i - 1].x)
        return line[i - 1].z +
               (s - line[i - 1].x) / (line[i].x - line[i - 1].x) * (line[i].z - line[i - 1].z);
  return NAN;
}

}  // namespace

int main() {
  try {
    // The demo's push: CoM (1.6, 0.85, 1.5), 1.2 m/s along +x, the recorded sensor origin.
    fh::pipeline::RunRequest req;
    req.cloud = CONSUMER_STAIRS;
    req.com = {1.6, 0.85, 1.5};
    req.vel = {1.2, 0.0, 0.0};
    req.sensor_origin = fh::perception::Vec3{-0.029, -0.006, 0.988};
    req.config.report.images = false;
    const fh::pipeline::RunResult r = fh::pipeline::runPipeline(req);

    // pipeline: the whole run.
    check(r.perception.points == 107772, "the stairs cloud has 107772 points");
    const int feasible = r.feasibleCount();
    const int candidates = static_cast<int>(r.capture.candidates.size());
    check(feasible > 0 && feasible < candidates, "some but not all candidates feasible");
    const std::string doc = fh::pipeline::footholdsMapJson(req, r);
    check(doc.find("\"footholds.map/1\"") != std::string::npos, "a footholds.map/1 document");

    // perception: the profile on its own, the recorded tread heights (to 2 cm).
    const fh::perception::PerceptionResult p =
        fh::perception::runPerception(req.cloud, r.plane, req.sensor_origin, req.config.perception);
    check(p.profile.runs.size() == r.perception.profile.runs.size(), "the same profile runs");
    // terrain2d: the profile simplified again gives the run's terrain exactly.
    fh::terrain2d::SimplifyOptions so;
    so.tolerance = req.config.terrain_tolerance;
    const fh::capture::Terrain terrain = fh::terrain2d::simplifyProfile(p.profile, so);
    check(terrain.size() == r.problem.terrain.size(), "the same terrain polylines");
    for (std::size_t i = 0; i < terrain.size() && i < r.problem.terrain.size(); ++i) {
      check(terrain[i].size() == r.problem.terrain[i].size(), "the same vertices");
      for (std::size_t j = 0; j < terrain[i].size() && j < r.problem.terrain[i].size(); ++j)
        check(terrain[i][j].x == r.problem.terrain[i][j].x &&
                  terrain[i][j].z == r.problem.terrain[i][j].z,
              "vertex " + std::to_string(j) + " of polyline " + std::to_string(i));
    }
    // Landing 0.60 up to x = 2.45, treads 0.77, 0.94, 1.10, top landing 1.28 from x = 3.4.
    const double tread_x[] = {2.1, 2.6, 2.9, 3.2, 3.7};
    const double tread_z[] = {0.60, 0.77, 0.94, 1.10, 1.28};
    for (int i = 0; i < 5; ++i) {
      const double z = terrainZ(terrain, tread_x[i] - req.com.x);
      check(std::fabs(z - tread_z[i]) < 0.02,
            "tread at x = " + std::to_string(tread_x[i]) + ": z = " + std::to_string(z));
    }

    // capture: the straight-path capture point recomputed through the core.
    const fh::capture::TerrainIndex index(r.problem.terrain);
    const auto cp = fh::capture::firstCapturePoint(index, r.problem.state, 0.0, r.problem.options);
    check(cp.has_value() && r.capture.straight_path.has_value(), "a straight-path capture point");
    if (cp && r.capture.straight_path)
      check(cp->point.x == r.capture.straight_path->point.x &&
                cp->point.z == r.capture.straight_path->point.z,
            "the same straight-path capture point");

    std::printf("%d of %d candidates feasible; straight-path capture point x = %.4f m\n", feasible,
                candidates, cp ? cp->point.x : NAN);
  } catch (const std::exception& e) {
    std::printf("FAILED: %s\n", e.what());
    return 1;
  }
  return failures == 0 ? 0 : 1;
}
