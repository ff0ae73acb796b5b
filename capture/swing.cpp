#include "capture/swing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "capture/polynomial.h"
#include "capture/terrain_index.h"
#include "common/error.h"

namespace footholds::capture {
namespace {

std::string show(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// Steps per unit of the pendulum's fastest rate: RK4's error per step goes as (rate h)^5.
constexpr double kStepsPerRate = 50.0;
constexpr double kPi = 3.14159265358979323846;
/// The least height of the CoM over the stance foot [m].
constexpr double kMinLeg = 0.01;
/// The most integration steps a fall may take (a fast CoM over a short leg needs many).
constexpr double kMaxSteps = 4e6;

void checkSteps(double t_max, double step) {
  FOOTHOLDS_REQUIRE(t_max / step <= kMaxSteps,
                    "a swing of " + show(t_max) + " s would need " + show(t_max / step) +
                        " integration steps of the fall (more than 4e6): a shorter swing, a "
                        "slower CoM or a stance foot farther below it");
}

}  // namespace

SwingModel parseSwingModel(const std::string& name) {
  if (name == "pendulum") return SwingModel::kPendulum;
  if (name == "lip") return SwingModel::kLip;
  throw Error(ErrorKind::kUsage, "unknown swing model '" + name + "' (expected pendulum or lip)");
}

const char* swingModelName(SwingModel m) { return m == SwingModel::kLip ? "lip" : "pendulum"; }

void SwingOptions::validate(const std::string& prefix) const {
  if (!enabled) return;
  FOOTHOLDS_REQUIRE(time.has_value() != max_speed.has_value(),
                    prefix + "time or " + prefix +
                        "max_speed: give exactly one (a fixed swing time, or the law T = "
                        "min_time + |xb - start| / max_speed)");
  auto inRange = [&](double v, double lo, double hi, const char* key) {
    FOOTHOLDS_REQUIRE(
        std::isfinite(v) && v >= lo && v <= hi,
        prefix + key + " must be in [" + show(lo) + ", " + show(hi) + "] (got " + show(v) + ")");
  };
  if (time) inRange(*time, 0.0, kMaxSwingTime, "time");
  inRange(min_time, 0.0, kMaxSwingTime, "min_time");
  if (max_speed) {
    FOOTHOLDS_REQUIRE(std::isfinite(*max_speed) && *max_speed > 0.0 && *max_speed <= 1e3,
                      prefix + "max_speed must be in (0, 1000] m/s (got " + show(*max_speed) + ")");
  }
  inRange(height, 0.0, 10.0, "height");
  inRange(clearance, 0.0, 10.0, "clearance");
  for (const auto& [p, key] : {std::make_pair(stance, "stance"), std::make_pair(start, "start")})
    if (p)
      FOOTHOLDS_REQUIRE(std::isfinite(p->x) && std::isfinite(p->z) && std::fabs(p->x) <= 1e6 &&
                            std::fabs(p->z) <= 1e6,
                        prefix + key + " must be finite and within +-1e6 m");
}

Fall::Fall(const State& push, Point2 stance, SwingModel model, double g, double t_max,
           double stance_slope, std::optional<double> friction)
    : push_(push), stance_(stance), model_(model), g_(g), t_max_(t_max), friction_(friction) {
  FOOTHOLDS_REQUIRE(std::isfinite(t_max) && t_max >= 0.0 && t_max <= kMaxSwingTime,
                    "the swing time must be in [0, 10] s (got " + show(t_max) + ")");
  const double dx = push.x - stance.x, dz = push.z - stance.z;
  FOOTHOLDS_REQUIRE(dz >= kMinLeg, "the CoM (z " + show(push.z) +
                                       ") must be at least 1 cm above the stance foot (z " +
                                       show(stance.z) + ")");
  psi_ = -std::atan(stance_slope);
  if (model == SwingModel::kLip) {
    h_ = dz;
    w_ = std::sqrt(g / h_);
    dropped_ = push.vz;
    step_ = std::min(0.005, 0.02 / w_);
    checkSteps(t_max, step_);
  } else {
    length_ = std::hypot(dx, dz);
    const double theta = std::atan2(dx, dz);
    // The tangential velocity is kept, the radial one (along the leg) dropped.
    const double vt = push.vx * std::cos(theta) - push.vz * std::sin(theta);
    dropped_ = push.vx * std::sin(theta) + push.vz * std::cos(theta);
    const double omega = vt / length_;
    const double rate = std::sqrt(omega * omega + 4.0 * g / length_) + std::sqrt(g / length_);
    step_ = 1.0 / (kStepsPerRate * rate);
    checkSteps(t_max, step_);
    const auto n = static_cast<std::size_t>(std::ceil(t_max / step_)) + 1;
    const double k = g / length_;
    samples_.push_back({theta, omega, k * std::sin(theta)});
    for (std::size_t i = 1; i <= n; ++i) {
      const Angle a = samples_.back();
      // Fallen: the CoM at the stance foot's height (no step lands after that).
      if (std::fabs(a.theta) >= 0.5 * kPi) {
        t_max_ = static_cast<double>(i - 1) * step_;
        break;
      }
      // Classical Runge-Kutta for theta'' = (g / L) sin theta.
      const double h = step_;
      const double k1t = a.omega, k1w = k * std::sin(a.theta);
      const double k2t = a.omega + 0.5 * h * k1w, k2w = k * std::sin(a.theta + 0.5 * h * k1t);
      const double k3t = a.omega + 0.5 * h * k2w, k3w = k * std::sin(a.theta + 0.5 * h * k2t);
      const double k4t = a.omega + h * k3w, k4w = k * std::sin(a.theta + h * k3t);
      const double th = a.theta + h / 6.0 * (k1t + 2.0 * k2t + 2.0 * k3t + k4t);
      samples_.push_back(
          {th, a.omega + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w), k * std::sin(th)});
    }
    // The leg's force and the friction cone, from the stored samples (refined between two).
    const double mu = friction_ ? std::atan(*friction_) : 0.0;
    force_lost_ = firstPositive(
        [&](std::size_t i) {
          const Angle& a = samples_[i];
          return -(g_ * std::cos(a.theta) - length_ * a.omega * a.omega);
        },
        [&](double t) { return -legForce(t); });
    if (friction_)
      friction_lost_ =
          firstPositive([&](std::size_t i) { return std::fabs(samples_[i].theta - psi_) - mu; },
                        [&](double t) { return frictionExcess(t); });
    return;
  }
  if (friction_)
    friction_lost_ =
        firstPositive([&](std::size_t i) { return frictionExcess(static_cast<double>(i) * step_); },
                      [&](double t) { return frictionExcess(t); });
}

Fall::Angle Fall::angleAt(double t) const {
  // Between the stored samples at or around t: the quintic Hermite interpolation of theta from
  // theta, theta' and theta'' = (g / L) sin theta at both (error of order (rate h)^6 / 720,
  // below the integration's), theta' its derivative.
  const auto i = std::min(samples_.size() - 1, static_cast<std::size_t>(std::floor(t / step_)));
  const Angle& a = samples_[i];
  const double h = step_, s = (t - static_cast<double>(i) * h) / h;
  if (!(s > 0.0) || i + 1 >= samples_.size()) return a;
  const Angle& b = samples_[i + 1];
  const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  const double h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5, h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
  const double h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5,
               h3 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
  const double h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5, h5 = 0.5 * s3 - s4 + 0.5 * s5;
  const double d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
               d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
  const double d2 = s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4, d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
  const double d5 = 1.5 * s2 - 4.0 * s3 + 2.5 * s4;
  const double theta = a.theta * h0 + a.omega * h * h1 + a.alpha * h * h * h2 + b.theta * h3 +
                       b.omega * h * h4 + b.alpha * h * h * h5;
  const double omega = (a.theta - b.theta) * d0 / h + a.omega * d1 + a.alpha * h * d2 +
                       b.omega * d4 + b.alpha * h * d5;
  return {theta, omega, 0.0};  // (theta'' unused by the callers)
}

State Fall::at(double t) const {
  t = std::clamp(t, 0.0, t_max_);
  if (t == 0.0) {
    // The push's own position, its velocity less what the model drops.
    if (model_ == SwingModel::kLip) return {push_.x, push_.z, push_.vx, 0.0};
    const double th = samples_.front().theta, v = length_ * samples_.front().omega;
    return {push_.x, push_.z, v * std::cos(th), -v * std::sin(th)};
  }
  if (model_ == SwingModel::kLip) {
    const double c = std::cosh(w_ * t), s = std::sinh(w_ * t);
    const double u = push_.x - stance_.x;
    return {stance_.x + u * c + push_.vx / w_ * s, push_.z, u * w_ * s + push_.vx * c, 0.0};
  }
  const Angle a = angleAt(t);
  const double st = std::sin(a.theta), ct = std::cos(a.theta);
  return {stance_.x + length_ * st, stance_.z + length_ * ct, length_ * a.omega * ct,
          -length_ * a.omega * st};
}

double Fall::legForce(double t) const {
  if (model_ == SwingModel::kLip) {
    const State s = at(t);
    return std::hypot(s.x - stance_.x, h_) / h_;
  }
  const Angle a = angleAt(std::clamp(t, 0.0, t_max_));
  return (g_ * std::cos(a.theta) - length_ * a.omega * a.omega) / g_;
}

double Fall::energy(double t) const {
  if (model_ == SwingModel::kLip) {
    const State s = at(t);
    const double u = s.x - stance_.x;
    return 0.5 * s.vx * s.vx - 0.5 * w_ * w_ * u * u;
  }
  const Angle a = angleAt(std::clamp(t, 0.0, t_max_));
  return 0.5 * length_ * length_ * a.omega * a.omega + g_ * length_ * std::cos(a.theta);
}

double Fall::frictionExcess(double t) const {
  const State s = at(t);
  // The leg's force points from the foot to the CoM; its angle from the terrain's normal.
  const double theta = std::atan2(s.x - stance_.x, s.z - stance_.z);
  return std::fabs(theta - psi_) - std::atan(*friction_);
}

template <class Fk, class Ft>
double Fall::firstPositive(Fk&& at_sample, Ft&& at_time) const {
  if (at_sample(0) > 0.0) return 0.0;
  const auto n = static_cast<std::size_t>(std::ceil(t_max_ / step_));
  for (std::size_t i = 1; i <= n; ++i) {
    const double t = std::min(t_max_, static_cast<double>(i) * step_);
    if ((t == static_cast<double>(i) * step_ ? at_sample(i) : at_time(t)) > 0.0) {
      double lo = static_cast<double>(i - 1) * step_, hi = t;
      for (int k = 0; k < 60 && hi - lo > 1e-15 * std::max(1.0, hi); ++k) {
        const double mid = 0.5 * (lo + hi);
        (at_time(mid) > 0.0 ? hi : lo) = mid;
      }
      return hi;
    }
  }
  return kInf;
}

bool swingClears(const TerrainIndex& terrain, Point2 start, Point2 end, double height,
                 double clearance) {
  const double w = end.x - start.x;
  if (w == 0.0) return true;  // straight down onto the foothold
  const double dz = end.z - start.z;
  const double m = 0.5 * std::fabs(dz) + height;
  const double c = 0.5 * (m + std::sqrt(std::max(0.0, m * m - 0.25 * dz * dz))) - clearance;
  // p(U) = z_s + beta U + alpha U^2, U = x - x_s: the way less the clearance at mid-swing
  // (and less a segment's rise: ground that may lie higher over inferred ground).
  auto alphaOf = [&](double rise) { return -4.0 * (c - rise) / (w * w); };
  auto betaOf = [&](double rise) { return (dz + 4.0 * (c - rise)) / w; };
  const double lo = std::min(start.x, end.x), hi = std::max(start.x, end.x);
  constexpr double kTol = 1e-9;
  return terrain.forEachOverlapping(lo, hi, [&](const TerrainSegment& s) {
    if (s.vertical) {
      if (s.p1.x <= lo || s.p1.x >= hi) return true;  // a riser at either end
      const double u = s.p1.x - start.x;
      return start.z + (betaOf(0.0) + alphaOf(0.0) * u) * u >= s.z_hi - kTol;
    }
    const double p = std::max(lo, s.x_lo) - start.x, q = std::min(hi, s.x_hi) - start.x;
    if (p > q) return true;
    const double k = s.slope();
    // p(U) - segment(U), with segment(U) = z1 + k (x_s + U - x1).
    const double c0 = start.z - s.p1.z - k * (start.x - s.p1.x);
    return quadraticMin(alphaOf(s.rise), betaOf(s.rise) - k, c0, p, q) >= -kTol;
  });
}

}  // namespace footholds::capture
