#include "capture/shooting.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "capture/exact.h"
#include "common/error.h"

namespace footholds::capture {

void ShootingOptions::validate(const std::string& prefix) const {
  auto positive = [&](double v, const char* name) {
    FOOTHOLDS_REQUIRE(std::isfinite(v) && v > 0.0,
                      prefix + name + " must be a positive number (got " + std::to_string(v) + ")");
  };
  positive(dt, "dt");
  positive(position_tolerance, "position_tolerance");
  positive(velocity_tolerance, "velocity_tolerance");
  positive(horizon, "horizon");
  if (!(horizon / dt <= kMaxStepsPerShot)) {
    char b[96];
    std::snprintf(b, sizeof b, " (horizon %g, dt %g)", horizon, dt);
    throw Error(ErrorKind::kUsage, prefix + "horizon / " + prefix +
                                       "dt is more than 1e6 integration steps per shot" + b);
  }
  FOOTHOLDS_REQUIRE(
      max_iterations >= 1 && max_iterations <= 10000,
      prefix + "max_iterations must be in [1, 10000] (got " + std::to_string(max_iterations) + ")");
  FOOTHOLDS_REQUIRE(std::isfinite(com_height_search.lo) && std::isfinite(com_height_search.hi) &&
                        com_height_search.lo > 0.0 && com_height_search.lo < com_height_search.hi,
                    prefix + "com_height_search must be [lo, hi] with 0 < lo < hi");
}

Shot shoot(const ComPath& path, double x0, double xd0, Point2 base, double g,
           const ShootingOptions& opt) {
  Shot shot;
  double x = x0;
  double v = xd0;
  if (!(pendulumDenominator(path, x, base) > 0.0)) {
    shot.outcome = ShotOutcome::kTangency;
    shot.x = x;
    shot.xd = v;
    return shot;
  }
  auto acc = [&](double xi, double vi) { return horizontalAcceleration(path, xi, vi, base, g); };
  // Fixed step dt, shortened (halved, down to dt / 4096) where the speed would change by more
  // than 5% within one step: eq. (3) is stiff for strongly curved paths (large a z'' xd^2),
  // where a fixed step loses orbital energy. Elsewhere |xdd| dt / |xd| ~ omega dt << 0.05.
  const double dt_min = opt.dt / 4096.0;
  const long max_steps = static_cast<long>(std::ceil(opt.horizon / opt.dt)) * 8 + 4096;
  double t = 0.0;
  for (long i = 1; t < opt.horizon && i <= max_steps; ++i) {
    const double k1v = acc(x, v);
    double dt = std::min(opt.dt, opt.horizon - t);
    // ... and where one step would cover more than a quarter of the way to the base, so that
    // a fast CoM cannot jump over it (or land in the capture box by chance).
    const double gap = std::max(std::fabs(base.x - x), opt.position_tolerance);
    auto tooLong = [&](double h) {
      return std::fabs(k1v) * h > 0.05 * (std::fabs(v) + opt.velocity_tolerance) ||
             std::fabs(v) * h > 0.25 * gap;
    };
    while (tooLong(dt) && dt > dt_min) dt *= 0.5;
    if (tooLong(dt)) {  // too stiff to resolve even at dt / 4096: no verdict, never a false one
      shot.outcome = ShotOutcome::kHorizon;
      return shot;
    }
    // Classic RK4 on (x, xd), paper eq. (3).
    const double k1x = v;
    const double k2x = v + 0.5 * dt * k1v;
    const double k2v = acc(x + 0.5 * dt * k1x, k2x);
    const double k3x = v + 0.5 * dt * k2v;
    const double k3v = acc(x + 0.5 * dt * k2x, k3x);
    const double k4x = v + dt * k3v;
    const double k4v = acc(x + dt * k3x, k4x);
    x += dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    v += dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    t += dt;
    shot.steps = static_cast<int>(i);
    shot.t = t;
    shot.x = x;
    shot.xd = v;
    if (!std::isfinite(x) || !std::isfinite(v) || !(pendulumDenominator(path, x, base) > 0.0)) {
      shot.outcome = ShotOutcome::kTangency;
      return shot;
    }
    if (std::fabs(base.x - x) < opt.position_tolerance && std::fabs(v) < opt.velocity_tolerance) {
      shot.outcome = ShotOutcome::kCaptured;
      return shot;
    }
    if (x > base.x) {
      shot.outcome = ShotOutcome::kOvershoot;
      return shot;
    }
    if (v < 0.0) {
      shot.outcome = ShotOutcome::kUndershoot;
      return shot;
    }
  }
  shot.outcome = ShotOutcome::kHorizon;
  return shot;
}

Range searchRange(const ShootingOptions& opt, const std::optional<Range>& com_height) {
  if (!com_height) return opt.com_height_search;
  // A kinematic limit narrows the search; an open end falls back to the search range.
  Range r = opt.com_height_search;
  if (std::isfinite(com_height->lo)) r.lo = std::max(com_height->lo, 1e-9);
  if (std::isfinite(com_height->hi)) r.hi = com_height->hi;
  return r;
}

ShootingResult shootingCurvature(const State& s, Point2 base, double g, const ShootingOptions& opt,
                                 const std::optional<Range>& com_height) {
  ShootingResult r;
  if (s.vx == 0.0) return r;
  const ForwardFrame f = ForwardFrame::of(s, g);
  const double d = f.distance(base.x);
  if (!(d > 0.0)) return r;
  const double H = f.z0 + f.b * d - base.z;
  if (!(H > 0.0)) return r;  // the base is above the initial tangent: tangency from the start
  // gamma = a D^2 + H in [z_min, z_max] gives the a range (paper Sec. III-C, Fig. 7).
  const Range z = searchRange(opt, com_height);
  double a_min = (z.lo - H) / (d * d);
  double a_max = (z.hi - H) / (d * d);
  const Point2 base_f{d, base.z};
  double a = a_max;
  for (int i = 1; i <= opt.max_iterations; ++i) {
    r.iterations = i;
    const ParabolaPath path(a, f.b, 0.0, f.z0);
    const Shot shot = shoot(path, 0.0, f.speed, base_f, g, opt);
    switch (shot.outcome) {
      case ShotOutcome::kCaptured:
        r.found = true;
        r.value = a;
        return r;
      case ShotOutcome::kOvershoot:
      case ShotOutcome::kTangency:  // the CoM falls through: a is too low
        if (i == 1) return r;
        a_min = a;
        break;
      case ShotOutcome::kUndershoot:
        a_max = a;
        break;
      case ShotOutcome::kHorizon:
        return r;
    }
    a = 0.5 * (a_min + a_max);
  }
  return r;
}

ShootingResult shootingCapturePoint(const ComPath& path, const State& s, Point2 p1, Point2 p2,
                                    double g, const ShootingOptions& opt) {
  ShootingResult r;
  if (s.vx == 0.0 || p1.x == p2.x) return r;
  const ForwardFrame f = ForwardFrame::of(s, g);
  // Forward frame: D = sigma (x - x0); the path is mirrored when moving towards -x.
  const MirroredPath mirrored(path, f.x0);
  const ComPath& pf = f.sigma > 0.0 ? path : static_cast<const ComPath&>(mirrored);
  const double x0f = f.x0;  // mirroring about x0 keeps x0 fixed
  double xa = f.sigma > 0.0 ? p1.x : 2.0 * f.x0 - p1.x;
  double xc = f.sigma > 0.0 ? p2.x : 2.0 * f.x0 - p2.x;
  double za = p1.z;
  double zc = p2.z;
  if (xa > xc) {
    std::swap(xa, xc);
    std::swap(za, zc);
  }
  if (!(xc > x0f)) return r;
  const double slope = (zc - za) / (xc - xa);
  auto terrain = [&](double x) { return za + slope * (x - xa); };
  double p0 = std::max(xa, x0f);
  double pfar = xc;
  double xb = pfar;
  for (int i = 1; i <= opt.max_iterations; ++i) {
    r.iterations = i;
    const Point2 base{xb, terrain(xb)};
    const Shot shot = shoot(pf, x0f, f.speed, base, g, opt);
    bool too_far = false;
    switch (shot.outcome) {
      case ShotOutcome::kCaptured:
        r.found = true;
        r.value = f.sigma > 0.0 ? xb : 2.0 * f.x0 - xb;
        r.z = base.z;
        return r;
      case ShotOutcome::kOvershoot:
        if (i == 1) return r;
        p0 = xb;
        break;
      case ShotOutcome::kTangency:
        // At the start: the base is above the path's tangent, too far along a rising segment.
        // Later: the CoM fell through, as when overshooting.
        too_far = shot.steps == 0;
        if (!too_far) {
          if (i == 1) return r;
          p0 = xb;
        }
        break;
      case ShotOutcome::kUndershoot:
        too_far = true;
        break;
      case ShotOutcome::kHorizon:
        return r;
    }
    if (too_far) pfar = xb;
    xb = 0.5 * (p0 + pfar);
  }
  return r;
}

}  // namespace footholds::capture
