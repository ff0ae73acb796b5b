#include "capture/steps.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "capture/exact.h"
#include "common/error.h"

namespace footholds::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A step's outcome: the least steps from it to rest (0: none within the depth), the plan's
/// footholds from this step on, and the extent along x of this step's footholds that lead to
/// rest in that many steps.
struct Outcome {
  int n = 0;
  std::array<Point2, 3> feet{};
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void extend(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
};

class Planner {
 public:
  Planner(const TerrainIndex& t, const CaptureOptions& opt, bool straight)
      : t_(t), opt_(opt), straight_(straight) {
    if (opt.limits.max_slope && *opt.limits.max_slope < 90.0)
      tan_max_slope_ = std::tan(*opt.limits.max_slope * kPi / 180.0);
    buffers_.resize(4);
  }

  /// The pairs of footholds (a step, a next step) examined so far.
  [[nodiscard]] std::size_t pairs() const { return pairs_; }

  /// The robot's next step, its swing from `start` while the CoM (from state s) moves about
  /// `stance`: the least steps from here to rest, at most `depth`.
  Outcome next(const State& s, Point2 stance, Point2 start, int depth) {
    Outcome out;
    if (s.vx == 0.0 || depth < 1) return out;
    FOOTHOLDS_REQUIRE(pairs_ <= kMaxStepPairs,
                      "the plans of up to " + std::to_string(opt_.max_steps) +
                          " steps would examine more than 2e8 pairs of footholds: set "
                          "swing.max_step (the longest step), a coarser capture.resolution, or "
                          "fewer capture.max_steps");
    CaptureOptions o = opt_;
    o.max_steps = 1;
    o.swing.enabled = true;
    o.swing.stance = stance;
    o.swing.start = start;
    std::optional<ResolvedSwing> rs;
    try {
      rs = resolveSwing(t_, s, o);
    } catch (const Error&) {
      return out;  // the CoM is not above this stance foot: it cannot move about it
    }
    if (!rs) return out;
    const ForwardFrame f = ForwardFrame::of(s, o.gravity);
    // 1. A step that captures.
    if (straight_) {
      capturesStraight(o, *rs, start, out);
    } else {
      std::vector<Candidate>& buf = buffers_[static_cast<std::size_t>(depth)];
      enumerateCandidates(t_, s, o, buf, &*rs);
      // Every grid point ahead was looked at for this next step.
      for (const TerrainSegment& seg : t_.segments())
        if (!seg.vertical)
          pairs_ += static_cast<std::size_t>(gridRange(f.x0, f.sigma, o.resolution, seg).size());
      double best = std::numeric_limits<double>::infinity();
      for (const Candidate& c : buf) {
        if (!c.feasible()) continue;
        out.extend(c.x);
        const double d = std::fabs(c.x - s.x);
        if (d < best) best = d, out.feet[0] = {c.x, c.z};
      }
      if (best < std::numeric_limits<double>::infinity()) out.n = 1;
    }
    if (out.n > 0 || depth == 1) return out;
    // 2. A step between: every foothold within reach, nearest first; the least steps win.
    const std::optional<double>& l = o.swing.max_step;
    for (const Foothold& h : footholds(f, start, l)) {
      ++pairs_;
      const double T = o.swing.timeFor(h.p.x, start.x);
      if (T > rs->fall.horizon() || rs->fall.forceLostAt() < T || rs->fall.frictionLostAt() < T)
        continue;
      const State td = rs->fall.at(T);
      if (td.vx == 0.0 || f.sigma * (h.p.x - td.x) <= 0.0) continue;  // the CoM is past it
      if (!between(*h.seg, h.p, td) ||
          !swingClears(t_, start, h.p, o.swing.height, o.swing.clearance))
        continue;
      const Outcome rest = next(td, h.p, h.p, depth - 1);
      if (rest.n == 0) continue;
      if (out.n == 0 || rest.n + 1 < out.n) {
        out = Outcome{};
        out.n = rest.n + 1;
        out.feet[0] = h.p;
        for (int k = 0; k + 1 < out.n && k + 1 < 3; ++k) out.feet[k + 1] = rest.feet[k];
      }
      if (rest.n + 1 == out.n) out.extend(h.p.x);
    }
    return out;
  }

 private:
  struct Foothold {
    Point2 p;
    const TerrainSegment* seg;
    double ahead;  ///< distance ahead of the CoM at the swing's start
  };

  /// The footholds a step may take: the candidate grid's points (from the CoM, along its
  /// motion) within reach of the swing's start, and the reach's ends on each segment.
  std::vector<Foothold> footholds(const ForwardFrame& f, Point2 start,
                                  const std::optional<double>& l) const {
    std::vector<Foothold> out;
    const double res = opt_.resolution;
    const double r_lo = l ? start.x - *l : -std::numeric_limits<double>::infinity();
    const double r_hi = l ? start.x + *l : std::numeric_limits<double>::infinity();
    for (const TerrainSegment& seg : t_.segments()) {
      if (seg.vertical) continue;
      const double lo = std::max(seg.x_lo, r_lo), hi = std::min(seg.x_hi, r_hi);
      if (lo > hi) continue;
      auto add = [&](double x) {
        const double d = f.distance(x);
        if (d > 0.0) out.push_back({{x, seg.zAt(std::clamp(x, seg.x_lo, seg.x_hi))}, &seg, d});
      };
      // Grid points k >= 1: x = x0 + sigma k res inside [lo, hi].
      const double k_lo = f.sigma > 0 ? (lo - f.x0) / res : (f.x0 - hi) / res;
      const double k_hi = f.sigma > 0 ? (hi - f.x0) / res : (f.x0 - lo) / res;
      const long first = std::max(1L, static_cast<long>(std::ceil(k_lo)));
      const long last = static_cast<long>(std::floor(k_hi));
      FOOTHOLDS_REQUIRE(static_cast<double>(last) - static_cast<double>(first) <
                            static_cast<double>(opt_.max_grid_points),
                        "a step's reach holds more grid points than max_grid_points");
      for (long k = first; k <= last; ++k) add(f.worldX(static_cast<double>(k) * res));
      if (l) {
        if (r_lo >= seg.x_lo && r_lo <= seg.x_hi) add(r_lo);
        if (r_hi >= seg.x_lo && r_hi <= seg.x_hi) add(r_hi);
      }
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const Foothold& a, const Foothold& b) { return a.ahead < b.ahead; });
    return out;
  }

  /// A step between (its foothold p on seg, the CoM's touchdown state td): the foothold's
  /// slope and edge margin, the leg's length at touchdown.
  bool between(const TerrainSegment& seg, Point2 p, const State& td) const {
    const Limits& L = opt_.limits;
    if (footholdViolations(L, tan_max_slope_, seg, p) != 0) return false;
    if (L.leg_length && !L.leg_length->contains(std::hypot(p.x - td.x, td.z - p.z))) return false;
    return true;
  }

  /// Straight paths: the step captures on the straight path from its touchdown (a fixed swing
  /// time), at Algorithm 1's point, within reach, every limit met.
  void capturesStraight(const CaptureOptions& o, const ResolvedSwing& rs, Point2 start,
                        Outcome& out) const {
    const double T = *o.swing.time;
    if (T > rs.fall.horizon() || rs.fall.forceLostAt() < T || rs.fall.frictionLostAt() < T) return;
    const State td = rs.fall.at(T);
    if (td.vx == 0.0) return;
    const std::optional<TerrainCapture> cp = firstCapturePoint(t_, td, 0.0, o);
    if (!cp) return;
    if (o.swing.max_step && std::fabs(cp->point.x - start.x) > *o.swing.max_step) return;
    if (!swingClears(t_, start, cp->point, o.swing.height, o.swing.clearance)) return;
    for (const TerrainSegment& seg : t_.segments()) {
      if (seg.polyline != cp->polyline || seg.segment != cp->segment) continue;
      if (evaluateLimits(t_, td, o.gravity, o.limits, seg, cp->point, 0.0) != 0) return;
      out.n = 1;
      out.feet[0] = cp->point;
      out.extend(cp->point.x);
      return;
    }
  }

  const TerrainIndex& t_;
  const CaptureOptions& opt_;
  bool straight_;
  double tan_max_slope_ = std::numeric_limits<double>::infinity();
  std::vector<std::vector<Candidate>> buffers_;  ///< one per depth, reused
  std::size_t pairs_ = 0;
};

/// The violations that keep a foothold from being a step between: the stance leg during the
/// swing, the swing foot's way, the step's length, the foothold's slope and edge margin.
constexpr std::uint32_t kNoStepBetween =
    kStanceForce | kStanceFriction | kSwingClearance | kStepLength | kSlope | kEdge;

}  // namespace

std::size_t planSteps(const TerrainIndex& terrain, const State& s, const CaptureOptions& opt,
                      std::vector<Candidate>& candidates) {
  opt.validate();
  Planner planner(terrain, opt, false);
  for (Candidate& c : candidates) {
    c.steps = c.feasible() ? 1 : 0;
    c.next = {};
    c.second_lo = c.second_hi = 0.0;
    if (c.feasible() || opt.max_steps < 2 || (c.violations & kNoStepBetween)) continue;
    const Limits& L = opt.limits;
    const State& td = c.touchdown;
    if (L.leg_length && !L.leg_length->contains(std::hypot(c.x - td.x, td.z - c.z))) continue;
    if (s.vx * (c.x - td.x) <= 0.0) continue;
    const Outcome rest = planner.next(td, {c.x, c.z}, {c.x, c.z}, opt.max_steps - 1);
    if (rest.n == 0) continue;
    c.steps = rest.n + 1;
    for (int k = 0; k < rest.n && k < 2; ++k)
      c.next[static_cast<std::size_t>(k)] = rest.feet[static_cast<std::size_t>(k)];
    c.second_lo = rest.lo;
    c.second_hi = rest.hi;
  }
  return planner.pairs();
}

int leastSteps(const TerrainIndex& terrain, const State& s, const CaptureOptions& opt,
               bool straight_paths) {
  opt.validate();
  validateState(s);
  FOOTHOLDS_REQUIRE(opt.swing.enabled, "leastSteps needs a swing");
  FOOTHOLDS_REQUIRE(!straight_paths || opt.swing.time.has_value(),
                    "straight paths need a fixed swing time (swing.time)");
  const std::optional<ResolvedSwing> rs = resolveSwing(terrain, s, opt);
  if (!rs) return 0;
  Planner planner(terrain, opt, straight_paths);
  return planner.next(s, rs->stance, rs->start, opt.max_steps).n;
}

}  // namespace footholds::capture
