// The cloud's frame: from the frame options (pose, up direction, levelling by the dominant
// plane) or the PCD VIEWPOINT, every point into the z-up world frame (world = R p + t), and
// the checks that catch a cloud given in the wrong frame.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>

#include "perception/options.h"
#include "perception/point_cloud.h"
#include "perception/push_plane.h"

namespace footholds::perception {

/// How a cloud was put into the world frame.
struct FrameInfo {
  std::string source = "none";  ///< "pose", "up", "level", "viewpoint" or "none"
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< R, row-major
  std::array<double, 3> translation{0, 0, 0};                 ///< t [m]
  std::size_t zero_points = 0;  ///< invalid (0, 0, 0) returns set aside
  /// The dominant plane's angle from horizontal [deg] in the world frame, when estimated.
  std::optional<double> ground_tilt_deg;
  /// The frame's origin in the world (where the sensor is when nothing else says).
  [[nodiscard]] Vec3 origin() const { return {translation[0], translation[1], translation[2]}; }
};

/// The rotation of a unit quaternion (qx, qy, qz, qw), row-major.
std::array<double, 9> quaternionMatrix(double qx, double qy, double qz, double qw);

/// The least rotation taking the direction `up` to +z, row-major.
std::array<double, 9> rotationToUp(const std::array<double, 3>& up);

/// Puts a loaded cloud into the world frame: `frame` when given, else `viewpoint` (the PCD
/// VIEWPOINT as x, y, z, qx, qy, qz, qw) when it is not the identity, else as it is (not
/// copied). With `drop_zero`, returns at exactly (0, 0, 0) are counted and, when the cloud is
/// transformed, become NaN first (an organized cloud keeps its layout). @throws Error (input) when
/// levelling finds no plane.
PointCloud cloudToWorld(const PointCloud& in, const FrameOptions& frame,
                        const std::optional<std::array<double, 7>>& viewpoint, bool drop_zero,
                        FrameInfo* info);

/// The angle [deg] from horizontal of the cloud's dominant plane (sample consensus on a
/// subsample of its finite points), or nothing when no plane holds a fifth of them. When a
/// near-horizontal plane (within 5 deg) holds a third as many points as the dominant one, its
/// angle instead: a z-up staircase, whose nosings can line up on a steeper plane.
/// With `valid` (from a pass over this cloud, e.g. scanCloud), the same points are picked by
/// rank, without a pass of its own.
std::optional<double> dominantPlaneTilt(const PointCloud& cloud,
                                        const ValidPoints* valid = nullptr);

}  // namespace footholds::perception
