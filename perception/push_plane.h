// The push plane (docs/INTERFACES.md, "Frames"): the vertical plane through the CoM p
// containing the horizontal velocity direction d. Plane coordinates of a world point q:
// s = (q - p) . (dx, dy, 0), z = q.z; lateral offset l = (q - p) . (-dy, dx, 0).
#pragma once

#include <optional>
#include <utility>

namespace footholds::perception {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

class PushPlane {
 public:
  /// @param com_W CoM in the world frame [m]; @param vel_W its velocity [m/s];
  /// @param direction optional horizontal push direction (dx, dy), normalised here; without
  /// it d is the horizontal velocity direction.
  /// @throws Error (usage) for non-finite input, or a zero horizontal velocity without a
  /// direction, or a zero direction.
  static PushPlane make(const Vec3& com_W, const Vec3& vel_W,
                        const std::optional<std::pair<double, double>>& direction = {});

  [[nodiscard]] const Vec3& com() const { return com_; }
  [[nodiscard]] const Vec3& velocity() const { return vel_; }
  [[nodiscard]] double dx() const { return dx_; }
  [[nodiscard]] double dy() const { return dy_; }
  /// Along-plane coordinate s of a world point.
  [[nodiscard]] double s(double x, double y) const {
    return (x - com_.x) * dx_ + (y - com_.y) * dy_;
  }
  /// Signed lateral distance from the plane.
  [[nodiscard]] double lateral(double x, double y) const {
    return -(x - com_.x) * dy_ + (y - com_.y) * dx_;
  }
  /// World point of plane coordinates (s, z) (on the plane, l = 0).
  [[nodiscard]] Vec3 toWorld(double s, double z) const {
    return {com_.x + s * dx_, com_.y + s * dy_, z};
  }
  /// The 2D capture state: x0 = 0, z0 = p.z, vx0 = velocity along d, vz0 = vz.
  [[nodiscard]] double vx() const { return vel_.x * dx_ + vel_.y * dy_; }

 private:
  Vec3 com_, vel_;
  double dx_ = 1.0, dy_ = 0.0;
};

}  // namespace footholds::perception
