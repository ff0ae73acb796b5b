// Synthetic scenes for perception tests and benchmarks: height fields (flat, stairs up and
// down, ramp, ditch, blocks) seen by a simulated depth camera with range noise and outliers.
//
// A scene is defined in its local frame, where the push goes along +x from the origin and
// the CoM stands at (0, 0, com_height). `yaw` and `offset` place the whole scene (terrain and
// camera) in the world frame, so that push directions at any yaw can be tested against the
// same exact profile h(s, 0).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "perception/point_cloud.h"

namespace footholds::datasets {

struct Scene {
  std::string name;
  /// Ground height at local (x, y) [m]; NaN where there is no ground.
  std::function<double(double x, double y)> height;
  /// Local x of the vertical steps of the profile along y = 0 (risers, block and ditch walls).
  std::vector<double> steps_x;
  double com_height = 1.0;  ///< CoM height above local z = 0 [m]
};

/// One of: flat, stairs_up, stairs_down, ramp, ditch, blocks. @throws Error (usage) otherwise.
Scene makeScene(const std::string& name);
const std::vector<std::string>& sceneNames();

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
};

/// World placement of a scene: rotate about z by yaw, then translate.
struct Placement {
  double yaw_deg = 0.0;
  double offset_x = 0.0, offset_y = 0.0;
  [[nodiscard]] perception::Vec3 toWorld(double x, double y, double z) const;
  /// The push direction in the world (local +x).
  [[nodiscard]] std::pair<double, double> direction() const;
};

/// Renders the scene: one point per pixel whose ray hits the ground (world frame).
std::vector<perception::Point3f> renderDepth(const Scene& scene, const DepthCamera& cam,
                                             const Placement& place = {});

/// The exact profile h(s, 0) along the push line at spacing `step`, from s0 to s1 (NaN where
/// no ground).
std::vector<std::pair<double, double>> exactProfile(const Scene& scene, double s0, double s1,
                                                    double step);

}  // namespace footholds::datasets
