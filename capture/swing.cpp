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

/// The fall's step in units of 1 / rate (rate = sqrt(theta'^2 + 4 g / L) + sqrt(g / L), above
/// the pendulum's fastest angular rate): its Taylor series of order kOrder (swing.h) then
/// converges to rounding within the step.
constexpr double kStepRate = 0.3;
constexpr double kPi = 3.14159265358979323846;
/// The least height of the CoM over the stance foot [m].
constexpr double kMinLeg = 0.01;
/// The most steps a fall may take (a fast CoM over a short leg needs many): a fall of
/// 8e4 / rate seconds (what 4e6 of the earlier 1 / (50 rate) steps covered).
constexpr double kMaxSteps = 8e4 / kStepRate;

/// The first point of (lo, hi] where f turns positive, f(lo) <= 0 < f(hi) given as flo, fhi:
/// the Illinois variant of regula falsi, a bisection whenever the bracket fails to halve,
/// down to a bracket of 1e-15 of hi (or 1e-16 s): hi is returned (and the bracket's lo, where f
/// is still <= 0, in *last_below).
template <class F>
double firstCrossing(F&& f, double lo, double hi, double flo, double fhi,
                     double* last_below = nullptr) {
  int side = 0;  // which end was kept last: -1 lo, +1 hi
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, hi) && hi - lo > 1e-16; ++it) {
    const double width = hi - lo;
    double x = (lo * fhi - hi * flo) / (fhi - flo);
    if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);
    const double fx = f(x);
    if (fx > 0.0) {
      hi = x;
      fhi = fx;
      if (side == +1) flo *= 0.5;
      side = +1;
    } else {
      lo = x;
      flo = fx;
      if (side == -1) fhi *= 0.5;
      side = -1;
    }
    if (hi - lo > 0.5 * width) {  // a bisection too
      const double mid = 0.5 * (lo + hi), fm = f(mid);
      (fm > 0.0 ? hi : lo) = mid;
      (fm > 0.0 ? fhi : flo) = fm;
    }
  }
  if (last_below) *last_below = lo;
  return hi;
}

/// 1 / (m + 1), for the series' recurrences (products, not divisions).
constexpr double kInverse[] = {1.0,      1.0 / 2,  1.0 / 3,  1.0 / 4,  1.0 / 5,
                               1.0 / 6,  1.0 / 7,  1.0 / 8,  1.0 / 9,  1.0 / 10,
                               1.0 / 11, 1.0 / 12, 1.0 / 13, 1.0 / 14, 1.0 / 15};
static_assert(sizeof kInverse / sizeof kInverse[0] >= Fall::kOrder, "kInverse too short");

/// theta at tau into a step whose series is a (Horner's rule), and its rate theta'.
double series(const double* a, double tau) {
  double v = a[Fall::kOrder];
  for (int m = Fall::kOrder - 1; m >= 0; --m) v = v * tau + a[m];
  return v;
}
double seriesRate(const double* a, double tau) {
  double v = Fall::kOrder * a[Fall::kOrder];
  for (int m = Fall::kOrder - 1; m >= 1; --m) v = v * tau + m * a[m];
  return v;
}

void checkSteps(double t_max, double step) {
  FOOTHOLDS_REQUIRE(t_max / step <= kMaxSteps,
                    "a swing of " + show(t_max) + " s would need " + show(t_max / step) +
                        " integration steps of the fall (more than " + show(kMaxSteps) +
                        "): a shorter swing, a "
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
  if (max_step)
    FOOTHOLDS_REQUIRE(std::isfinite(*max_step) && *max_step > 0.0 && *max_step <= 100.0,
                      prefix + "max_step must be in (0, 100] m (got " + show(*max_step) + ")");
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
    step_ = kStepRate / rate;
    checkSteps(t_max, step_);
    const auto n = static_cast<std::size_t>(std::ceil(t_max / step_)) + 1;
    const double k = g / length_;
    coeffs_.reserve(std::min<std::size_t>(n + 1, 1u << 12) * kStride);
    step_x_.reserve(std::min<std::size_t>(n + 2, 1u << 12));
    step_omega_.reserve(std::min<std::size_t>(n + 2, 1u << 12));
    // Each step: the Taylor series of theta about its start, from the recurrences of
    // theta'' = k s, s' = c theta', c' = -s theta' (s = sin theta, c = cos theta).
    double th = theta, om = omega;
    for (std::size_t i = 0; i <= n; ++i) {
      const std::size_t at = coeffs_.size();
      coeffs_.resize(at + kStride);
      double* a = &coeffs_[at];
      double sc[kOrder + 1], cc[kOrder + 1], da[kOrder + 1];  // s_n, c_n, (n + 1) a_{n+1}
      a[0] = th;
      a[1] = om;
      sc[0] = std::sin(th);
      cc[0] = std::cos(th);
      a[kOrder + 1] = cc[0];
      step_x_.push_back(stance.x + length_ * sc[0]);
      step_omega_.push_back(om);
      step_theta_.push_back({th, sc[0], cc[0]});
      da[0] = om;
      for (int m = 0; m + 2 <= kOrder; ++m) {
        a[m + 2] = k * sc[m] * kInverse[m] * kInverse[m + 1];
        da[m + 1] = (m + 2.0) * a[m + 2];
        double ss = 0.0, cs = 0.0;
        for (int j = 0; j <= m; ++j) {
          ss += cc[m - j] * da[j];
          cs -= sc[m - j] * da[j];
        }
        sc[m + 1] = ss * kInverse[m];
        cc[m + 1] = cs * kInverse[m];
      }
      // Fallen: the CoM at the stance foot's height within this step (no step lands after).
      const double end_theta = series(a, step_);
      if (std::fabs(end_theta) >= 0.5 * kPi) {
        // (|theta| - pi / 2 from below; the step's start is below it.)
        auto above = [&](double tau) { return std::fabs(series(a, tau)) - 0.5 * kPi; };
        double lo = 0.0;  // the last time before: |theta| <= pi / 2
        firstCrossing(above, 0.0, step_, above(0.0), above(step_), &lo);
        // (Strictly inside this step: the steps' starts after it hold no series.)
        t_max_ = std::min({t_max_, static_cast<double>(i) * step_ + lo,
                           std::nextafter(static_cast<double>(i + 1) * step_, 0.0)});
        break;
      }
      th = end_theta;
      om = seriesRate(a, step_);
      if (static_cast<double>(i + 1) * step_ > t_max_) break;
    }
    {  // the last step's end (t_max, or where the CoM fell)
      const std::size_t last = coeffs_.size() / kStride - 1;
      const double tau = t_max_ - static_cast<double>(last) * step_;
      const double th_end = series(&coeffs_[last * kStride], tau);
      step_x_.push_back(stance.x + length_ * std::sin(th_end));
      step_omega_.push_back(seriesRate(&coeffs_[last * kStride], tau));
      step_theta_.push_back({th_end, std::sin(th_end), std::cos(th_end)});
    }
    // The leg's force and the friction cone, from the stored samples (refined between two).
    const double mu = friction_ ? std::atan(*friction_) : 0.0;
    // theta' changes sign at most once along a fall (theta'' has the sign of theta): where it
    // does, theta turns, and |theta - psi| may peak between two steps' starts.
    double turn = kInf;
    for (std::size_t i = 0; i + 1 < step_omega_.size(); ++i) {
      if ((step_omega_[i] > 0.0) == (step_omega_[i + 1] > 0.0)) continue;
      const double* a = &coeffs_[i * kStride];
      double lo = 0.0, hi = std::min(step_, t_max_ - static_cast<double>(i) * step_);
      const bool rising = step_omega_[i] > 0.0;
      for (int it = 0; it < 60 && hi - lo > 1e-16 * std::max(1.0, hi); ++it) {
        const double mid = 0.5 * (lo + hi);
        ((seriesRate(a, mid) > 0.0) == rising ? lo : hi) = mid;
      }
      turn = static_cast<double>(i) * step_ + lo;
      break;
    }
    // The leg's force per unit mass, g cos theta - L theta'^2, has the derivative
    // -3 g theta' sin theta: it rises while theta and theta' differ in sign and falls after,
    // so once negative it stays so, and the steps' starts find where it turns negative.
    force_lost_ = firstPositive(
        [&](std::size_t i) {
          if ((i + 1) * kStride > coeffs_.size()) return -legForce(static_cast<double>(i) * step_);
          const double* a = &coeffs_[i * kStride];
          return -(g_ * a[kOrder + 1] - length_ * a[1] * a[1]);
        },
        [&](double t) { return -legForce(t); }, kInf);
    // |theta - psi| - atan(mu): monotone pieces between theta's turn and its crossing of psi,
    // so the steps' starts and the turn find where it turns positive.
    if (friction_)
      friction_lost_ = firstPositive(
          [&](std::size_t i) {
            const double th = (i + 1) * kStride > coeffs_.size()
                                  ? angleAt(static_cast<double>(i) * step_).theta
                                  : coeffs_[i * kStride];
            return std::fabs(th - psi_) - mu;
          },
          [&](double t) { return std::fabs(angleAt(t).theta - psi_) - mu; }, turn);
    return;
  }
  if (friction_)
    friction_lost_ =
        firstPositive([&](std::size_t i) { return frictionExcess(static_cast<double>(i) * step_); },
                      [&](double t) { return frictionExcess(t); }, kInf);
}

Fall::Angle Fall::angleAt(double t) const {
  // The Taylor series of the step holding t, about the step's start.
  const std::size_t steps = coeffs_.size() / kStride;
  const auto i =
      std::min(steps - 1, static_cast<std::size_t>(std::max(0.0, std::floor(t / step_))));
  const double* a = &coeffs_[i * kStride];
  const double tau = t - static_cast<double>(i) * step_;
  // theta and theta' by Horner's rule in one pass (two independent chains).
  double v = a[kOrder], r = kOrder * a[kOrder];
  for (int m = kOrder - 1; m >= 1; --m) {
    v = v * tau + a[m];
    r = r * tau + m * a[m];
  }
  return {v * tau + a[0], r};
}

std::optional<std::size_t> Fall::stepMovingAlong(double t, double sigma) const {
  if (model_ != SwingModel::kPendulum || !(t >= 0.0 && t <= t_max_)) return std::nullopt;
  const std::size_t steps = coeffs_.size() / kStride;
  const auto i = std::min(steps - 1, static_cast<std::size_t>(std::floor(t / step_)));
  // theta' changes sign at most once along a fall (theta'' has the sign of theta): the same
  // sign at both ends of the step holds all through it, and so does x's motion (x' = L
  // theta' cos theta, cos theta > 0 before the CoM has fallen).
  if (!(sigma * step_omega_[i] > 0.0 && sigma * step_omega_[i + 1] > 0.0)) return std::nullopt;
  return i;
}

double Fall::forwardBound(double t, double sigma) const {
  const std::optional<std::size_t> i = stepMovingAlong(t, sigma);
  return i ? sigma * step_x_[*i] : -kInf;
}

bool Fall::beyondReach(double t, double sigma, double x, double zb, double g) const {
  const std::optional<std::size_t> step = stepMovingAlong(t, sigma);
  if (!step) return false;
  const std::size_t i = *step;
  // Within the step theta moves one way (theta' keeps its sign) and u = sigma theta with it;
  // the bound needs u not to cross 0 in the step.
  const StepAngle& p = step_theta_[i];
  const StepAngle& q = step_theta_[i + 1];
  const double u0 = sigma * p.theta, u1 = sigma * q.theta;
  if ((u0 < 0.0) != (u1 < 0.0) && u0 != 0.0 && u1 != 0.0) return false;
  // The forward distance D = sigma (x - X) over the step, X the CoM's x (monotone).
  const double d_lo = sigma * x - sigma * step_x_[i + 1];
  const double d_hi = sigma * x - sigma * step_x_[i];
  if (!(d_lo > 0.0)) return false;
  // At touchdown: vx = L theta' cos theta, and the path's slope vz / |vx| = -tan u, so
  // 2 vx^2 H = 2 L^2 theta'^2 cos^2 u ((zs - zb) + L cos u - tan u D). Its bound over the step:
  // theta'^2 at its largest (an end), cos u at its largest, tan u D at its least.
  const double w2 =
      std::max(step_omega_[i] * step_omega_[i], step_omega_[i + 1] * step_omega_[i + 1]);
  const double c_max = std::max(p.cos, q.cos);
  const double t0 = sigma * p.sin / p.cos, t1 = sigma * q.sin / q.cos;  // tan u at the ends
  const double tan_d = std::min({t0 * d_lo, t0 * d_hi, t1 * d_lo, t1 * d_hi});
  const double h_max = std::max(0.0, (stance_.z - zb) + length_ * c_max - tan_d);
  const double bound = 2.0 * length_ * length_ * w2 * c_max * c_max * h_max;
  // No capture when g D^2 >= 2 vx^2 H (exactCurvature's test), with a margin for rounding.
  return g * d_lo * d_lo > bound * (1.0 + 1e-9) + 1e-12;
}

State Fall::at(double t) const {
  t = std::clamp(t, 0.0, t_max_);
  if (t == 0.0) {
    // The push's own position, its velocity less what the model drops.
    if (model_ == SwingModel::kLip) return {push_.x, push_.z, push_.vx, 0.0};
    const double th = coeffs_[0], v = length_ * coeffs_[1];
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
double Fall::firstPositive(Fk&& at_sample, Ft&& at_time, double also) const {
  if (at_sample(0) > 0.0) return 0.0;
  auto refine = [&](double lo, double hi) {
    return firstCrossing(at_time, lo, hi, at_time(lo), at_time(hi));
  };
  const auto n = static_cast<std::size_t>(std::ceil(t_max_ / step_));
  for (std::size_t i = 1; i <= n; ++i) {
    const double lo = static_cast<double>(i - 1) * step_;
    const double t = std::min(t_max_, static_cast<double>(i) * step_);
    if (also > lo && also < t && at_time(also) > 0.0) return refine(lo, also);
    if ((t == static_cast<double>(i) * step_ ? at_sample(i) : at_time(t)) > 0.0)
      return refine(lo, t);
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
