#include "capture/enumerate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "capture/exact.h"
#include "capture/polynomial.h"
#include "common/error.h"

namespace footholds::capture {
namespace {

std::string show(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

constexpr double kPi = 3.14159265358979323846;

/// Everything about the problem that does not change from one candidate to the next.
struct Context {
  const TerrainIndex& terrain;
  const Limits& limits;
  ForwardFrame f;
  double b_world = 0.0;
  double tan_max_slope = kInf;

  Context(const TerrainIndex& t, const State& s, double g, const Limits& l)
      : terrain(t), limits(l), f(ForwardFrame::of(s, g)), b_world(s.vz / s.vx) {
    if (l.max_slope && *l.max_slope < 90.0) tan_max_slope = std::tan(*l.max_slope * kPi / 180.0);
  }
  /// The same terrain and limits from another state (a touchdown): no limit recomputed.
  Context(const Context& other, const State& s, double g)
      : terrain(other.terrain),
        limits(other.limits),
        f(ForwardFrame::of(s, g)),
        b_world(s.vz / s.vx),
        tan_max_slope(other.tan_max_slope) {}
};

/// Whether the CoM path z(x) = a u^2 + b u + z0 (u = x - x0) stays at least `margin` above
/// every terrain segment between the CoM and the foothold, each raised by its rise.
bool clearanceHolds(const Context& c, double a, double xb, double margin) {
  const double x0 = c.f.x0;
  const double z0 = c.f.z0;
  const double b = c.b_world;
  const double lo = std::min(x0, xb);
  const double hi = std::max(x0, xb);
  const double path_min = quadraticMin(a, b, z0, lo - x0, hi - x0);
  if (path_min - c.terrain.maxHeightBound(lo, hi) >= margin) return true;  // quick accept
  auto path = [&](double x) {
    const double u = x - x0;
    return (a * u + b) * u + z0;
  };
  return c.terrain.forEachOverlapping(lo, hi, [&](const TerrainSegment& s) {
    if (s.vertical) return path(s.p1.x) - s.z_hi >= margin;
    const double p = std::max(lo, s.x_lo) - x0;
    const double q = std::min(hi, s.x_hi) - x0;
    const double k = s.slope();
    // path - segment = a u^2 + (b - k) u + (z0 - z1 - k (x0 - x1)).
    const double c0 = z0 - s.p1.z - k * (x0 - s.p1.x);
    return quadraticMin(a, b - k, c0, p, q) >= margin + s.rise;
  });
}

}  // namespace

std::uint32_t footholdViolations(const Limits& L, double tan_max_slope, const TerrainSegment& seg,
                                 Point2 base) {
  std::uint32_t v = 0;
  if (L.max_slope && std::fabs(seg.slope()) > tan_max_slope) v |= kSlope;
  if (L.edge_margin) {
    // Measured from where each end may really be: its position less its uncertainty.
    const double e1 = std::hypot(base.x - seg.p1.x, base.z - seg.p1.z) - seg.u1;
    const double e2 = std::hypot(base.x - seg.p2.x, base.z - seg.p2.z) - seg.u2;
    if (std::min(e1, e2) < *L.edge_margin) v |= kEdge;
  }
  return v;
}

namespace {

std::uint32_t violationsOf(const Context& c, const TerrainSegment& seg, double d, Point2 base,
                           double a, double gamma) {
  const Limits& L = c.limits;
  std::uint32_t v = 0;
  if (L.com_height && !L.com_height->contains(gamma)) v |= kComHeight;
  if (L.leg_length) {
    const double dz = c.f.z0 - base.z;
    const double touchdown = std::sqrt(d * d + dz * dz);
    if (!L.leg_length->contains(touchdown) || !L.leg_length->contains(gamma)) v |= kLegLength;
  }
  const double s_world = seg.slope();
  const CapturedMotion m{a, 2.0 * a * d + c.f.b, gamma, d};
  if (L.leg_force_g && !legForceWithin(m, *L.leg_force_g)) v |= kLegForce;
  if (L.friction && !(frictionRatio(m, c.f.sigma * s_world) <= *L.friction)) v |= kFriction;
  v |= footholdViolations(L, c.tan_max_slope, seg, base);
  if (L.clearance && !clearanceHolds(c, a, base.x, *L.clearance)) v |= kClearance;
  return v;
}

/// A vertex's grid coordinate t = D / res, and whether it is on a grid point (then `k`).
struct GridCoordinate {
  double t = 0.0;
  bool on_grid = false;
  long k = 0;
};

GridCoordinate gridCoordinate(double x0, double sigma, double res, double x) {
  GridCoordinate g;
  g.t = sigma * (x - x0) / res;
  // The rounding bound of computing t: the subtraction's error scales with |x| + |x0|, the
  // division's with |t|; 8 ulp of each, and never less than 8 ulp of one grid step.
  const double eps = std::numeric_limits<double>::epsilon();
  const double tol = 8.0 * eps * ((std::fabs(x) + std::fabs(x0)) / res + std::fabs(g.t) + 1.0);
  const double r = std::nearbyint(g.t);
  if (std::fabs(g.t - r) <= tol) {
    g.on_grid = true;
    g.k = static_cast<long>(r);
  }
  return g;
}

}  // namespace

GridRange gridRange(double x0, double sigma, double res, const TerrainSegment& s) {
  const GridCoordinate c1 = gridCoordinate(x0, sigma, res, s.p1.x);
  const GridCoordinate c2 = gridCoordinate(x0, sigma, res, s.p2.x);
  const GridCoordinate& lo = c1.t <= c2.t ? c1 : c2;
  const GridCoordinate& hi = c1.t <= c2.t ? c2 : c1;
  // |t| <= 2e6 / 1e-6 = 2e12 (coordinates within 1e6 m, resolution >= 1e-6): exact in a long.
  GridRange r;
  r.first = std::max(1L, lo.on_grid ? lo.k : static_cast<long>(std::ceil(lo.t)));
  r.last = hi.on_grid ? hi.k : static_cast<long>(std::floor(hi.t));
  if (s.start_owned_by_previous && c1.on_grid) {
    if (r.first == c1.k) ++r.first;
    if (r.last == c1.k) --r.last;
  }
  return r;
}

namespace {

/// The highest terrain point strictly below the CoM (vx = 0), or nullptr.
const TerrainSegment* supportBelow(const TerrainIndex& t, const State& s, double& zb) {
  const TerrainSegment* best = nullptr;
  for (const TerrainSegment& seg : t.segments()) {
    if (seg.vertical || s.x < seg.x_lo || s.x > seg.x_hi) continue;
    const double z = seg.zAt(s.x);
    if (z < s.z && (!best || z > zb)) {
      best = &seg;
      zb = z;
    }
  }
  return best;
}

/// The candidate of a CoM at rest (vx = 0): the support point below it, checked statically.
void atRest(const TerrainIndex& t, const State& s, const Limits& L, std::vector<Candidate>& out) {
  double zb = 0.0;
  const TerrainSegment* seg = supportBelow(t, s, zb);
  if (!seg) return;
  Candidate c;
  c.x = s.x;
  c.z = zb;
  c.polyline = seg->polyline;
  c.segment = seg->segment;
  c.com_height = s.z - zb;
  c.touchdown = s;
  const double slope = seg->slope();
  std::uint32_t v = 0;
  if (L.com_height && !L.com_height->contains(c.com_height)) v |= kComHeight;
  if (L.leg_length && !L.leg_length->contains(c.com_height)) v |= kLegLength;
  if (L.leg_force_g && !L.leg_force_g->contains(1.0)) v |= kLegForce;
  if (L.friction && !(std::fabs(slope) <= *L.friction)) v |= kFriction;
  if (L.max_slope && *L.max_slope < 90.0 && std::fabs(slope) > std::tan(*L.max_slope * kPi / 180.0))
    v |= kSlope;
  if (L.edge_margin &&
      std::min(std::hypot(s.x - seg->p1.x, zb - seg->p1.z) - seg->u1,
               std::hypot(s.x - seg->p2.x, zb - seg->p2.z) - seg->u2) < *L.edge_margin)
    v |= kEdge;
  if (L.clearance && c.com_height - seg->rise < *L.clearance) v |= kClearance;
  c.violations = v;
  out.push_back(c);
}

}  // namespace

std::optional<ResolvedSwing> resolveSwing(const TerrainIndex& terrain, const State& s,
                                          const CaptureOptions& opt) {
  const SwingOptions& sw = opt.swing;
  if (!sw.enabled || s.vx == 0.0) return std::nullopt;
  Point2 stance;
  if (sw.stance) {
    stance = *sw.stance;
  } else {
    double zb = 0.0;
    FOOTHOLDS_REQUIRE(supportBelow(terrain, s, zb) != nullptr,
                      "no terrain lies below the CoM for the stance foot: give swing.stance");
    stance = {s.x, zb};
  }
  const Point2 start = sw.start.value_or(stance);
  // The slope under the stance foot: the segment through it (within 5 cm), else level.
  double slope = 0.0, nearest = 0.05;
  for (const TerrainSegment& seg : terrain.segments()) {
    if (seg.vertical || stance.x < seg.x_lo || stance.x > seg.x_hi) continue;
    const double dz = std::fabs(seg.zAt(stance.x) - stance.z);
    if (dz <= nearest) nearest = dz, slope = seg.slope();
  }
  // The longest swing any grid point needs (the law: the farthest terrain).
  double t_max = sw.time.value_or(0.0);
  if (!sw.time) {
    double far = 0.0;
    for (const TerrainSegment& seg : terrain.segments())
      far = std::max({far, std::fabs(seg.x_lo - start.x), std::fabs(seg.x_hi - start.x)});
    t_max = std::min(kMaxSwingTime, sw.timeFor(start.x + far, start.x));
  }
  return ResolvedSwing{stance, start, t_max,
                       Fall(s, stance, sw.model, opt.gravity, t_max, slope, opt.limits.friction)};
}

Method parseMethod(const std::string& name) {
  if (name == "exact") return Method::kExact;
  if (name == "shooting") return Method::kShooting;
  throw Error(ErrorKind::kUsage, "unknown method '" + name + "' (expected exact or shooting)");
}

const char* methodName(Method m) { return m == Method::kExact ? "exact" : "shooting"; }

void CaptureOptions::validate() const {
  FOOTHOLDS_REQUIRE(std::isfinite(gravity) && gravity > 0.0 && gravity <= 1e3,
                    "gravity must be a positive number up to 1000 (got " + show(gravity) + ")");
  FOOTHOLDS_REQUIRE(std::isfinite(resolution) && resolution > 0.0,
                    "resolution must be a positive number (got " + show(resolution) + ")");
  FOOTHOLDS_REQUIRE(resolution >= 1e-6 && resolution <= 1e3,
                    "resolution must be in [1e-6, 1000] m (got " + show(resolution) + ")");
  FOOTHOLDS_REQUIRE(max_grid_points > 0, "max_grid_points must be positive");
  limits.validate();
  swing.validate();
  shooting.validate();
  FOOTHOLDS_REQUIRE(max_steps >= 1 && max_steps <= 3,
                    "max_steps must be 1, 2 or 3 (got " + std::to_string(max_steps) + ")");
  FOOTHOLDS_REQUIRE(max_steps == 1 || swing.enabled,
                    "max_steps " + std::to_string(max_steps) +
                        " needs a swing (its time and model move the CoM between the steps)");
}

void validateState(const State& s) {
  FOOTHOLDS_REQUIRE(
      std::isfinite(s.x) && std::isfinite(s.z) && std::isfinite(s.vx) && std::isfinite(s.vz),
      "state has a non-finite value (x " + show(s.x) + ", z " + show(s.z) + ", vx " + show(s.vx) +
          ", vz " + show(s.vz) + ")");
  // Beyond these the closed forms overflow a double (a ~ vx^2 H^2 / (g D^4)).
  FOOTHOLDS_REQUIRE(std::fabs(s.x) <= kMaxCoordinate && std::fabs(s.z) <= kMaxCoordinate,
                    "state position (" + show(s.x) + ", " + show(s.z) + ") is beyond +-1e6 m");
  FOOTHOLDS_REQUIRE(std::fabs(s.vx) <= kMaxSpeed && std::fabs(s.vz) <= kMaxSpeed,
                    "state velocity (" + show(s.vx) + ", " + show(s.vz) + ") is beyond +-1e4 m/s");
}

std::uint32_t evaluateLimits(const TerrainIndex& terrain, const State& s, double g,
                             const Limits& limits, const TerrainSegment& segment, Point2 base,
                             double a) {
  FOOTHOLDS_CHECK(s.vx != 0.0);
  const Context c(terrain, s, g, limits);
  const double d = c.f.distance(base.x);
  const double gamma = a * d * d + (c.f.z0 + c.f.b * d - base.z);
  return violationsOf(c, segment, d, base, a, gamma);
}

void enumerateCandidates(const TerrainIndex& terrain, const State& s, const CaptureOptions& opt,
                         std::vector<Candidate>& out, const ResolvedSwing* resolved) {
  opt.validate();
  validateState(s);
  out.clear();
  if (s.vx == 0.0) {
    atRest(terrain, s, opt.limits, out);
    return;
  }
  const Context c(terrain, s, opt.gravity, opt.limits);
  const double res = opt.resolution;

  double total = 0.0;
  for (const TerrainSegment& seg : terrain.segments())
    if (!seg.vertical) total += static_cast<double>(gridRange(c.f.x0, c.f.sigma, res, seg).size());
  FOOTHOLDS_REQUIRE(total <= static_cast<double>(opt.max_grid_points),
                    "resolution " + show(res) + " puts " + show(total) +
                        " candidate positions on this terrain (more than " +
                        std::to_string(opt.max_grid_points) + "); use a coarser resolution");

  // The shooting method runs Algorithm 2 at every grid point: bound its work so that a fine
  // grid is refused at once rather than run for hours.
  FOOTHOLDS_REQUIRE(
      opt.method == Method::kExact || total * opt.shooting.max_iterations <= kMaxShootingShots,
      "the shooting method would take up to " + show(total * opt.shooting.max_iterations) +
          " shots on this grid (more than 5e6): use a coarser resolution, fewer "
          "shooting.max_iterations, or the exact method");
  const double steps = total * opt.shooting.max_iterations * opt.shooting.horizon / opt.shooting.dt;
  FOOTHOLDS_REQUIRE(opt.method == Method::kExact || steps <= kMaxShootingSteps,
                    "the shooting method would take up to " + show(steps) +
                        " integration steps on this grid (more than 2.5e10): use a coarser "
                        "shooting.dt or resolution, fewer shooting.max_iterations, or the exact "
                        "method");
  const bool exact = opt.method == Method::kExact;
  // The swing: the caller's, already resolved, or resolved here.
  std::optional<ResolvedSwing> mine;
  if (!resolved) mine = resolveSwing(terrain, s, opt);
  const ResolvedSwing* swing = resolved ? resolved : (mine ? &*mine : nullptr);
  double last_time = -1.0;
  State last_td;
  for (const TerrainSegment& seg : terrain.segments()) {
    if (seg.vertical) continue;
    const GridRange range = gridRange(c.f.x0, c.f.sigma, res, seg);
    for (long k = range.first; k <= range.last; ++k) {
      const double x = c.f.worldX(static_cast<double>(k) * res);
      // A grid point on a vertex may fall a rounding error outside the segment: its height
      // is the vertex's, not an extrapolation.
      const double zb = seg.zAt(std::clamp(x, seg.x_lo, seg.x_hi));
      Candidate cand;
      // The capture path starts where the CoM is when the foot lands: at the push without a
      // swing, else after this candidate's own swing time.
      State td = s;
      std::uint32_t swing_violations = 0;
      if (swing) {
        cand.swing_time = opt.swing.timeFor(x, swing->start.x);
        // Beyond kMaxSwingTime, or the CoM fell to the stance foot's height first.
        if (cand.swing_time > swing->fall.horizon()) continue;
        // A grid point the CoM is past, by more than rounding, whenever within the
        // integration step its foot lands (D <= 0), or one beyond its reach then: no capture
        // (the exact method's tests, done without evaluating the fall; most grid points of a
        // swing law are such).
        if (exact && opt.swing.max_speed &&
            (c.f.sigma * x < swing->fall.forwardBound(cand.swing_time, c.f.sigma) - 1e-9 ||
             swing->fall.beyondReach(cand.swing_time, c.f.sigma, x, zb, opt.gravity)))
          continue;
        // (A fixed swing time gives every candidate one touchdown: computed once.)
        if (cand.swing_time != last_time)
          last_time = cand.swing_time, last_td = swing->fall.at(last_time);
        td = last_td;
        if (td.vx == 0.0) continue;
        if (swing->fall.forceLostAt() < cand.swing_time) swing_violations |= kStanceForce;
        if (swing->fall.frictionLostAt() < cand.swing_time) swing_violations |= kStanceFriction;
      }
      // Without a swing the push's own context (no copy per candidate).
      std::optional<Context> own;
      if (swing) own.emplace(c, td, opt.gravity);
      const Context& ct = own ? *own : c;
      // (From the push's own position, the grid's distance itself: a swing of no time gives
      // the instantaneous candidates bit for bit.)
      const double d =
          td.x == s.x && ct.f.sigma == c.f.sigma ? static_cast<double>(k) * res : ct.f.distance(x);
      if (exact) {
        const std::optional<ExactCapture> cap = exactCurvature(ct.f, d, zb);
        if (!cap) continue;
        cand.a = cap->a;
        cand.com_height = cap->gamma;
      } else {
        const ShootingResult r =
            shootingCurvature(td, {x, zb}, opt.gravity, opt.shooting, opt.limits.com_height);
        if (!r.found) continue;
        cand.a = r.value;
        cand.com_height = r.value * d * d + (ct.f.z0 + ct.f.b * d - zb);
        cand.iterations = r.iterations;
      }
      // (The swing foot's way only for a foothold that captures: most grid points of a swing
      // law lie behind the CoM at their touchdown.)
      if (swing &&
          !swingClears(terrain, swing->start, {x, zb}, opt.swing.height, opt.swing.clearance))
        swing_violations |= kSwingClearance;
      if (swing && opt.swing.max_step && std::fabs(x - swing->start.x) > *opt.swing.max_step)
        swing_violations |= kStepLength;
      cand.x = x;
      cand.z = zb;
      cand.polyline = seg.polyline;
      cand.segment = seg.segment;
      cand.k = k;
      cand.b = ct.b_world;
      cand.touchdown = td;
      cand.violations =
          violationsOf(ct, seg, d, {x, zb}, cand.a, cand.com_height) | swing_violations;
      out.push_back(cand);
    }
  }
  std::sort(out.begin(), out.end(), [](const Candidate& l, const Candidate& r) {
    if (l.k != r.k) return l.k < r.k;
    if (l.polyline != r.polyline) return l.polyline < r.polyline;
    return l.segment < r.segment;
  });
}

StepChoice chooseSteps(const std::vector<Candidate>& candidates, const TerrainIndex& terrain,
                       const State& s) {
  StepChoice out;
  // Where the ground may end: polyline ends and risers, each less its uncertainty.
  struct EdgeAt {
    double x, u;
  };
  std::vector<EdgeAt> edges;
  const std::vector<TerrainSegment>& segs = terrain.segments();
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const TerrainSegment& g = segs[i];
    const bool first = i == 0 || segs[i - 1].polyline != g.polyline;
    const bool last = i + 1 == segs.size() || segs[i + 1].polyline != g.polyline;
    if (first || g.vertical) edges.push_back({g.p1.x, g.u1});
    if (last || g.vertical) edges.push_back({g.p2.x, g.u2});
  }
  std::vector<double> infeasible;
  for (const Candidate& c : candidates)
    if (!c.feasible()) infeasible.push_back(c.x);
  std::sort(infeasible.begin(), infeasible.end());
  double best_d = kInf;
  out.margin = -kInf;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (!c.feasible()) continue;
    const double d = std::fabs(c.x - s.x);
    if (d < best_d) best_d = d, out.chosen = i;
    double m = kInf;
    const auto it = std::lower_bound(infeasible.begin(), infeasible.end(), c.x);
    if (it != infeasible.end()) m = std::min(m, *it - c.x);
    if (it != infeasible.begin()) m = std::min(m, c.x - *(it - 1));
    for (const EdgeAt& e : edges) m = std::min(m, std::fabs(c.x - e.x) - e.u);
    if (m > out.margin) out.margin = m, out.most_robust = i;
  }
  if (!out.most_robust) out.margin = 0.0;
  return out;
}

std::optional<TerrainCapture> firstCapturePoint(const TerrainIndex& terrain, const State& s,
                                                double a, const CaptureOptions& opt) {
  opt.validate();
  validateState(s);
  FOOTHOLDS_REQUIRE(std::isfinite(a), "the path coefficient a must be finite");
  if (s.vx == 0.0) {
    double zb = 0.0;
    const TerrainSegment* seg = supportBelow(terrain, s, zb);
    if (!seg) return std::nullopt;
    return TerrainCapture{{s.x, zb}, seg->polyline, seg->segment, 0};
  }
  const ForwardFrame f = ForwardFrame::of(s, opt.gravity);
  std::optional<TerrainCapture> best;
  double best_d = kInf;
  if (opt.method == Method::kExact) {
    for (const TerrainSegment& seg : terrain.segments()) {
      if (seg.vertical) continue;
      const SegmentCaptures caps = exactCapturesOnSegment(f, a, seg.p1, seg.p2);
      if (caps.count > 0 && caps.d[0] < best_d) {
        best_d = caps.d[0];
        const double x = f.worldX(best_d);
        best = TerrainCapture{{x, seg.zAt(x)}, seg.polyline, seg.segment, 0};
      }
    }
    return best;
  }
  // Shooting: visit segments by their nearest forward distance; stop once none can be nearer.
  std::vector<std::pair<double, const TerrainSegment*>> order;
  for (const TerrainSegment& seg : terrain.segments()) {
    if (seg.vertical) continue;
    const double far = std::max(f.distance(seg.p1.x), f.distance(seg.p2.x));
    if (far <= 0.0) continue;
    order.emplace_back(std::max(0.0, std::min(f.distance(seg.p1.x), f.distance(seg.p2.x))), &seg);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& l, const auto& r) { return l.first < r.first; });
  const ParabolaPath path = ParabolaPath::fromState(s, a);
  for (const auto& [near, seg] : order) {
    if (near > best_d) break;
    const ShootingResult r =
        shootingCapturePoint(path, s, seg->p1, seg->p2, opt.gravity, opt.shooting);
    if (!r.found) continue;
    const double d = f.distance(r.value);
    if (d < best_d) {
      best_d = d;
      best = TerrainCapture{{r.value, r.z}, seg->polyline, seg->segment, r.iterations};
    }
  }
  return best;
}

std::optional<TargetCurvature> targetCurvature(const State& s, Point2 target,
                                               const CaptureOptions& opt) {
  opt.validate();
  validateState(s);
  FOOTHOLDS_REQUIRE(std::isfinite(target.x) && std::isfinite(target.z), "target must be finite");
  if (opt.method == Method::kExact) {
    const std::optional<ExactCapture> cap = exactCurvature(s, target, opt.gravity);
    if (!cap) return std::nullopt;
    return TargetCurvature{cap->a, 0};
  }
  const ShootingResult r =
      shootingCurvature(s, target, opt.gravity, opt.shooting, opt.limits.com_height);
  if (!r.found) return std::nullopt;
  return TargetCurvature{r.value, r.iterations};
}

}  // namespace footholds::capture
