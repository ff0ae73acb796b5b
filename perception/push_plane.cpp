#include "perception/push_plane.h"

#include <cmath>
#include <string>

#include "common/error.h"

namespace footholds::perception {

PushPlane PushPlane::make(const Vec3& com_W, const Vec3& vel_W,
                          const std::optional<std::pair<double, double>>& direction) {
  auto finite = [](const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  FOOTHOLDS_REQUIRE(finite(com_W), "--com must be finite");
  FOOTHOLDS_REQUIRE(finite(vel_W), "--vel must be finite");
  PushPlane p;
  p.com_ = com_W;
  p.vel_ = vel_W;
  double dx = vel_W.x, dy = vel_W.y;
  if (direction) {
    dx = direction->first;
    dy = direction->second;
    FOOTHOLDS_REQUIRE(std::isfinite(dx) && std::isfinite(dy) && std::hypot(dx, dy) > 1e-9,
                      "--direction must be a non-zero horizontal direction DX,DY");
  } else {
    FOOTHOLDS_REQUIRE(std::hypot(dx, dy) > 1e-9,
                      "the horizontal velocity is zero, so the push plane is undefined: give "
                      "--direction DX,DY");
  }
  const double n = std::hypot(dx, dy);
  p.dx_ = dx / n;
  p.dy_ = dy / n;
  return p;
}

}  // namespace footholds::perception
