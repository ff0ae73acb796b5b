#include "perception/edges.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace footholds::perception {
namespace {

using capture::Point2;

/// Least uncertainty of a measured edge [m]: what the model does not capture (a riser that
/// is not exactly vertical, a nosing that is rounded).
constexpr double kFloor = 0.003;
/// Standard errors to cover.
constexpr double kCover = 2.5;
/// Points on the riser face needed to place a step from them.
constexpr std::size_t kFacePoints = 5;
/// Points needed in a density reference window.
constexpr std::size_t kRefPoints = 3;

double median(std::vector<double> v) {
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + static_cast<long>(n / 2), v.end());
  const double hi = v[n / 2];
  if (n % 2) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<long>(n / 2)));
}

/// The strip's points, sorted by s, with range queries.
class Strip {
 public:
  explicit Strip(const std::vector<Point2>& p) : p_(p) {}
  /// Points of the level z0 (|z - z0| <= tol) with s in [a, b]: their s, or their z.
  [[nodiscard]] std::vector<double> level(double a, double b, double z0, double tol,
                                          bool want_z = false) const {
    return select(
        a, b, [&](double z) { return std::fabs(z - z0) <= tol; }, want_z);
  }
  [[nodiscard]] std::size_t count(double a, double b, double z0, double tol) const {
    return level(a, b, z0, tol).size();
  }
  /// Points strictly between two levels (more than tol from both), s in [a, b]: their s, or
  /// their z.
  [[nodiscard]] std::vector<double> between(double a, double b, double z_lo, double z_hi,
                                            double tol, bool want_z = false) const {
    return select(
        a, b, [&](double z) { return z > z_lo + tol && z < z_hi - tol; }, want_z);
  }

 private:
  /// The s (or z) of the points with s in [a, b] whose z passes `keep`.
  template <typename Keep>
  [[nodiscard]] std::vector<double> select(double a, double b, Keep keep, bool want_z) const {
    std::vector<double> out;
    for (std::size_t i = lower(a); i < p_.size() && p_[i].x <= b; ++i)
      if (keep(p_[i].z)) out.push_back(want_z ? p_[i].z : p_[i].x);
    return out;
  }
  [[nodiscard]] std::size_t lower(double a) const {
    return static_cast<std::size_t>(
        std::lower_bound(p_.begin(), p_.end(), a,
                         [](const Point2& q, double v) { return q.x < v; }) -
        p_.begin());
  }
  const std::vector<Point2>& p_;
};

struct Estimate {
  double s = 0.0, u = 0.0;
  double sigma = 0.0;   ///< spread of the points that placed it (a face)
  double z_span = 0.0;  ///< height spanned by them (a face)
};

/// Where the surface at height z0 ends, its points running out towards dir (+1: its last s,
/// -1: its first). s_ref lies on the surface clear of the end; `far` bounds the search.
/// The count of points beyond s_ref over the density before it: unbiased under symmetric
/// noise, unlike the last point seen.
std::optional<Estimate> surfaceEnd(const Strip& strip, double z0, double tol, double s_ref, int dir,
                                   double far, double L, double inner) {
  // A longer reference where the points are sparse (rows far apart), within the surface.
  const double reach_in = std::fabs(s_ref - inner);
  double len = std::min(L, reach_in);
  std::size_t n_ref = 0;
  for (;;) {
    const double a = dir > 0 ? s_ref - len : s_ref, b = dir > 0 ? s_ref : s_ref + len;
    n_ref = strip.count(a, b, z0, tol);
    if (n_ref >= 40 || len >= std::min(0.12, reach_in)) break;
    len = std::min({2.0 * len, 0.12, reach_in});
  }
  const std::size_t n_beyond =
      dir > 0 ? strip.count(s_ref, far, z0, tol) : strip.count(far, s_ref, z0, tol);
  if (n_ref < kRefPoints || len <= 0.0) return std::nullopt;
  const double spacing = len / static_cast<double>(n_ref);
  const double reach = static_cast<double>(n_beyond) * spacing;
  const double se = std::sqrt(spacing * spacing + reach * reach / static_cast<double>(n_ref));
  // Points come in rows (an image row crosses the strip at nearly one s): the end lies
  // anywhere up to a row spacing past the last row. The widest gap between the level's
  // points near the end measures it.
  const double lo = dir > 0 ? s_ref - len : std::min(far, s_ref);
  const double hi = dir > 0 ? std::max(far, s_ref) : s_ref + len;
  const std::vector<double> ss = strip.level(lo, hi, z0, tol);
  double row = 0.0;
  for (std::size_t i = 1; i < ss.size(); ++i) {
    const bool inside = dir > 0 ? ss[i] <= s_ref + reach : ss[i - 1] >= s_ref - reach;
    if (inside) row = std::max(row, ss[i] - ss[i - 1]);
  }
  // Never past the last point seen on the surface: unseen ground is not ground.
  double est = s_ref + dir * reach;
  if (!ss.empty())
    est = dir > 0 ? std::min(est, ss.back() + kFloor) : std::max(est, ss.front() - kFloor);
  return Estimate{est, std::max(kFloor, kCover * se + row)};
}

/// The riser face between two levels from its points in [a, b]: their median s (twice
/// over, the second time within 3 sigma of the first), or nothing with too few points.
std::optional<Estimate> faceEstimate(const Strip& strip, double a, double b, double z_lo,
                                     double z_hi, double tol) {
  std::vector<double> face = strip.between(a, b, z_lo, z_hi, tol);
  if (face.size() < kFacePoints) return std::nullopt;
  const std::vector<double> zs = strip.between(a, b, z_lo, z_hi, tol, true);
  const double span =
      *std::max_element(zs.begin(), zs.end()) - *std::min_element(zs.begin(), zs.end());
  double m = median(face), sigma = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> dev;
    for (double s : face) dev.push_back(std::fabs(s - m));
    sigma = std::max(1e-4, 1.4826 * median(dev));
    if (pass == 1) break;
    std::vector<double> near;
    for (double s : face)
      if (std::fabs(s - m) <= 3.0 * sigma) near.push_back(s);
    if (near.size() < kFacePoints) break;
    face = std::move(near);
    m = median(face);
  }
  const double se = 1.2533 * sigma / std::sqrt(static_cast<double>(face.size()));
  return Estimate{m, std::max(kFloor, kCover * se), sigma, span};
}

/// A step between bins i and j of a run (bins i+1 .. j-1 lie on the transition).
struct Transition {
  std::size_t i = 0, j = 0;
  double za = 0.0, zb = 0.0;            ///< levels before and after
  double w_lo = 0.0, w_hi = 0.0;        ///< window of points considered
  double tol = 0.0;                     ///< level membership
  double inner_a = 0.0, inner_b = 0.0;  ///< how far the levels reach away from the step
  // Results.
  bool valid = false, connected = false;
  double s = 0.0, u = 0.0;              ///< the riser (or the observed edge)
  double end_a = 0.0, u_a = 0.0;        ///< where the surface before ends
  double start_b = 0.0, u_b = 0.0;      ///< where the surface after starts
  double za_edge = 0.0, zb_edge = 0.0;  ///< heights at the edge
};

std::vector<Transition> findTransitions(const std::vector<Point2>& run, const EdgeParams& p) {
  // Jumps: maximal chains of consecutive bins each more than half a step height apart, in
  // one direction. Chains of one direction at most two bins apart merge (a riser's cell may
  // hold a mix of both levels, as elevation maps export it).
  struct Jump {
    std::size_t i, j;
    bool up;
  };
  std::vector<Jump> jumps;
  const double jump = 0.5 * p.min_height;
  for (std::size_t m = 0; m + 1 < run.size();) {
    const double d = run[m + 1].z - run[m].z;
    if (std::fabs(d) <= jump) {
      ++m;
      continue;
    }
    std::size_t j = m + 1;
    while (j + 1 < run.size()) {
      const double e = run[j + 1].z - run[j].z;
      if (std::fabs(e) <= jump || (e > 0) != (d > 0)) break;
      ++j;
    }
    if (!jumps.empty() && jumps.back().up == (d > 0) && m <= jumps.back().j + 2 &&
        run[m].x - run[jumps.back().j].x <= 2.5 * p.step) {
      jumps.back().j = j;
    } else {
      jumps.push_back({m, j, d > 0});
    }
    m = j;
  }
  std::vector<Transition> out;
  for (const Jump& g : jumps) {
    if (std::fabs(run[g.j].z - run[g.i].z) >= p.min_height &&
        run[g.j].x - run[g.i].x <= p.max_gap + 2.0 * p.step) {
      Transition t;
      t.i = g.i;
      t.j = g.j;
      out.push_back(t);
    }
  }
  // Levels from up to six bins on each side (not reaching into a neighbour's transition):
  // the median holds against the bins beside a riser that creep towards the other level.
  // Windows do not overlap.
  for (std::size_t q = 0; q < out.size(); ++q) {
    Transition& t = out[q];
    const std::size_t lo = q > 0 ? out[q - 1].j : 0;
    const std::size_t hi = q + 1 < out.size() ? out[q + 1].i : run.size() - 1;
    std::vector<double> a, b;
    for (std::size_t k = (t.i >= lo + 5 ? t.i - 5 : lo); k <= t.i; ++k) a.push_back(run[k].z);
    for (std::size_t k = t.j; k <= std::min(hi, t.j + 5); ++k) b.push_back(run[k].z);
    t.za = median(a);
    t.zb = median(b);
    t.tol = std::clamp(0.3 * std::fabs(t.zb - t.za), 0.01, 0.03);
    // The levels reach back to the neighbouring transitions (or the run's ends).
    t.inner_a = q > 0 ? run[out[q - 1].j].x + p.step : run.front().x - 0.5 * p.step;
    t.inner_b = q + 1 < out.size() ? run[out[q + 1].i].x - p.step : run.back().x + 0.5 * p.step;
    t.w_lo = run[t.i].x - 3.0 * p.step;
    t.w_hi = run[t.j].x + 3.0 * p.step;
    if (q > 0) t.w_lo = std::max(t.w_lo, 0.5 * (run[out[q - 1].j].x + run[t.i].x));
    if (q + 1 < out.size()) t.w_hi = std::min(t.w_hi, 0.5 * (run[t.j].x + run[out[q + 1].i].x));
  }
  return out;
}

/// Places one step from the points of its window. A run owns the gaps beside it up to
/// halfway to the neighbouring runs' bins (`lo`, `hi`): a step whose riser or ends the points
/// would put beyond that stays unplaced, so runs never overlap.
void placeStep(const std::vector<Point2>& run, const Strip& strip, const EdgeParams& p, double lo,
               double hi, Transition& t) {
  const double L = 2.0 * p.step;
  const double sa = run[t.i].x, sb = run[t.j].x;
  const bool up = t.zb > t.za;
  // The surface before runs up to the transition, the one after starts there: reference
  // windows a bin and a centimetre clear of it.
  // (A tight level tolerance: the riser face's ends lie within the looser one.)
  const double ltol = std::min(t.tol, 0.012);
  const std::optional<Estimate> ea = surfaceEnd(
      strip, t.za, ltol, std::max(sa - 0.5 * p.step - 0.01, t.w_lo + L), +1, t.w_hi, L, t.inner_a);
  const std::optional<Estimate> eb = surfaceEnd(
      strip, t.zb, ltol, std::min(sb + 0.5 * p.step + 0.01, t.w_hi - L), -1, t.w_lo, L, t.inner_b);
  // Points on the riser face itself, when the sensor saw it: the riser may stand up to a
  // voxel footprint beyond the bins of the transition.
  const std::optional<Estimate> fe =
      faceEstimate(strip, std::max(t.w_lo, sa - 2.0 * p.step), std::min(t.w_hi, sb + 2.0 * p.step),
                   std::min(t.za, t.zb), std::max(t.za, t.zb), t.tol);
  // The riser stands where the upper surface begins or ends (its nosing): from the face,
  // else from the upper surface's own points.
  std::optional<Estimate> riser = fe ? fe : (up ? eb : ea);
  if (!up) {
    // Going down the riser face is hidden from a sensor before it: what lies between the
    // levels are mixed returns, not a face. The nosing's last returns place the riser
    // directly; the edge lies beyond them by at most a row of points (the unseen side).
    const std::vector<double> ss = strip.level(std::max(t.w_lo, sa - 2.0 * p.step),
                                               std::min(t.w_hi, sb + 2.0 * p.step), t.za, ltol);
    if (ss.size() >= kRefPoints) {
      const double last = ss.back();
      double row = 0.0;
      for (std::size_t i = ss.size() - 1; i > 0 && ss[i] >= last - L; --i)
        row = std::max(row, ss[i] - ss[i - 1]);
      const bool seen_face = fe && fe->sigma <= 0.008 &&
                             fe->z_span >= 0.5 * std::fabs(t.zb - t.za) &&
                             std::fabs(fe->s - last) <= 0.02;
      // The upper level's end from its points (never past its last return, see surfaceEnd),
      // or that last return; the edge may lie up to a row beyond.
      if (!seen_face)
        riser = ea && ea->s >= last - row ? Estimate{ea->s, std::max(ea->u, row)}
                                          : Estimate{last, std::max(kFloor, row)};
    }
  }
  if (!riser || riser->s < sa - 2.0 * p.step || riser->s > sb + 2.0 * p.step) return;
  t.s = riser->s;
  t.u = riser->u;
  const double gap = p.resolution;
  // Where the lower side has too few points to say where it ends: before a step up it meets
  // the riser (its bins reach the transition); after a step down it starts within its first
  // bin, a gap after the riser (the shadow is not ground). Never a sloped riser.
  if (up) {
    t.end_a = ea ? std::min(ea->s, t.s) : t.s;
    t.u_a = ea ? ea->u : t.u;
    t.start_b = t.s;
    t.u_b = t.u;
    t.connected = !ea || ea->s + ea->u >= t.s - gap;  // the lower surface reaches the riser
  } else {
    const Estimate b =
        eb.value_or(Estimate{std::max(run[t.j].x - 0.5 * p.step, t.s + 1e-3), p.step});
    t.end_a = t.s;
    t.u_a = t.u;
    t.start_b = std::max(b.s, t.s);
    t.u_b = b.u;
    t.connected = eb && eb->s - eb->u <= t.s + gap;
  }
  if (t.connected) t.end_a = t.start_b = t.s, t.u_a = t.u_b = t.u;
  if (t.end_a <= lo || t.start_b >= hi) return;
  // The heights at the edge: the level's points a little clear of it (the riser face's
  // lowest and highest points lie within the level tolerance too).
  const double ztol = std::min(t.tol, 0.01);
  const std::vector<double> za = strip.level(t.end_a - L - 0.01, t.end_a - 0.01, t.za, ztol, true);
  const std::vector<double> zb =
      strip.level(t.start_b + 0.01, t.start_b + L + 0.01, t.zb, ztol, true);
  t.za_edge = za.empty() ? t.za : median(za);
  t.zb_edge = zb.empty() ? t.zb : median(zb);
  t.valid = true;
}

/// One output run under construction.
struct OutRun {
  std::vector<Point2> samples;
  std::vector<terrain2d::ProfileStep> steps;
  std::array<double, 2> u{0.0, 0.0};
};

/// Refines the first or last end of a run that ends where the points end (not at the crop).
/// `neighbour` is the nearest sample of the adjacent run on that side (the next run's first,
/// the previous run's last, already refined): the end stays short of halfway to it, so runs
/// never overlap.
void refineEnd(OutRun& r, const Strip& strip, const EdgeParams& p, bool at_end,
               const std::vector<Point2>& bins, double neighbour, EdgeStats& st) {
  std::vector<Point2>& v = r.samples;
  if (v.size() < 2) return;
  const double L = 2.0 * p.step;
  // A tail of bins falling away from the level at its end (mixed returns beyond a nosing, a
  // rounded nosing) is no part of it: the end is placed from the level's own points.
  // Only the samples beyond the run's steps are the end's level (and at least three of
  // them stay, so every step stays strictly inside the run).
  const double step_bound = at_end ? (r.steps.empty() ? -1e300 : r.steps.back().s)
                                   : (r.steps.empty() ? 1e300 : r.steps.front().s);
  auto beyond = [&]() {
    std::size_t n = 0;
    if (at_end) {
      while (n < v.size() && v[v.size() - 1 - n].x > step_bound) ++n;
    } else {
      while (n < v.size() && v[n].x < step_bound) ++n;
    }
    return n;
  };
  if (beyond() >= 5) {
    std::vector<double> last;
    for (std::size_t k = 0; k < 5; ++k) last.push_back(at_end ? v[v.size() - 1 - k].z : v[k].z);
    const double level = median(last);
    while (beyond() > 3 && std::fabs((at_end ? v.back() : v.front()).z - level) > 0.012)
      at_end ? v.pop_back() : static_cast<void>(v.erase(v.begin()));
  }
  const Point2 e = at_end ? v.back() : v.front();
  if (at_end ? e.x >= p.s_max - p.step : e.x <= p.s_min + p.step) return;
  // The steps of the run bound how far in the reference may reach.
  const double inner = at_end ? (r.steps.empty() ? v.front().x : r.steps.back().s)
                              : (r.steps.empty() ? v.back().x : r.steps.front().s);
  std::vector<double> zs;
  for (std::size_t k = 0; k < std::min<std::size_t>(3, v.size()); ++k)
    zs.push_back(at_end ? v[v.size() - 1 - k].z : v[k].z);
  const double z0 = median(zs);
  const double tol = 0.015;
  const int dir = at_end ? +1 : -1;
  const double s_ref = e.x - dir * (p.step + 0.005);
  if (at_end ? s_ref - L < inner : s_ref + L > inner) return;
  const double inner_end = at_end ? inner - 0.5 * p.step : inner + 0.5 * p.step;
  // The end lies before the next observed bin beyond it: halfway there at the most.
  double far = e.x + dir * p.max_gap;
  const auto it = std::upper_bound(bins.begin(), bins.end(), e.x,
                                   [](double v, const Point2& b) { return v < b.x; });
  if (at_end && it != bins.end()) far = std::min(far, 0.5 * (e.x + it->x));
  if (!at_end) {
    auto jt = std::lower_bound(bins.begin(), bins.end(), e.x,
                               [](const Point2& b, double v) { return b.x < v; });
    if (jt != bins.begin()) far = std::max(far, 0.5 * (e.x + std::prev(jt)->x));
  }
  far = at_end ? std::min(far, 0.5 * (e.x + neighbour)) : std::max(far, 0.5 * (e.x + neighbour));
  std::optional<Estimate> est = surfaceEnd(strip, z0, tol, s_ref, dir, far, L, inner_end);
  if (!est) return;
  // A face going down from the end (a wall under the edge, seen from across a gap): its own
  // points place the edge, as a riser's.
  if (const std::optional<Estimate> face =
          faceEstimate(strip, est->s - 0.03, est->s + 0.03, z0 - 1.0, z0, tol)) {
    // A wall: a narrow band in s, spanning some height.
    if (std::fabs(face->s - est->s) <= 0.03 && face->sigma <= 0.008 && face->z_span >= 0.03)
      est = face;
  }
  est->s = at_end ? std::min(est->s, far) : std::max(est->s, far);
  // Never across the run's own steps (or its other end).
  if (at_end ? est->s <= inner : est->s >= inner) return;
  // Trim the samples beyond the end, then close the run at it.
  if (at_end) {
    while (v.size() > 1 && v.back().x >= est->s) v.pop_back();
    if (v.back().x >= est->s) return;
    v.push_back({est->s, z0});
    r.u[1] = est->u;
  } else {
    while (v.size() > 1 && v.front().x <= est->s) v.erase(v.begin());
    if (v.front().x <= est->s) return;
    v.insert(v.begin(), {est->s, z0});
    r.u[0] = est->u;
  }
  ++st.ends;
}

}  // namespace

terrain2d::HeightProfile refineEdges(const std::vector<Point2>& bins,
                                     const std::vector<Point2>& points, const EdgeParams& p,
                                     EdgeStats* stats) {
  EdgeStats st;
  std::vector<std::vector<Point2>> runs;
  for (const Point2& b : bins) {
    if (runs.empty() || b.x - runs.back().back().x > p.max_gap + 1e-9) runs.emplace_back();
    runs.back().push_back(b);
  }
  terrain2d::HeightProfile out;
  if (points.empty()) {
    out.runs = std::move(runs);
    if (stats) *stats = st;
    return out;
  }
  const Strip strip(points);
  std::vector<OutRun> done;
  for (std::size_t n = 0; n < runs.size(); ++n) {
    const std::vector<Point2>& run = runs[n];
    const double lo = n > 0 ? 0.5 * (runs[n - 1].back().x + run.front().x) : -1e300;
    const double hi = n + 1 < runs.size() ? 0.5 * (run.back().x + runs[n + 1].front().x) : 1e300;
    std::vector<Transition> ts = findTransitions(run, p);
    for (Transition& t : ts) placeStep(run, strip, p, lo, hi, t);
    // Keep the placed steps, each clear of the one before it.
    std::vector<Transition> kept;
    for (const Transition& t : ts)
      if (t.valid && (kept.empty() || t.end_a > kept.back().start_b + 1e-6)) kept.push_back(t);
    std::vector<OutRun> pieces;
    OutRun cur;
    auto last = [&cur]() {
      double x = cur.samples.empty() ? -1e300 : cur.samples.back().x;
      if (!cur.steps.empty()) x = std::max(x, cur.steps.back().s);
      return x;
    };
    // At a transition: a step inside the run, or the run ends and a new one starts (the far
    // side of the step was hidden).
    auto close = [&](const Transition& t) {
      if (t.connected && !cur.samples.empty() && t.s > last()) {
        cur.steps.push_back({t.s, t.za_edge, t.zb_edge, t.u});
        ++st.steps;
        return;
      }
      if (!cur.samples.empty() && t.end_a > last()) {
        cur.samples.push_back({t.end_a, t.za_edge});
        cur.u[1] = t.u_a;
      }
      if (!cur.samples.empty()) pieces.push_back(std::move(cur));
      cur = OutRun{};
      cur.samples.push_back({t.start_b, t.zb_edge});
      cur.u[0] = t.u_b;
      ++st.split_steps;
    };
    std::size_t q = 0;  // the next transition
    for (std::size_t k = 0; k < run.size(); ++k) {
      while (q < kept.size() && k == kept[q].j) close(kept[q++]);
      const Transition* prev = q > 0 ? &kept[q - 1] : nullptr;
      const Transition* next = q < kept.size() ? &kept[q] : nullptr;
      const Point2 b = run[k];
      const double lo = prev ? prev->start_b : -1e300;
      const double hi = next ? next->end_a : 1e300;
      if (b.x <= lo || b.x >= hi) continue;
      // Near a step, a bin's height comes from the points of its own side only.
      const double a0 = b.x - 0.5 * p.step, a1 = b.x + 0.5 * p.step;
      Point2 sample = b;
      // The points of the riser face reach into its levels' tolerance: a centimetre clear.
      if (prev && b.x < prev->w_hi + p.step) {
        const std::vector<double> z =
            strip.level(std::max(a0, lo + 0.01), a1, prev->zb, std::min(prev->tol, 0.015), true);
        if (z.empty()) continue;
        sample.z = median(z);
      } else if (next && b.x > next->w_lo - p.step) {
        const std::vector<double> z =
            strip.level(a0, std::min(a1, hi - 0.01), next->za, std::min(next->tol, 0.015), true);
        if (z.empty()) continue;
        sample.z = median(z);
      }
      if (sample.x <= last()) continue;
      cur.samples.push_back(sample);
    }
    if (!cur.samples.empty()) pieces.push_back(std::move(cur));
    for (OutRun& r : pieces) {
      // A step with nothing after it: the run ends at the step.
      while (!r.steps.empty() && r.samples.back().x <= r.steps.back().s) {
        const terrain2d::ProfileStep s = r.steps.back();
        r.steps.pop_back();
        while (!r.samples.empty() && r.samples.back().x >= s.s) r.samples.pop_back();
        r.samples.push_back({s.s, s.z_before});
        r.u[1] = s.uncertainty;
        --st.steps;
      }
      done.push_back(std::move(r));
    }
  }
  // The ends seen from the points, in order: each bounded by its neighbours.
  for (std::size_t i = 0; i < done.size(); ++i) {
    OutRun& r = done[i];
    if (r.samples.empty()) continue;
    const double before =
        i > 0 && !done[i - 1].samples.empty() ? done[i - 1].samples.back().x : -1e300;
    const double after =
        i + 1 < done.size() && !done[i + 1].samples.empty() ? done[i + 1].samples.front().x : 1e300;
    if (r.u[0] == 0.0) refineEnd(r, strip, p, false, bins, before, st);
    if (r.u[1] == 0.0) refineEnd(r, strip, p, true, bins, after, st);
  }
  for (OutRun& r : done) {
    if (r.samples.empty()) continue;
    out.runs.push_back(std::move(r.samples));
    out.steps.push_back(std::move(r.steps));
    out.end_uncertainty.push_back(r.u);
  }
  if (stats) *stats = st;
  return out;
}

}  // namespace footholds::perception
