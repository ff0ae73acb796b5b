// footholds-scene: writes a synthetic scene as a PCD cloud and its exact profile as JSON.
//   footholds-scene NAME --out scene.pcd [--truth truth.json] [--yaw DEG] [--width W]
//                   [--height H] [--noise SIGMA] [--outliers FRACTION] [--seed N] [--pitch DEG]
//                   [--lidar RINGS [--lidar-fov LO HI] [--lidar-x X] [--lidar-z Z] ...]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "common/error.h"
#include "datasets/scenes.h"
#include "pipeline/files.h"

namespace {

int doMain(int argc, char** argv) {
  using namespace footholds;
  CLI::App app{"footholds-scene: a synthetic scene seen by a depth camera, as PCD + exact profile"};
  std::string name, out, truth;
  datasets::DepthCamera cam;
  datasets::Placement place;
  app.add_option("scene", name,
                 "flat, stairs_up, stairs_down, ramp, ditch, blocks, curb_down, table or handrail")
      ->required();
  app.add_option("--out", out, "PCD file to write")->required();
  app.add_option("--truth", truth, "Also write the exact profile and push plane (JSON)");
  app.add_option("--yaw", place.yaw_deg, "Rotate the scene about z [deg]");
  app.add_option("--width", cam.width, "Camera width [px]")->check(CLI::Range(2, 10000));
  app.add_option("--height", cam.height, "Camera height [px]")->check(CLI::Range(2, 10000));
  app.add_option("--noise", cam.range_noise, "Range noise sigma [m]")->check(CLI::Range(0.0, 1.0));
  app.add_option("--outliers", cam.outlier_fraction, "Outlier fraction")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", cam.seed, "Random seed");
  app.add_option("--pitch", cam.pitch_deg, "Camera pitch, downwards [deg]")
      ->check(CLI::Range(-89.0, 89.0));
  app.add_option("--flying", cam.tof.flying_fraction,
                 "Time-of-flight: fraction of depth-edge pixels given a mixed range")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--haze", cam.tof.haze_fraction,
                 "Time-of-flight: fraction of far pixels given a short low-signal return")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--haze-rows", cam.tof.haze_rows,
                 "Time-of-flight: the share of the image rows, from the top, that give haze")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--haze-range", cam.tof.haze_range,
                 "Time-of-flight: pixels whose true range is beyond this give haze [m]")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--haze-min", cam.tof.haze_min, "Time-of-flight: the haze's least range [m]")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--haze-max", cam.tof.haze_max, "Time-of-flight: the haze's largest range [m]")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--layer", cam.tof.layer_fraction,
                 "Time-of-flight: fraction of the rays crossing --layer-heights that return "
                 "from the crossing (a floating haze layer)")
      ->check(CLI::Range(0.0, 1.0));
  std::vector<double> layer_heights;
  app.add_option("--layer-heights", layer_heights, "LO HI: the floating layer's heights [m]")
      ->expected(2);
  app.add_option("--camera-z", cam.z, "Camera height [m]")->check(CLI::Range(0.05, 20.0));
  app.add_option("--dropout", cam.tof.dropout, "Fraction of pixels returned invalid")
      ->check(CLI::Range(0.0, 1.0));
  app.add_flag("--organized", cam.organized,
               "One point per pixel (WIDTH x HEIGHT), invalid ones as (0, 0, 0)");
  int lidar_rings = 0;
  datasets::SpinningLidar lidar;
  std::vector<double> lidar_fov;
  app.add_option("--lidar", lidar_rings,
                 "A spinning lidar of this many beams instead of the depth camera (unorganized)")
      ->check(CLI::Range(2, 512));
  app.add_option("--lidar-fov", lidar_fov, "LO HI: the lidar's lowest and highest beam [deg]")
      ->expected(2);
  app.add_option("--lidar-x", lidar.x, "The lidar's position along the push [m]")
      ->check(CLI::Range(-100.0, 100.0));
  app.add_option("--lidar-z", lidar.z, "The lidar's height [m]")->check(CLI::Range(0.05, 20.0));
  app.add_option("--lidar-range", lidar.max_range, "The lidar's largest range [m]")
      ->check(CLI::Range(0.5, 200.0));
  app.add_flag("--camera-frame", cam.camera_frame,
               "Points in the camera's optical frame (x right, y down, z forward); the truth "
               "file then holds the camera's pose for --pose");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (lidar_rings > 0) {
    lidar.rings = lidar_rings;
    lidar.seed = cam.seed;
    if (app.count("--noise") > 0) lidar.range_noise = cam.range_noise;
    if (lidar_fov.size() == 2) {
      lidar.fov_lo_deg = std::min(lidar_fov[0], lidar_fov[1]);
      lidar.fov_hi_deg = std::max(lidar_fov[0], lidar_fov[1]);
    }
  }
  if (layer_heights.size() == 2) {
    cam.tof.layer_lo = std::min(layer_heights[0], layer_heights[1]);
    cam.tof.layer_hi = std::max(layer_heights[0], layer_heights[1]);
  }
  try {
    if (lidar_rings > 0 && (cam.organized || cam.camera_frame))
      throw Error(ErrorKind::kUsage,
                  "--lidar writes an unorganized cloud in the world frame: drop --organized and "
                  "--camera-frame");
    const datasets::Scene scene = datasets::makeScene(name);
    const auto pts = lidar_rings > 0 ? datasets::renderLidar(scene, lidar, place)
                                     : datasets::renderDepth(scene, cam, place);
    if (cam.organized) {
      perception::savePcd(perception::PointCloud(pts, static_cast<std::size_t>(cam.width),
                                                 static_cast<std::size_t>(cam.height)),
                          out);
    } else {
      perception::savePcd(perception::PointCloud(pts), out);
    }
    if (!truth.empty()) {
      const perception::Vec3 com = place.toWorld(0.0, 0.0, scene.com_height + scene.top(0.0, 0.0));
      const perception::Vec3 origin = lidar_rings > 0 ? place.toWorld(lidar.x, lidar.y, lidar.z)
                                                      : place.toWorld(cam.x, cam.y, cam.z);
      const auto dir = place.direction();
      nlohmann::json prof = nlohmann::json::array();
      for (const auto& [s, h] : datasets::exactProfile(scene, -0.5, 4.0, 0.01))
        prof.push_back({s, std::isnan(h) ? nlohmann::json(nullptr) : nlohmann::json(h)});
      nlohmann::json doc = {{"scene", name},
                            {"points", pts.size()},
                            {"com", {com.x, com.y, com.z}},
                            {"direction", {dir.first, dir.second}},
                            {"sensor_origin", {origin.x, origin.y, origin.z}},
                            {"steps_s", scene.steps_x},
                            {"camera_pose", datasets::cameraPose(cam, place)},
                            {"camera_frame", cam.camera_frame},
                            {"profile", prof}};
      pipeline::writeFileAtomically(truth, doc.dump(1) + "\n");
    }
    std::cerr << "footholds-scene: " << name << ": " << pts.size() << " points -> " << out << "\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "footholds-scene: error: " << e.what() << "\n";
    return e.exitCode();
  }
}

}  // namespace

int main(int argc, char** argv) { return doMain(argc, argv); }
