#include "terrain2d/simplify.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polyline_simplification_2/Squared_distance_cost.h>
#include <CGAL/Polyline_simplification_2/Stop_above_cost_threshold.h>
#include <CGAL/Polyline_simplification_2/simplify.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <string>

#include "common/error.h"

namespace footholds::terrain2d {
namespace {

namespace PS = CGAL::Polyline_simplification_2;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = K::Point_2;

double segmentDistance(capture::Point2 p, capture::Point2 a, capture::Point2 b) {
  const double ex = b.x - a.x, ez = b.z - a.z;
  const double len2 = ex * ex + ez * ez;
  double t = len2 > 0.0 ? ((p.x - a.x) * ex + (p.z - a.z) * ez) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p.x - (a.x + t * ex), p.z - (a.z + t * ez));
}

/// Median spacing of consecutive samples along s.
double medianSpacing(const std::vector<capture::Point2>& run) {
  std::vector<double> d;
  for (std::size_t i = 1; i < run.size(); ++i) d.push_back(run[i].x - run[i - 1].x);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace

void SimplifyOptions::validate() const {
  FOOTHOLDS_REQUIRE(std::isfinite(tolerance) && tolerance > 0.0 && tolerance <= 10.0,
                    "terrain.tolerance must be in (0, 10] (got " + std::to_string(tolerance) + ")");
}

std::vector<capture::Point2> cleanRun(const std::vector<capture::Point2>& run,
                                      std::size_t run_index) {
  for (std::size_t j = 0; j < run.size(); ++j) {
    if (!std::isfinite(run[j].x) || !std::isfinite(run[j].z)) {
      throw Error(ErrorKind::kInput, "profile run " + std::to_string(run_index) + " sample " +
                                         std::to_string(j) + " is not finite (NaN or Inf)");
    }
  }
  std::vector<capture::Point2> out(run);
  std::stable_sort(out.begin(), out.end(),
                   [](capture::Point2 a, capture::Point2 b) { return a.x < b.x; });
  // One sample per s: the highest.
  std::vector<capture::Point2> unique;
  for (const capture::Point2& p : out) {
    if (!unique.empty() && unique.back().x == p.x) {
      unique.back().z = std::max(unique.back().z, p.z);
    } else {
      unique.push_back(p);
    }
  }
  return unique;
}

capture::Polyline simplifyRun(const std::vector<capture::Point2>& run, const SimplifyOptions& opt) {
  FOOTHOLDS_CHECK(run.size() >= 2);
  std::vector<CgalPoint> pts;
  pts.reserve(run.size());
  for (const capture::Point2& p : run) pts.emplace_back(p.x, p.z);
  std::vector<CgalPoint> kept;
  PS::simplify(pts.begin(), pts.end(), PS::Squared_distance_cost(),
               PS::Stop_above_cost_threshold(opt.tolerance * opt.tolerance),
               std::back_inserter(kept));
  capture::Polyline poly;
  poly.reserve(kept.size());
  for (const CgalPoint& p : kept) poly.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y())});
  // CGAL keeps the end points; make them bit-exact.
  poly.front() = run.front();
  poly.back() = run.back();
  return poly;
}

double maxDeviation(const std::vector<capture::Point2>& samples, const capture::Polyline& poly) {
  // Samples and vertices both increase in s: measure each sample against the segments around
  // its s (an upper bound of its distance to the polyline), in one pass.
  double worst = 0.0;
  const std::size_t m = poly.size();
  std::size_t j = 0;
  for (const capture::Point2& p : samples) {
    if (m == 1) {
      worst = std::max(worst, std::hypot(p.x - poly[0].x, p.z - poly[0].z));
      continue;
    }
    while (j + 2 < m && poly[j + 1].x < p.x) ++j;
    double best = 1e300;
    const std::size_t lo = j > 0 ? j - 1 : 0, hi = std::min(m - 2, j + 2);
    for (std::size_t k = lo; k <= hi; ++k)
      best = std::min(best, segmentDistance(p, poly[k], poly[k + 1]));
    worst = std::max(worst, best);
  }
  return worst;
}

namespace {

/// Makes riser segments of a simplified run vertical when the tolerance still holds.
std::size_t snapRisers(const std::vector<capture::Point2>& run, const SimplifyOptions& opt,
                       capture::Polyline& poly) {
  if (!opt.snap_risers || poly.size() < 2) return 0;
  const double spacing = medianSpacing(run);
  capture::Polyline snapped = poly;
  std::size_t n = 0;
  for (std::size_t i = 0; i + 1 < snapped.size(); ++i) {
    capture::Point2& a = snapped[i];
    capture::Point2& b = snapped[i + 1];
    const double dx = b.x - a.x;
    if (dx <= 0.0 || dx > 1.5 * spacing || std::fabs(b.z - a.z) <= 2.0 * opt.tolerance) continue;
    // At the run's ends the end point stays put; elsewhere both meet at the middle.
    const double x = i == 0 ? a.x : (i + 2 == snapped.size() ? b.x : 0.5 * (a.x + b.x));
    a.x = b.x = x;
    ++n;
  }
  // Keep the tolerance guarantee: snap only if every sample is still within it.
  if (n == 0 || maxDeviation(run, snapped) > opt.tolerance) return 0;
  poly = std::move(snapped);
  return n;
}

}  // namespace

capture::Terrain simplifyProfile(const HeightProfile& profile, const SimplifyOptions& opt,
                                 SimplifyStats* stats, capture::VertexUncertainty* uncertainty,
                                 InferredTerrain* inferred) {
  opt.validate();
  FOOTHOLDS_REQUIRE(profile.steps.empty() || profile.steps.size() == profile.runs.size(),
                    "the profile's steps must be one list per run");
  FOOTHOLDS_REQUIRE(
      profile.end_uncertainty.empty() || profile.end_uncertainty.size() == profile.runs.size(),
      "the profile's end uncertainties must be one pair per run");
  FOOTHOLDS_REQUIRE(profile.inferred.empty() || profile.inferred.size() == profile.runs.size(),
                    "the profile's inferred spans must be one list per run");
  SimplifyStats st;
  capture::Terrain terrain;
  capture::VertexUncertainty unc;
  InferredTerrain inf;
  for (std::size_t r = 0; r < profile.runs.size(); ++r) {
    ++st.runs;
    st.samples += profile.runs[r].size();
    const std::vector<capture::Point2> run = cleanRun(profile.runs[r], r);
    const std::vector<ProfileStep> none;
    const std::vector<ProfileStep>& steps = profile.steps.empty() ? none : profile.steps[r];
    if (run.size() < 2 && steps.empty()) {
      st.dropped_runs += run.empty() ? 0 : 1;
      continue;
    }
    // The pieces between steps, each closed at the steps' exact s.
    std::vector<std::vector<capture::Point2>> pieces(1);
    std::vector<double> joint_u;
    std::size_t next = 0;
    for (const ProfileStep& step : steps) {
      for (const double v : {step.s, step.z_before, step.z_after, step.uncertainty}) {
        if (!std::isfinite(v))
          throw Error(ErrorKind::kInput, "profile run " + std::to_string(r) +
                                             " has a step that is not finite (NaN or Inf)");
      }
      if (step.uncertainty < 0.0)
        throw Error(ErrorKind::kInput,
                    "profile run " + std::to_string(r) + " has a step of negative uncertainty");
      if (!joint_u.empty() && step.s <= pieces.back().front().x)
        throw Error(ErrorKind::kInput,
                    "profile run " + std::to_string(r) + ": its steps must increase in s");
      while (next < run.size() && run[next].x < step.s) pieces.back().push_back(run[next++]);
      while (next < run.size() && run[next].x == step.s) ++next;  // on the riser itself
      pieces.back().push_back({step.s, step.z_before});
      pieces.emplace_back(1, capture::Point2{step.s, step.z_after});
      joint_u.push_back(step.uncertainty);
      ++st.steps;
    }
    while (next < run.size()) pieces.back().push_back(run[next++]);
    capture::Polyline poly;
    std::vector<double> u;
    std::vector<capture::Point2> all;  // every sample, for the deviation
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      std::vector<capture::Point2>& piece = pieces[i];
      all.insert(all.end(), piece.begin(), piece.end());
      capture::Polyline part;
      if (piece.size() >= 2) {
        part = simplifyRun(piece, opt);
        if (steps.empty()) st.risers_snapped += snapRisers(piece, opt, part);
      } else {
        part = piece;  // a step right at the run's end: a single vertex
      }
      const double u_start = i > 0 ? joint_u[i - 1] : 0.0;
      const double u_end = i + 1 < pieces.size() ? joint_u[i] : 0.0;
      for (std::size_t k = 0; k < part.size(); ++k) {
        poly.push_back(part[k]);
        u.push_back(k == 0 ? u_start : (k + 1 == part.size() ? u_end : 0.0));
      }
      if (part.size() == 1 && i > 0 && i + 1 < pieces.size()) u.back() = std::max(u_start, u_end);
    }
    if (poly.size() < 2) {
      ++st.dropped_runs;
      continue;
    }
    if (!profile.end_uncertainty.empty()) {
      u.front() = std::max(u.front(), profile.end_uncertainty[r][0]);
      u.back() = std::max(u.back(), profile.end_uncertainty[r][1]);
    }
    // Inferred ground: a vertex inside a span may be off by its height; a segment over one
    // may rise by it.
    const std::vector<InferredSpan> no_spans;
    const std::vector<InferredSpan>& spans =
        profile.inferred.empty() ? no_spans : profile.inferred[r];
    std::vector<double> h(poly.size(), 0.0);
    for (const InferredSpan& sp : spans) {
      if (!std::isfinite(sp.s0) || !std::isfinite(sp.s1) || !std::isfinite(sp.height) ||
          sp.height < 0.0 || sp.s1 < sp.s0)
        throw Error(ErrorKind::kInput, "profile run " + std::to_string(r) +
                                           " has an inferred span that is not finite, "
                                           "reversed or of negative height");
      for (std::size_t k = 0; k < poly.size(); ++k) {
        if (poly[k].x > sp.s0 && poly[k].x < sp.s1) u[k] = std::max(u[k], sp.height);
        const double lo = poly[k > 0 ? k - 1 : k].x, hi = poly[k + 1 < poly.size() ? k + 1 : k].x;
        if (sp.s1 > lo && sp.s0 < hi) h[k] = std::max(h[k], sp.height);
      }
    }
    st.max_deviation = std::max(st.max_deviation, maxDeviation(all, poly));
    st.vertices += poly.size();
    terrain.push_back(std::move(poly));
    unc.push_back(std::move(u));
    inf.spans.push_back(spans);
    inf.height_uncertainty.push_back(std::move(h));
  }
  if (stats) *stats = st;
  if (uncertainty) *uncertainty = std::move(unc);
  if (inferred) *inferred = std::move(inf);
  return terrain;
}

}  // namespace footholds::terrain2d
