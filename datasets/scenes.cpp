#include "datasets/scenes.h"

#include <cmath>
#include <limits>
#include <random>

#include "capture/error.h"

namespace footholds::datasets {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Ground exists on x in [-1, 6], y in [-2.5, 2.5] (local frame).
bool onGround(double x, double y) { return x >= -1.0 && x <= 6.0 && std::fabs(y) <= 2.5; }

}  // namespace

const std::vector<std::string>& sceneNames() {
  static const std::vector<std::string> names = {"flat", "stairs_up", "stairs_down",
                                                 "ramp", "ditch",     "blocks"};
  return names;
}

Scene makeScene(const std::string& name) {
  Scene s;
  s.name = name;
  if (name == "flat") {
    s.height = [](double x, double y) { return onGround(x, y) ? 0.0 : kNaN; };
  } else if (name == "stairs_up") {
    // Five steps of 0.15 m rise and 0.30 m tread from x = 1.5.
    s.height = [](double x, double y) {
      if (!onGround(x, y)) return kNaN;
      if (x < 1.5) return 0.0;
      return 0.15 * std::min(5.0, std::floor((x - 1.5) / 0.3) + 1.0);
    };
    for (int i = 0; i < 5; ++i) s.steps_x.push_back(1.5 + 0.3 * i);
  } else if (name == "stairs_down") {
    // A landing, then five steps down of 0.15 m, 0.30 m deep, from x = 1.2.
    s.height = [](double x, double y) {
      if (!onGround(x, y)) return kNaN;
      if (x < 1.2) return 0.0;
      return -0.15 * std::min(5.0, std::floor((x - 1.2) / 0.3) + 1.0);
    };
    for (int i = 0; i < 5; ++i) s.steps_x.push_back(1.2 + 0.3 * i);
  } else if (name == "ramp") {
    // 15 degrees up from x = 1.0 to 2.5, then level.
    s.height = [](double x, double y) {
      if (!onGround(x, y)) return kNaN;
      const double t = std::tan(15.0 * kPi / 180.0);
      return x < 1.0 ? 0.0 : (x < 2.5 ? t * (x - 1.0) : t * 1.5);
    };
  } else if (name == "ditch") {
    // A ditch 0.5 m wide and 0.4 m deep at x in [2.0, 2.5]: its bottom is hidden from the
    // camera by the near edge.
    s.height = [](double x, double y) {
      if (!onGround(x, y)) return kNaN;
      return (x >= 2.0 && x <= 2.5) ? -0.4 : 0.0;
    };
    s.steps_x = {2.0, 2.5};
  } else if (name == "blocks") {
    s.height = [](double x, double y) {
      if (!onGround(x, y)) return kNaN;
      if (x >= 1.2 && x <= 1.6 && std::fabs(y) <= 1.0) return 0.20;
      if (x >= 2.2 && x <= 2.5 && std::fabs(y) <= 0.6) return 0.35;
      if (x >= 3.0 && x <= 3.6 && std::fabs(y) <= 1.2) return 0.10;
      return 0.0;
    };
    s.steps_x = {1.2, 1.6, 2.2, 2.5, 3.0, 3.6};
  } else {
    throw Error(ErrorKind::kUsage,
                "unknown scene '" + name + "' (flat, stairs_up, stairs_down, ramp, ditch, blocks)");
  }
  return s;
}

perception::Vec3 Placement::toWorld(double x, double y, double z) const {
  const double c = std::cos(yaw_deg * kPi / 180.0), s = std::sin(yaw_deg * kPi / 180.0);
  return {offset_x + c * x - s * y, offset_y + s * x + c * y, z};
}

std::pair<double, double> Placement::direction() const {
  return {std::cos(yaw_deg * kPi / 180.0), std::sin(yaw_deg * kPi / 180.0)};
}

std::vector<perception::Point3f> renderDepth(const Scene& scene, const DepthCamera& cam,
                                             const Placement& place) {
  std::mt19937_64 rng(cam.seed);
  std::normal_distribution<double> noise(0.0, cam.range_noise);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double cp = std::cos(cam.pitch_deg * kPi / 180.0);
  const double sp = std::sin(cam.pitch_deg * kPi / 180.0);
  const double tx = std::tan(0.5 * cam.hfov_deg * kPi / 180.0);
  const double tz = std::tan(0.5 * cam.vfov_deg * kPi / 180.0);
  auto below = [&](double t, const double d[3]) {
    const double x = cam.x + t * d[0], y = cam.y + t * d[1], z = cam.z + t * d[2];
    const double h = scene.height(x, y);
    return !std::isnan(h) && z <= h;
  };
  std::vector<perception::Point3f> out;
  out.reserve(static_cast<std::size_t>(cam.width) * cam.height);
  const double dt = 0.01;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      // Camera frame: forward, left, up; then pitched down about the left axis.
      const double fl = -tx * (2.0 * u / (cam.width - 1) - 1.0);
      const double fu = tz * (1.0 - 2.0 * v / (cam.height - 1));
      double d[3] = {cp + sp * fu, fl, -sp + cp * fu};
      const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (double& c : d) c /= n;
      double hit = -1.0;
      for (double t = dt; t <= cam.max_range; t += dt) {
        if (!below(t, d)) continue;
        double lo = t - dt, hi = t;  // bisect the crossing (a riser face or the surface)
        for (int i = 0; i < 30; ++i) {
          const double m = 0.5 * (lo + hi);
          (below(m, d) ? hi : lo) = m;
        }
        hit = hi;
        break;
      }
      if (hit < 0.0) continue;
      double t = hit + noise(rng);
      if (cam.outlier_fraction > 0.0 && uni(rng) < cam.outlier_fraction)
        t = 0.3 + (hit - 0.3) * uni(rng);  // a spurious return in mid-air
      const perception::Vec3 w =
          place.toWorld(cam.x + t * d[0], cam.y + t * d[1], cam.z + t * d[2]);
      out.push_back({static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z)});
    }
  }
  return out;
}

std::vector<std::pair<double, double>> exactProfile(const Scene& scene, double s0, double s1,
                                                    double step) {
  std::vector<std::pair<double, double>> p;
  for (long k = 0; s0 + k * step <= s1 + 1e-12; ++k) {
    const double s = s0 + k * step;
    p.emplace_back(s, scene.height(s, 0.0));
  }
  return p;
}

}  // namespace footholds::datasets
