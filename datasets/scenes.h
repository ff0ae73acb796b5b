// Synthetic scenes for perception tests and benchmarks: height fields (flat, stairs up and
// down, ramp, ditch, blocks) seen by a simulated depth camera with range noise and outliers.
//
// A scene is defined in its local frame, where the push goes along +x from the origin and
// the CoM stands at (0, 0, com_height). `yaw` and `offset` place the whole scene (terrain and
// camera) in the world frame, so that push directions at any yaw can be tested against the
// same exact profile h(s, 0).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "perception/point_cloud.h"

namespace footholds::datasets {

/// A solid box in a scene's local frame (a table top, a handrail): seen from every side,
/// with free space under it.
struct Box {
  double x0, x1, y0, y1, z0, z1;
  [[nodiscard]] bool covers(double x, double y) const {
    return x >= x0 && x <= x1 && y >= y0 && y <= y1;
  }
};

struct Scene {
  std::string name;
  /// Ground height at local (x, y) [m]; NaN where there is no ground.
  std::function<double(double x, double y)> height;
  /// Solid boxes over the ground (rendered; `top` includes them).
  std::vector<Box> boxes;
  /// The highest surface at (x, y): the ground or a box's top [m].
  [[nodiscard]] double top(double x, double y) const;
  /// Local x of the vertical steps of the profile along y = 0 (risers, block and ditch walls).
  std::vector<double> steps_x;
  double com_height = 1.0;  ///< CoM height above local z = 0 [m]
};

/// One of: flat, stairs_up, stairs_down, ramp, ditch, blocks, curb_down, table (a table top
/// 0.7 m over the floor, 3 cm thick, on x in [1.4, 2.2]), handrail (a rail 4 cm square, its top
/// 0.9 m over the floor, along the push line from x = 0.9 to 2.6). @throws Error (usage)
/// otherwise.
Scene makeScene(const std::string& name);
const std::vector<std::string>& sceneNames();

/// Time-of-flight artefacts (as a Kinect v2 shows them), each off at 0.
struct TofArtifacts {
  /// Fraction of the pixels at a depth edge (a 4-neighbour 0.1 m farther or nearer) given a
  /// mixed range between the two surfaces ("flying pixels").
  double flying_fraction = 0.0;
  /// Fraction of the far pixels (true range beyond haze_range, or no return) given a short
  /// low-signal return, uniform in [haze_min, haze_max] along the pixel's ray.
  double haze_fraction = 0.0;
  double haze_range = 5.0, haze_min = 0.6, haze_max = 1.4;  ///< [m]
  /// The share of the image rows, from the top, whose far pixels give haze (1: all rows;
  /// low-signal ghost returns come from the upper rows, which look far or at nothing).
  double haze_rows = 1.0;
  /// A floating haze layer: a pixel whose ray crosses local heights [layer_lo, layer_hi]
  /// before its hit returns, with this probability, a range uniform over that crossing.
  double layer_fraction = 0.0;
  double layer_lo = 0.0, layer_hi = 0.0;  ///< [m], local frame
  double dropout = 0.0;                   ///< fraction of pixels returned invalid
};

/// A pinhole depth camera in the scene's local frame, looking along +x and pitched down.
struct DepthCamera {
  double x = -0.2, y = 0.0, z = 1.3;        ///< position [m]
  double pitch_deg = 35.0;                  ///< downwards [deg]
  int width = 160, height = 120;            ///< pixels
  double hfov_deg = 87.0, vfov_deg = 58.0;  ///< field of view (a RealSense D435)
  double max_range = 8.0;                   ///< [m]
  double range_noise = 0.004;               ///< standard deviation of the range [m]
  double outlier_fraction = 0.0;  ///< fraction of returns replaced by spurious ones in mid-air
  std::uint64_t seed = 1;
  TofArtifacts tof;
  /// One point per pixel, row by row (width x height), invalid pixels as (0, 0, 0) of the
  /// output frame: an organized cloud, as depth cameras record.
  bool organized = false;
  /// Points in the camera's optical frame (x right, y down, z forward) instead of the world.
  bool camera_frame = false;
};

/// A spinning multi-beam lidar in the scene's local frame: rings of evenly spaced elevation.
struct SpinningLidar {
  double x = 0.0, y = 0.0, z = 1.8;             ///< position [m]
  int rings = 32;                               ///< beams
  double fov_lo_deg = -25.0, fov_hi_deg = 5.0;  ///< elevation of the lowest and highest beam
  double azimuth_step_deg = 0.2;
  /// The sector swept, about local +x [deg] (the whole turn by default).
  double azimuth_min_deg = -180.0, azimuth_max_deg = 180.0;
  double max_range = 8.0, range_noise = 0.01;  ///< [m]
  std::uint64_t seed = 1;
};

/// World placement of a scene: rotate about z by yaw, then translate.
struct Placement {
  double yaw_deg = 0.0;
  double offset_x = 0.0, offset_y = 0.0;
  [[nodiscard]] perception::Vec3 toWorld(double x, double y, double z) const;
  /// The push direction in the world (local +x).
  [[nodiscard]] std::pair<double, double> direction() const;
};

/// Renders the scene: one point per pixel whose ray hits the ground (world frame), or as
/// cam.organized / cam.camera_frame say.
std::vector<perception::Point3f> renderDepth(const Scene& scene, const DepthCamera& cam,
                                             const Placement& place = {});

/// The camera's optical frame in the world: x, y, z, qx, qy, qz, qw (world = R p + t), the
/// form of --pose.
std::array<double, 7> cameraPose(const DepthCamera& cam, const Placement& place = {});

/// Renders the scene as a spinning lidar sees it (world frame, unorganized).
std::vector<perception::Point3f> renderLidar(const Scene& scene, const SpinningLidar& lidar,
                                             const Placement& place = {});

/// The exact profile h(s, 0) along the push line at spacing `step`, from s0 to s1 (NaN where
/// no ground).
std::vector<std::pair<double, double>> exactProfile(const Scene& scene, double s0, double s1,
                                                    double step);

/// The benchmarks' 300k-point frame: stairs_up seen by a 704x528 depth camera, the scene at
/// yaw 30 deg, written to `path` as a PCD. The CoM stands at (0, 0, 1).
struct BenchmarkFrame {
  std::string path;
  perception::Vec3 sensor_origin;       ///< the camera's position in the world
  std::pair<double, double> direction;  ///< the push direction of the scene (local +x)
};
BenchmarkFrame writeBenchmarkFrame(const std::string& path);

}  // namespace footholds::datasets
