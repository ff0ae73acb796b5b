#include "datasets/scenes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "common/error.h"

namespace footholds::datasets {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Ground exists on x in [-1, 6], y in [-2.5, 2.5] (local frame).
bool onGround(double x, double y) { return x >= -1.0 && x <= 6.0 && std::fabs(y) <= 2.5; }

}  // namespace

const std::vector<std::string>& sceneNames() {
  static const std::vector<std::string> names = {"flat",      "stairs_up", "stairs_down",
                                                 "ramp",      "ditch",     "blocks",
                                                 "curb_down", "table",     "handrail"};
  return names;
}

double Scene::top(double x, double y) const {
  double h = height(x, y);
  for (const Box& b : boxes)
    if (b.covers(x, y)) h = std::isnan(h) ? b.z1 : std::max(h, b.z1);
  return h;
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
  } else if (name == "curb_down") {
    // A curb 0.15 m down at x = 2.0: the road below it is level.
    s.height = [](double x, double y) {
      if (!onGround(x, y)) return kNaN;
      return x < 2.0 ? 0.0 : -0.15;
    };
    s.steps_x = {2.0};
  } else if (name == "table") {
    s.height = [](double x, double y) { return onGround(x, y) ? 0.0 : kNaN; };
    s.boxes = {{1.4, 2.2, -0.45, 0.45, 0.67, 0.70}};
    s.steps_x = {1.4, 2.2};
    s.com_height = 1.2;
  } else if (name == "handrail") {
    s.height = [](double x, double y) { return onGround(x, y) ? 0.0 : kNaN; };
    s.boxes = {{0.9, 2.6, -0.02, 0.02, 0.86, 0.90}};
    s.steps_x = {0.9, 2.6};
    s.com_height = 1.2;
  } else {
    throw Error(ErrorKind::kUsage,
                "unknown scene '" + name +
                    "' (flat, stairs_up, stairs_down, ramp, ditch, blocks, curb_down, table, "
                    "handrail)");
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

namespace {

/// The entry of a ray into a box (slab method), or -1.
double hitBox(const Box& b, const double o[3], const double d[3]) {
  const double lo[3] = {b.x0, b.y0, b.z0}, hi[3] = {b.x1, b.y1, b.z1};
  double t0 = 0.0, t1 = 1e300;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (o[i] < lo[i] || o[i] > hi[i]) return -1.0;
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], c = (hi[i] - o[i]) / d[i];
    if (a > c) std::swap(a, c);
    t0 = std::max(t0, a), t1 = std::min(t1, c);
  }
  return t0 <= t1 && t0 > 0.0 ? t0 : -1.0;
}

double castGround(const Scene& scene, const double o[3], const double d[3], double max_range);

/// The first hit of a ray with the ground (or a riser face) or a box, or -1.
double castRay(const Scene& scene, const double o[3], const double d[3], double max_range) {
  double t = castGround(scene, o, d, max_range);
  for (const Box& b : scene.boxes) {
    const double tb = hitBox(b, o, d);
    if (tb > 0.0 && tb <= max_range && (t < 0.0 || tb < t)) t = tb;
  }
  return t;
}

/// The first hit of a ray with the ground (or a riser face), or -1: marched, then bisected.
double castGround(const Scene& scene, const double o[3], const double d[3], double max_range) {
  auto below = [&](double t) {
    const double x = o[0] + t * d[0], y = o[1] + t * d[1], z = o[2] + t * d[2];
    const double h = scene.height(x, y);
    return !std::isnan(h) && z <= h;
  };
  for (double t = 0.01, dt = 0.01; t <= max_range; t += dt) {
    if (!below(t)) {
      // Leaving the scene's ground area (local x in [-1, 6], |y| <= 2.5) or below it: no hit.
      const double x = o[0] + t * d[0], y = o[1] + t * d[1], z = o[2] + t * d[2];
      if (z < -3.0 || (x > 6.5 && d[0] > 0) || (x < -1.5 && d[0] < 0) ||
          (std::fabs(y) > 3.0 && y * d[1] > 0))
        return -1.0;
      // Fine steps close above the surface, so that a ray clipping a convex corner (a
      // nosing) by a millimetre is not stepped over.
      const double h = scene.height(x, y);
      const double cap = std::max(0.01, 0.002 * t);
      dt = std::isnan(h) ? cap : std::clamp(0.5 * (z - h), 0.0005, cap);
      continue;
    }
    double lo = t - dt, hi = t;  // bisect the crossing (a riser face or the surface)
    for (int i = 0; i < 34; ++i) {
      const double m = 0.5 * (lo + hi);
      (below(m) ? hi : lo) = m;
    }
    return hi;
  }
  return -1.0;
}

struct Mat3 {
  double m[9];
};

/// Columns: the camera's right, down and forward axes in the scene's local frame.
Mat3 opticalAxes(const DepthCamera& cam) {
  const double cp = std::cos(cam.pitch_deg * kPi / 180.0);
  const double sp = std::sin(cam.pitch_deg * kPi / 180.0);
  // forward (cp, 0, -sp), left (0, 1, 0), up (sp, 0, cp)
  return {{0.0, -sp, cp, -1.0, 0.0, 0.0, 0.0, -cp, -sp}};
}

}  // namespace

std::array<double, 7> cameraPose(const DepthCamera& cam, const Placement& place) {
  const Mat3 a = opticalAxes(cam);
  const double c = std::cos(place.yaw_deg * kPi / 180.0), s = std::sin(place.yaw_deg * kPi / 180.0);
  double R[9];
  for (int col = 0; col < 3; ++col) {
    const double x = a.m[0 * 3 + col], y = a.m[1 * 3 + col], z = a.m[2 * 3 + col];
    R[0 * 3 + col] = c * x - s * y;
    R[1 * 3 + col] = s * x + c * y;
    R[2 * 3 + col] = z;
  }
  // Rotation matrix to quaternion (the largest diagonal term first, for accuracy).
  double qw, qx, qy, qz;
  const double tr = R[0] + R[4] + R[8];
  if (tr > 0) {
    const double k = 2.0 * std::sqrt(1.0 + tr);
    qw = 0.25 * k, qx = (R[7] - R[5]) / k, qy = (R[2] - R[6]) / k, qz = (R[3] - R[1]) / k;
  } else if (R[0] > R[4] && R[0] > R[8]) {
    const double k = 2.0 * std::sqrt(1.0 + R[0] - R[4] - R[8]);
    qw = (R[7] - R[5]) / k, qx = 0.25 * k, qy = (R[1] + R[3]) / k, qz = (R[2] + R[6]) / k;
  } else if (R[4] > R[8]) {
    const double k = 2.0 * std::sqrt(1.0 + R[4] - R[0] - R[8]);
    qw = (R[2] - R[6]) / k, qx = (R[1] + R[3]) / k, qy = 0.25 * k, qz = (R[5] + R[7]) / k;
  } else {
    const double k = 2.0 * std::sqrt(1.0 + R[8] - R[0] - R[4]);
    qw = (R[3] - R[1]) / k, qx = (R[2] + R[6]) / k, qy = (R[5] + R[7]) / k, qz = 0.25 * k;
  }
  const perception::Vec3 t = place.toWorld(cam.x, cam.y, cam.z);
  return {t.x, t.y, t.z, qx, qy, qz, qw};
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
  const double o[3] = {cam.x, cam.y, cam.z};
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  std::vector<double> range(n, -1.0), dirs(3 * n);
  const TofArtifacts& tof = cam.tof;
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      // Camera frame: forward, left, up; then pitched down about the left axis.
      const double fl = -tx * (2.0 * u / (cam.width - 1) - 1.0);
      const double fu = tz * (1.0 - 2.0 * v / (cam.height - 1));
      double d[3] = {cp + sp * fu, fl, -sp + cp * fu};
      const double nn = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
      for (int k = 0; k < 3; ++k) dirs[3 * i + k] = d[k] / nn;
      const double far = std::max(cam.max_range, tof.haze_fraction > 0 ? tof.haze_range + 1 : 0.0);
      const double hit = castRay(scene, o, &dirs[3 * i], far);
      if (tof.layer_fraction > 0.0 && dirs[3 * i + 2] != 0.0) {
        // The floating layer: where the ray crosses its heights before its hit.
        double ta = (tof.layer_lo - o[2]) / dirs[3 * i + 2];
        double tb = (tof.layer_hi - o[2]) / dirs[3 * i + 2];
        if (ta > tb) std::swap(ta, tb);
        ta = std::max(ta, 0.05);
        tb = std::min(tb, hit < 0.0 ? far : hit);
        if (ta < tb && uni(rng) < tof.layer_fraction) {
          range[i] = ta + (tb - ta) * uni(rng);
          continue;
        }
      }
      if (tof.haze_fraction > 0.0 && (hit < 0.0 || hit > tof.haze_range) &&
          v < tof.haze_rows * cam.height && uni(rng) < tof.haze_fraction) {
        range[i] = tof.haze_min + (tof.haze_max - tof.haze_min) * uni(rng);  // low-signal haze
        continue;
      }
      if (hit < 0.0 || hit > cam.max_range) continue;
      double t = hit + noise(rng);
      if (cam.outlier_fraction > 0.0 && uni(rng) < cam.outlier_fraction)
        t = 0.3 + (hit - 0.3) * uni(rng);  // a spurious return in mid-air
      range[i] = t;
    }
  }
  if (tof.flying_fraction > 0.0) {
    // Mixed pixels: a pixel at a depth edge returns a range between its own surface's and
    // its neighbour's.
    const std::vector<double> r0 = range;
    const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
    for (int v = 0; v < cam.height; ++v)
      for (int u = 0; u < cam.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
        if (r0[i] < 0.0) continue;
        for (int k = 0; k < 4; ++k) {
          const int uu = u + du[k], vv = v + dv[k];
          if (uu < 0 || vv < 0 || uu >= cam.width || vv >= cam.height) continue;
          const double rn = r0[static_cast<std::size_t>(vv) * cam.width + uu];
          if (rn < 0.0 || std::fabs(rn - r0[i]) < 0.1) continue;
          if (uni(rng) < tof.flying_fraction) {
            range[i] = r0[i] + (0.15 + 0.7 * uni(rng)) * (rn - r0[i]);
            break;
          }
        }
      }
  }
  const Mat3 axes = opticalAxes(cam);
  std::vector<perception::Point3f> out;
  out.reserve(cam.organized ? n : n / 2);
  for (std::size_t i = 0; i < n; ++i) {
    double t = range[i];
    if (t >= 0.0 && tof.dropout > 0.0 && uni(rng) < tof.dropout) t = -1.0;
    if (t < 0.0) {
      if (cam.organized) out.push_back({0.f, 0.f, 0.f});  // the invalid marker
      continue;
    }
    const double lx = cam.x + t * dirs[3 * i], ly = cam.y + t * dirs[3 * i + 1],
                 lz = cam.z + t * dirs[3 * i + 2];
    if (cam.camera_frame) {
      // p_optical = A^T (p_local - camera): the same in every placement.
      const double dx = lx - cam.x, dy = ly - cam.y, dz = lz - cam.z;
      const double* m = axes.m;
      out.push_back({static_cast<float>(m[0] * dx + m[3] * dy + m[6] * dz),
                     static_cast<float>(m[1] * dx + m[4] * dy + m[7] * dz),
                     static_cast<float>(m[2] * dx + m[5] * dy + m[8] * dz)});
    } else {
      const perception::Vec3 w = place.toWorld(lx, ly, lz);
      out.push_back({static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z)});
    }
  }
  return out;
}

std::vector<perception::Point3f> renderLidar(const Scene& scene, const SpinningLidar& lidar,
                                             const Placement& place) {
  std::mt19937_64 rng(lidar.seed);
  std::normal_distribution<double> noise(0.0, lidar.range_noise);
  const double o[3] = {lidar.x, lidar.y, lidar.z};
  std::vector<perception::Point3f> out;
  const int steps = static_cast<int>(
      std::lround((lidar.azimuth_max_deg - lidar.azimuth_min_deg) / lidar.azimuth_step_deg));
  for (int r = 0; r < lidar.rings; ++r) {
    const double el = (lidar.fov_lo_deg +
                       (lidar.fov_hi_deg - lidar.fov_lo_deg) * r / std::max(1, lidar.rings - 1)) *
                      kPi / 180.0;
    if (el >= 0.0) continue;  // beams at or above the horizon see no ground here
    for (int a = 0; a < steps; ++a) {
      const double az = (lidar.azimuth_min_deg + a * lidar.azimuth_step_deg) * kPi / 180.0;
      const double d[3] = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
      const double hit = castRay(scene, o, d, lidar.max_range);
      if (hit < 0.0) continue;
      const double t = hit + noise(rng);
      const perception::Vec3 w = place.toWorld(o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]);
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

BenchmarkFrame writeBenchmarkFrame(const std::string& path) {
  DepthCamera cam;
  cam.width = 704, cam.height = 528;  // about 300k returns
  const Placement place{30.0, 0.0, 0.0};
  perception::savePcd(perception::PointCloud(renderDepth(makeScene("stairs_up"), cam, place)),
                      path);
  return {path, place.toWorld(cam.x, cam.y, cam.z), place.direction()};
}

}  // namespace footholds::datasets
