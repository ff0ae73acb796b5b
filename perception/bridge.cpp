#include "perception/bridge.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace footholds::perception {
namespace {

using capture::Point2;
using terrain2d::InferredSpan;
using terrain2d::ProfileStep;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// One gap between two runs and what the rays say over its bins.
struct Gap {
  Point2 a, b;                 ///< the near run's last sample, the far run's first
  long k0 = 0, k1 = -1;        ///< its bins, k step strictly between a and b
  std::vector<double> lowest;  ///< the lowest ray over each bin
  bool under = false;          ///< a ray passed under the line
  [[nodiscard]] double line(double s) const { return a.z + (b.z - a.z) * (s - a.x) / (b.x - a.x); }
};

/// The slope of the ground on both sides of a gap: one slope, an intercept per side (least
/// squares), from the measured samples within `span` of it; 0 when they are too few or too
/// close together to say.
double sideSlope(const std::vector<Point2>& near, const std::vector<Point2>& far, const Gap& g,
                 double span) {
  double sxx = 0.0, sxz = 0.0;
  auto side = [&](const std::vector<Point2>& pts, bool before) {
    double n = 0.0, ms = 0.0, mz = 0.0;
    for (const Point2& q : pts) {
      if (before ? q.x < g.a.x - span || q.x > g.a.x : q.x > g.b.x + span || q.x < g.b.x) continue;
      n += 1.0, ms += q.x, mz += q.z;
    }
    if (n < 2.0) return;
    ms /= n, mz /= n;
    for (const Point2& q : pts) {
      if (before ? q.x < g.a.x - span || q.x > g.a.x : q.x > g.b.x + span || q.x < g.b.x) continue;
      sxx += (q.x - ms) * (q.x - ms), sxz += (q.x - ms) * (q.z - mz);
    }
  };
  side(near, true);
  side(far, false);
  // About ten samples over 0.2 m: fewer say nothing about the slope.
  return sxx >= 5e-3 ? sxz / sxx : 0.0;
}

}  // namespace

void bridgeGaps(terrain2d::HeightProfile& profile, const std::vector<RaySegment>& rays,
                const BridgeParams& p, BridgeStats* stats) {
  BridgeStats st;
  const std::size_t n = profile.runs.size();
  if (!(p.max_height > 0.0) || !(p.step > 0.0) || n < 2) {
    if (stats) *stats = st;
    return;
  }
  // The gaps, in s order (runs increase in s); a gap with an empty side or no bin is none.
  std::vector<Gap> gaps(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    Gap& g = gaps[i];
    if (profile.runs[i].empty() || profile.runs[i + 1].empty()) continue;
    g.a = profile.runs[i].back();
    g.b = profile.runs[i + 1].front();
    if (!(g.b.x > g.a.x) || g.b.x - g.a.x > p.max_length) continue;
    g.k0 = static_cast<long>(std::floor(g.a.x / p.step)) + 1;
    g.k1 = static_cast<long>(std::ceil(g.b.x / p.step)) - 1;
    // Strictly between the two samples, whatever the rounding of s / step.
    while (static_cast<double>(g.k0) * p.step <= g.a.x) ++g.k0;
    while (static_cast<double>(g.k1) * p.step >= g.b.x) --g.k1;
    if (g.k1 < g.k0) continue;
    g.lowest.assign(static_cast<std::size_t>(g.k1 - g.k0 + 1), kInf);
  }
  std::vector<double> starts;  // where each gap starts (non-decreasing), for the search
  for (const Gap& g : gaps)
    starts.push_back(
        std::max(starts.empty() ? -kInf : starts.back(), g.lowest.empty() ? -kInf : g.a.x));
  // Every ray over the bins it crosses: the lowest one per bin, and whether one passed under.
  for (const RaySegment& r : rays) {
    if (!(r.s1 != r.s0)) continue;  // along the vertical: over no bin
    const double lo = std::min(r.s0, r.s1), hi = std::max(r.s0, r.s1);
    // Gaps are disjoint and ordered: the first that may overlap, then on while they start
    // before the ray ends.
    std::size_t i = static_cast<std::size_t>(std::upper_bound(starts.begin(), starts.end(), lo) -
                                             starts.begin());
    if (i > 0) --i;
    for (; i < gaps.size() && starts[i] <= hi; ++i) {
      Gap& g = gaps[i];
      if (g.lowest.empty() || g.b.x < lo) continue;
      const long k0 = std::max(g.k0, static_cast<long>(std::ceil(lo / p.step)));
      const long k1 = std::min(g.k1, static_cast<long>(std::floor(hi / p.step)));
      for (long k = k0; k <= k1; ++k) {
        const double s = static_cast<double>(k) * p.step;
        const double z = r.z0 + (r.z1 - r.z0) * (s - r.s0) / (r.s1 - r.s0);
        double& low = g.lowest[static_cast<std::size_t>(k - g.k0)];
        low = std::min(low, z);
        if (z < g.line(s) - p.below) g.under = true;
      }
    }
  }
  // Join runs from near to far; a joined run's measured samples give the next gap's slope.
  const bool has_steps = !profile.steps.empty(), has_ends = !profile.end_uncertainty.empty(),
             has_inferred = !profile.inferred.empty();
  terrain2d::HeightProfile out;
  std::vector<Point2> measured;
  auto take = [&](std::size_t i, bool join) {
    std::vector<Point2>& run = profile.runs[i];
    if (!join) {
      out.runs.emplace_back();
      if (has_steps) out.steps.emplace_back();
      if (has_ends) out.end_uncertainty.push_back(profile.end_uncertainty[i]);
      out.inferred.emplace_back();
      measured.clear();
    } else if (has_ends) {
      out.end_uncertainty.back()[1] = profile.end_uncertainty[i][1];
    }
    out.runs.back().insert(out.runs.back().end(), run.begin(), run.end());
    measured.insert(measured.end(), run.begin(), run.end());
    if (has_steps)
      out.steps.back().insert(out.steps.back().end(), profile.steps[i].begin(),
                              profile.steps[i].end());
    if (has_inferred)
      out.inferred.back().insert(out.inferred.back().end(), profile.inferred[i].begin(),
                                 profile.inferred[i].end());
  };
  take(0, false);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Gap& g = gaps[i];
    bool join = false;
    if (g.lowest.empty()) {
      // Not a gap the rays can speak for (an empty side, no bin, too long).
    } else if (g.under) {
      ++st.holes;
    } else {
      double above = 0.0;
      for (long k = g.k0; k <= g.k1; ++k)
        above = std::max(above, g.lowest[static_cast<std::size_t>(k - g.k0)] -
                                    g.line(static_cast<double>(k) * p.step));
      if (!(above <= p.max_height)) {  // also a bin no ray crossed (+inf)
        ++st.unbounded;
      } else {
        const double slope = sideSlope(measured, profile.runs[i + 1], g, p.slope_span);
        const double departure = std::fabs(g.b.z - g.a.z - slope * (g.b.x - g.a.x));
        if (departure > p.min_height) {
          ++st.steps;
        } else {
          join = true;
          ++st.bridged;
          std::vector<Point2>& run = out.runs.back();
          for (long k = g.k0; k <= g.k1; ++k) {
            const double s = static_cast<double>(k) * p.step;
            run.push_back({s, g.line(s)});
          }
          out.inferred.back().push_back({g.a.x, g.b.x, std::max(above, departure)});
        }
      }
    }
    take(i + 1, join);
  }
  if (st.bridged == 0 && !has_inferred) out.inferred.clear();
  profile = std::move(out);
  if (stats) *stats = st;
}

}  // namespace footholds::perception
