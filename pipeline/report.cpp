#include "pipeline/report.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "common/error.h"
#include "pipeline/atlas.h"
#include "pipeline/plot.h"
#include "pipeline/png.h"
#include "pipeline/report_backend.h"
#include "pipeline/view_points.h"

namespace footholds::pipeline {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(120, 120, 120), kLightGrey(225, 225, 225),
    kWhite(255, 255, 255), kRed(kFeasibleBgr[0], kFeasibleBgr[1], kFeasibleBgr[2]),
    kBlue(kInfeasibleBgr[0], kInfeasibleBgr[1], kInfeasibleBgr[2]), kPath(90, 90, 235),
    kBand(150, 220, 150), kArrow(0, 140, 0), kDropped(190, 190, 190), kChosen(0, 140, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kPi = 3.14159265358979323846;

using plot::axes;
using plot::encode;
using plot::fit;
using plot::fmt;
using plot::Frame;
using plot::tickStep;

/// A legend entry: a filled dot, a line, or a band swatch, in a colour.
struct Entry {
  enum Kind { kDot, kLine, kSwatch, kDashed } kind;
  cv::Scalar colour;
  std::string label;
};

/// A candidate's CoM path (paper eq. (15)) from where it starts (the push, or its touchdown)
/// to above its foothold, in image pixels.
template <class F>
std::vector<cv::Point> capturePath(const capture::Candidate& c, const F& f) {
  const capture::State& t = c.touchdown;
  std::vector<cv::Point> pts;
  for (int j = 0; j <= 60; ++j) {
    const double x = t.x + (c.x - t.x) * j / 60.0;
    pts.push_back(f.px(x, c.pathZ(x)));
  }
  return pts;
}

/// A dashed line from a to b: dashes of `dash` px, gaps of `gap` px.
void dashedLine(cv::Mat& img, cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness,
                double dash = 7.0, double gap = 5.0) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  if (len < 1.0) return;
  for (double t = 0.0; t < len; t += dash + gap) {
    const double e = std::min(len, t + dash);
    const cv::Point p(static_cast<int>(std::lround(a.x + (b.x - a.x) * t / len)),
                      static_cast<int>(std::lround(a.y + (b.y - a.y) * t / len)));
    const cv::Point q(static_cast<int>(std::lround(a.x + (b.x - a.x) * e / len)),
                      static_cast<int>(std::lround(a.y + (b.y - a.y) * e / len)));
    cv::line(img, p, q, colour, thickness, cv::LINE_AA);
  }
}

void legend(cv::Mat& img, const cv::Rect& plot, const std::vector<Entry>& items) {
  const int w = 290, h = 22 * static_cast<int>(items.size()) + 10;
  const cv::Rect box(plot.x + plot.width - w - 10, plot.y + 10, w, h);
  cv::rectangle(img, box, kWhite, cv::FILLED);
  cv::rectangle(img, box, kGrey, 1);
  for (std::size_t i = 0; i < items.size(); ++i) {
    const cv::Point p(box.x + 18, box.y + 18 + 22 * static_cast<int>(i));
    const Entry& e = items[i];
    if (e.kind == Entry::kDot) cv::circle(img, p, 4, e.colour, cv::FILLED, cv::LINE_8);
    if (e.kind == Entry::kLine)
      cv::line(img, {p.x - 10, p.y}, {p.x + 10, p.y}, e.colour, 2, cv::LINE_AA);
    if (e.kind == Entry::kSwatch)
      cv::rectangle(img, {p.x - 10, p.y - 6}, {p.x + 10, p.y + 6}, e.colour, cv::FILLED);
    if (e.kind == Entry::kDashed)
      dashedLine(img, {p.x - 10, p.y}, {p.x + 10, p.y}, e.colour, 2, 5, 4);
    cv::putText(img, e.label, {p.x + 22, p.y + 5}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
}

/// The heights a view's colour scale is taken from: every one up to 4M points, else every
/// k-th (the percentiles of a large cloud without a copy of all its heights).
class HeightSample {
 public:
  explicit HeightSample(std::size_t total)
      : stride_(std::max<std::size_t>(
            1, total / (std::size_t{1} << 22) + (total % (1u << 22) ? 1 : 0))) {
    zs_.reserve(std::min<std::size_t>(total, std::size_t{1} << 22));
  }
  void add(float z) {
    if (seen_++ % stride_ == 0) zs_.push_back(z);
  }
  std::vector<float> take() { return std::move(zs_); }

 private:
  std::size_t stride_, seen_ = 0;
  std::vector<float> zs_;
};

/// The values of ranks `lo` <= `hi` of `v` (as std::nth_element places them), exactly, in
/// two passes: a histogram of the values' order-preserving 32-bit keys by their top 12 bits
/// finds the bins the ranks fall in, and only those bins' values are selected among. The
/// values are finite.
std::pair<float, float> ranks(const std::vector<float>& v, std::size_t lo, std::size_t hi) {
  auto key = [](float f) {
    std::uint32_t b;
    std::memcpy(&b, &f, 4);
    return (b & 0x80000000u) ? ~b : b | 0x80000000u;  // ascending with the float's value
  };
  constexpr int kShift = 20;
  std::vector<std::size_t> count(std::size_t{1} << (32 - kShift), 0);
  for (const float f : v) ++count[key(f) >> kShift];
  auto binOf = [&](std::size_t rank, std::size_t* below) {
    std::size_t seen = 0, b = 0;
    while (seen + count[b] <= rank) seen += count[b++];
    *below = seen;
    return b;
  };
  std::size_t below_lo = 0, below_hi = 0;
  const std::size_t b_lo = binOf(lo, &below_lo), b_hi = binOf(hi, &below_hi);
  std::vector<float> in_lo, in_hi;
  in_lo.reserve(count[b_lo]);
  if (b_hi != b_lo) in_hi.reserve(count[b_hi]);
  for (const float f : v) {
    const std::size_t b = key(f) >> kShift;
    if (b == b_lo) in_lo.push_back(f);
    if (b == b_hi && b_hi != b_lo) in_hi.push_back(f);
  }
  std::vector<float>& h = b_hi == b_lo ? in_lo : in_hi;
  const auto at_lo = static_cast<std::ptrdiff_t>(lo - below_lo);
  const auto at_hi = static_cast<std::ptrdiff_t>(hi - below_hi);
  std::nth_element(in_lo.begin(), in_lo.begin() + at_lo, in_lo.end());
  const float p_lo = in_lo[static_cast<std::size_t>(at_lo)];
  std::nth_element(h.begin(), h.begin() + at_hi, h.end());
  return {p_lo, h[static_cast<std::size_t>(at_hi)]};
}

/// Limits outside which a value is a far outlier: beyond the 0.5th or 99.5th percentile by
/// more than the span between them (at least 1 m). `outside`: whether some value is.
struct Limits {
  double lo = -std::numeric_limits<double>::infinity(),
         hi = std::numeric_limits<double>::infinity();
  bool outside = false;
  [[nodiscard]] bool contains(double v) const { return v >= lo && v <= hi; }
};
Limits outlierLimits(const std::vector<float>& v) {
  Limits l;
  if (v.empty()) return l;
  const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
  const double lo_all = *mn, hi_all = *mx;
  const std::size_t lo = v.size() / 200, hi = v.size() - 1 - v.size() / 200;
  const auto [f_lo, f_hi] = ranks(v, lo, hi);
  const double p_lo = f_lo, p_hi = f_hi;
  const double span = std::max(p_hi - p_lo, 1.0);
  l.lo = p_lo - span, l.hi = p_hi + span;
  l.outside = lo_all < l.lo || hi_all > l.hi;
  return l;
}

std::size_t viewPointCount(const perception::PerceptionResult& p) {
  const std::optional<perception::PointCloud>& c = viewCloud(p);
  return c ? c->size() : p.map ? p.map->leafCount() : 0;
}

/// The top of each pixel of the plot, each point a square of about 2 cm (r pixels to each
/// side): 1 + level(z) of the highest point drawn on the pixel, 0 where nothing was seen (a
/// 16-bit map; `points(g)` calls g(point) for each point to draw). `level` maps a height to
/// 0..255 and never decreases with it, so the highest level is the level of the highest point.
/// Each point marks its own pixel (on a map r pixels wider than the plot on each side, for the
/// points whose square reaches in from outside), and a dilation by the square (OpenCV's
/// morphology) gives every pixel the highest mark within r: the same map as drawing each
/// point's square, in one write a point.
template <class Points, class Level>
cv::Mat splatLevels(Points&& points, const Frame& f, const cv::Rect& plot, Level&& level) {
  const int r_px = std::max(0, static_cast<int>(std::lround(0.01 * f.k)));
  const int w = plot.width + 2 * r_px, h = plot.height + 2 * r_px;
  cv::Mat marks(h, w, CV_16U, cv::Scalar(0));
  const int ox = plot.x - r_px, oy = plot.y - r_px;  // the image pixel of marks(0, 0)
  points([&](const perception::Point3f& p) {
    const cv::Point q = f.px(p.x, p.y);
    const int u = q.x - ox, v = q.y - oy;
    if (u < 0 || v < 0 || u >= w || v >= h) return;
    std::uint16_t& m = marks.ptr<std::uint16_t>(v)[u];
    m = std::max(m, static_cast<std::uint16_t>(1 + level(p.z)));
  });
  if (r_px == 0) return marks;
  cv::Mat top;
  cv::dilate(marks, top,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r_px + 1, 2 * r_px + 1)),
             cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  return top(cv::Rect(r_px, r_px, plot.width, plot.height)).clone();
}

/// The 2nd and 98th percentiles of the heights (a range for the colours).
std::pair<double, double> heightRange(const std::vector<float>& zs) {
  double z_lo = 0.0, z_hi = 1.0;
  if (!zs.empty()) {
    // The 2nd and 98th percentiles: two selections, not a sort of every height.
    const std::size_t lo = zs.size() / 50, hi = zs.size() - 1 - zs.size() / 50;
    const auto [f_lo, f_hi] = ranks(zs, lo, hi);
    z_lo = f_lo, z_hi = f_hi;
    if (z_hi <= z_lo) z_hi = z_lo + 0.1;
  }
  return {z_lo, z_hi};
}

}  // namespace

namespace opencv {

void imageThreads(int threads) { cv::setNumThreads(threads > 0 ? threads : -1); }

Image sideView(const RunResult& r, const ReportOptions& opt) {
  cv::Mat img(opt.height, opt.width, CV_8UC3, kWhite);
  const capture::State& s = r.problem.state;
  const capture::Limits& lim = r.problem.options.limits;
  const auto& cands = r.capture.candidates;
  double a0 = std::min(0.0, s.x), a1 = std::max(0.0, s.x), b0 = s.z, b1 = s.z;
  for (const capture::Polyline& line : r.problem.terrain)
    for (const capture::Point2& p : line) {
      a0 = std::min(a0, p.x), a1 = std::max(a1, p.x), b0 = std::min(b0, p.z),
      b1 = std::max(b1, p.z);
    }
  b0 -= 0.1, b1 = std::max(b1 + 0.1, s.z + 0.15), a0 -= 0.1, a1 += 0.1;
  const cv::Rect plot(80, 50, opt.width - 100, opt.height - 110);
  const Frame f = fit(a0, a1, b0, b1, plot);
  axes(img, f, plot, "s along the push [m]", "z [m]");

  // The com_height band above each foothold segment (paper eq. (12)).
  if (lim.com_height) {
    cv::Mat overlay = img.clone();
    const double lo = std::isfinite(lim.com_height->lo) ? lim.com_height->lo : 0.0;
    const double hi = std::isfinite(lim.com_height->hi) ? lim.com_height->hi : lo + 0.5;
    for (const capture::Polyline& line : r.problem.terrain)
      for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        if (line[i].x == line[i + 1].x) continue;
        const std::vector<cv::Point> poly = {
            f.px(line[i].x, line[i].z + lo), f.px(line[i + 1].x, line[i + 1].z + lo),
            f.px(line[i + 1].x, line[i + 1].z + hi), f.px(line[i].x, line[i].z + hi)};
        cv::fillConvexPoly(overlay, poly, kBand, cv::LINE_AA);
      }
    cv::Mat roi = img(plot);  // the band stays inside the plot
    cv::addWeighted(overlay(plot), 0.35, roi, 0.65, 0.0, roi);
  }
  // The strip's returns that the surface rules dropped (haze, ghost returns, tops seen from
  // below), faintly, so that a user sees what was not taken as terrain.
  std::size_t dropped_shown = 0;
  if (r.perception.dropped) {
    const perception::PushPlane& pl = r.plane;
    const double hw = r.perception.half_width;
    for (const perception::Point3f& q : r.perception.dropped->points()) {
      if (std::fabs(pl.lateral(q.x, q.y)) > hw) continue;
      const cv::Point p = f.px(pl.s(q.x, q.y), q.z);
      if (!plot.contains(p)) continue;
      cv::circle(img, p, 1, kDropped, cv::FILLED, cv::LINE_8);
      ++dropped_shown;
    }
  }
  // CoM paths of the feasible footholds (at most 12, evenly spread).
  std::vector<const capture::Candidate*> feasible;
  for (const capture::Candidate& c : cands)
    if (c.feasible()) feasible.push_back(&c);
  const std::size_t paths = std::min<std::size_t>(12, feasible.size());
  for (std::size_t i = 0; i < paths; ++i) {
    const capture::Candidate& c =
        *feasible[paths == 1 ? 0 : i * (feasible.size() - 1) / (paths - 1)];
    cv::polylines(img, capturePath(c, f), false, kPath, 1, cv::LINE_AA);
  }
  // The chosen step's whole CoM path; with a swing, the stance foot and the fall about it up
  // to that step's touchdown.
  const capture::Candidate* chosen =
      r.capture.choice.chosen ? &cands[*r.capture.choice.chosen] : nullptr;
  if (chosen) cv::polylines(img, capturePath(*chosen, f), false, kChosen, 3, cv::LINE_AA);
  if (r.capture.swing) {
    const SwingReport& w = *r.capture.swing;
    const double T =
        chosen ? chosen->swing_time : (w.touchdown ? *r.problem.options.swing.time : 0.0);
    const capture::Fall fall(s, w.stance, r.problem.options.swing.model, r.problem.options.gravity,
                             T);
    std::vector<cv::Point> arc;
    for (int j = 0; j <= 40; ++j) {
      const capture::State q = fall.at(T * j / 40.0);
      arc.push_back(f.px(q.x, q.z));
    }
    cv::polylines(img, arc, false, kArrow, 2, cv::LINE_AA);
    const capture::State td = fall.at(T);
    cv::line(img, f.px(w.stance.x, w.stance.z), f.px(td.x, td.z), kArrow, 1, cv::LINE_AA);
    cv::circle(img, f.px(td.x, td.z), 6, kArrow, 2, cv::LINE_AA);
    const cv::Point foot = f.px(w.stance.x, w.stance.z);
    const std::vector<cv::Point> tri = {
        {foot.x - 7, foot.y + 6}, {foot.x + 7, foot.y + 6}, {foot.x, foot.y - 6}};
    cv::fillConvexPoly(img, tri, kArrow, cv::LINE_AA);
  }
  // The terrain: solid where seen, dashed over inferred ground (a gap the rays bound).
  for (std::size_t pl = 0; pl < r.problem.terrain.size(); ++pl) {
    const capture::Polyline& line = r.problem.terrain[pl];
    const std::vector<terrain2d::InferredSpan> none;
    const std::vector<terrain2d::InferredSpan>& spans =
        pl < r.inferred.spans.size() ? r.inferred.spans[pl] : none;
    if (spans.empty()) {
      std::vector<cv::Point> pts;
      for (const capture::Point2& p : line) pts.push_back(f.px(p.x, p.z));
      cv::polylines(img, pts, false, kBlack, 2, cv::LINE_AA);
      continue;
    }
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const capture::Point2 a = line[i], b = line[i + 1];
      if (a.x == b.x) {  // a riser: measured, never inferred
        cv::line(img, f.px(a.x, a.z), f.px(b.x, b.z), kBlack, 2, cv::LINE_AA);
        continue;
      }
      // The segment cut at the span ends it crosses; each piece solid or dashed.
      std::vector<double> cuts{a.x, b.x};
      for (const terrain2d::InferredSpan& sp : spans)
        for (double x : {sp.s0, sp.s1})
          if (x > std::min(a.x, b.x) && x < std::max(a.x, b.x)) cuts.push_back(x);
      std::sort(cuts.begin(), cuts.end());
      auto at = [&](double x) { return f.px(x, a.z + (b.z - a.z) * (x - a.x) / (b.x - a.x)); };
      for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double mid = 0.5 * (cuts[k] + cuts[k + 1]);
        bool inferred = false;
        for (const terrain2d::InferredSpan& sp : spans)
          inferred = inferred || (mid > sp.s0 && mid < sp.s1);
        if (inferred)
          dashedLine(img, at(cuts[k]), at(cuts[k + 1]), kBlack, 2);
        else
          cv::line(img, at(cuts[k]), at(cuts[k + 1]), kBlack, 2, cv::LINE_AA);
      }
    }
  }
  // The CoM and its velocity (the motion of the next 0.3 s at constant velocity).
  const cv::Point com = f.px(s.x, s.z);
  cv::arrowedLine(img, com, f.px(s.x + 0.3 * s.vx, s.z + 0.3 * s.vz), kArrow, 2, cv::LINE_AA, 0,
                  0.25);
  cv::circle(img, com, 8, kBlack, cv::FILLED, cv::LINE_AA);
  cv::circle(img, com, 4, kWhite, cv::FILLED, cv::LINE_AA);

  std::vector<Entry> items = {{Entry::kDot, kRed, "feasible foothold"},
                              {Entry::kDot, kBlue, "infeasible capture point"},
                              {Entry::kLine, kPath, "CoM path (feasible)"},
                              {Entry::kLine, kBlack, "terrain (push plane)"},
                              {Entry::kLine, kArrow, "CoM velocity (0.3 s)"}};
  if (lim.com_height) items.push_back({Entry::kSwatch, kBand, "com_height range"});
  if (chosen) items.push_back({Entry::kLine, kChosen, "chosen step (closest), its CoM path"});
  if (r.capture.swing)
    items.push_back({Entry::kLine, kArrow, "stance foot, fall to touchdown (swing)"});
  if (r.inferred.any())
    items.push_back({Entry::kDashed, kBlack, "inferred ground (bounded by rays)"});
  if (dropped_shown > 0)
    items.push_back({Entry::kDot, kDropped, "dropped returns (haze, unseen tops)"});
  legend(img, plot, items);
  // The chosen step ringed, then the footholds, so that nothing hides them: infeasible, then
  // feasible on top.
  if (chosen) cv::circle(img, f.px(chosen->x, chosen->z), 9, kChosen, 2, cv::LINE_AA);
  for (const capture::Candidate& c : cands)
    if (!c.feasible()) cv::circle(img, f.px(c.x, c.z), 4, kBlue, cv::FILLED, cv::LINE_8);
  for (const capture::Candidate* c : feasible)
    cv::circle(img, f.px(c->x, c->z), 4, kRed, cv::FILLED, cv::LINE_8);
  // The CoM's height above the terrain below it (the highest non-vertical segment under s).
  double below = -1e300;
  for (const capture::Polyline& line : r.problem.terrain)
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const capture::Point2 a = line[i], b = line[i + 1];
      if (a.x == b.x || s.x < std::min(a.x, b.x) || s.x > std::max(a.x, b.x)) continue;
      const double zt = a.z + (s.x - a.x) / (b.x - a.x) * (b.z - a.z);
      if (zt < s.z) below = std::max(below, zt);
    }
  const std::string above =
      below > -1e300 ? " (" + fmt("%.2f", s.z - below) + " m above the terrain below it)" : "";
  const std::string title = "push v = (" + fmt("%.2f", s.vx) + ", " + fmt("%.2f", s.vz) +
                            ") m/s along (s, z), CoM z = " + fmt("%.2f", s.z) + " m" + above;
  cv::putText(img, title, {plot.x, 22}, kFont, 0.55, kBlack, 1, cv::LINE_AA);
  const std::string counts = std::to_string(cands.size()) + " candidates, " +
                             std::to_string(feasible.size()) + " feasible (red), " +
                             std::to_string(cands.size() - feasible.size()) + " infeasible (blue)";
  // Why the infeasible ones are: how many violate each limit.
  std::string why;
  for (int i = 0; i < capture::kViolationCount; ++i) {
    int n = 0;
    for (const capture::Candidate& c : cands) n += (c.violations >> i) & 1u;
    if (n > 0)
      why += (why.empty() ? "" : ", ") + std::string(capture::violationName(i)) + " " +
             std::to_string(n);
  }
  cv::putText(img, counts + (why.empty() ? "" : "; limits violated: " + why), {plot.x, 42}, kFont,
              0.45, kGrey, 1, cv::LINE_AA);
  Image out;
  out.width = opt.width, out.height = opt.height, out.px_per_m = f.k, out.u0 = f.u0, out.v0 = f.v0;
  out.title = title;
  out.png = encode(img);
  return out;
}

Image topView(const RunResult& r, const ReportOptions& opt) {
  cv::Mat img(opt.height, opt.width, CV_8UC3, kWhite);
  const perception::PushPlane& plane = r.plane;
  const perception::FilterOptions& fo = r.perception_options.filter;
  const perception::Vec3 tip = plane.toWorld(fo.crop_radius, 0.0);
  const perception::Vec3 tail = plane.toWorld(-fo.crop_behind, 0.0);
  double x0 = std::min({tip.x, tail.x}), x1 = std::max({tip.x, tail.x});
  double y0 = std::min({tip.y, tail.y}), y1 = std::max({tip.y, tail.y});
  HeightSample xs(viewPointCount(r.perception)), ys(viewPointCount(r.perception)),
      zs(viewPointCount(r.perception));
  std::size_t shown = 0;
  double px0 = x0, px1 = x1, py0 = y0, py1 = y1;
  forEachViewPoint(r.perception, [&](const perception::Point3f& p) {
    ++shown;
    xs.add(p.x), ys.add(p.y), zs.add(p.z);
    px0 = std::min<double>(px0, p.x), px1 = std::max<double>(px1, p.x);
    py0 = std::min<double>(py0, p.y), py1 = std::max<double>(py1, p.y);
  });
  // The points' extent, robust: a few far returns (a reflection, a sensor glitch at 1e10 m)
  // must not shrink the mapped area to a dot. With far ones, the extent of the others.
  const Limits lx = outlierLimits(xs.take()), ly = outlierLimits(ys.take());
  if (lx.outside || ly.outside)
    forEachViewPoint(r.perception, [&](const perception::Point3f& p) {
      if (!lx.contains(p.x) || !ly.contains(p.y)) return;
      x0 = std::min<double>(x0, p.x), x1 = std::max<double>(x1, p.x);
      y0 = std::min<double>(y0, p.y), y1 = std::max<double>(y1, p.y);
    });
  else
    x0 = px0, x1 = px1, y0 = py0, y1 = py1;
  const cv::Rect plot(80, 50, opt.width - 190, opt.height - 110);
  const Frame f = fit(x0 - 0.1, x1 + 0.1, y0 - 0.1, y1 + 0.1, plot);
  const std::pair<double, double> z_range = heightRange(zs.take());
  const double z_lo = z_range.first, z_hi = z_range.second;  // (lambdas capture them)
  const cv::Mat top = splatLevels(
      [&](auto&& g) { forEachViewPoint(r.perception, g); }, f, plot,
      [&](float z) {
        return static_cast<unsigned char>(std::clamp((z - z_lo) / (z_hi - z_lo), 0.0, 1.0) * 255.0);
      });
  cv::Mat grey(plot.height, plot.width, CV_8U), mask(plot.height, plot.width, CV_8U);
  for (int v = 0; v < plot.height; ++v) {
    const std::uint16_t* tv = top.ptr<std::uint16_t>(v);
    unsigned char* mv = mask.ptr<unsigned char>(v);
    unsigned char* gv = grey.ptr<unsigned char>(v);
    for (int u = 0; u < plot.width; ++u) {
      mv[u] = tv[u] ? 255 : 0;
      gv[u] = static_cast<unsigned char>(tv[u] ? tv[u] - 1 : 0);
    }
  }
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_VIRIDIS);
  colour.copyTo(img(plot), mask);
  axes(img, f, plot, "x [m]", "y [m]");
  // Colour bar.
  const cv::Rect bar(plot.x + plot.width + 25, plot.y, 20, plot.height);
  cv::Mat ramp(bar.height, 1, CV_8U), ramp_colour;
  for (int v = 0; v < bar.height; ++v)
    ramp.at<unsigned char>(v, 0) =
        static_cast<unsigned char>(255.0 * (bar.height - 1 - v) / std::max(1, bar.height - 1));
  cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_VIRIDIS);
  cv::resize(ramp_colour, img(bar), bar.size(), 0, 0, cv::INTER_NEAREST);
  cv::rectangle(img, bar, kBlack, 1);
  cv::putText(img, fmt("%.2f m", z_hi), {bar.x - 5, bar.y - 8}, kFont, 0.45, kBlack, 1,
              cv::LINE_AA);
  cv::putText(img, fmt("%.2f m", z_lo), {bar.x - 5, bar.y + bar.height + 18}, kFont, 0.45, kBlack,
              1, cv::LINE_AA);
  // The push line, the CoM, the footholds.
  cv::line(img, f.px(tail.x, tail.y), f.px(tip.x, tip.y), kWhite, 3, cv::LINE_AA);
  cv::line(img, f.px(tail.x, tail.y), f.px(tip.x, tip.y), kBlack, 1, cv::LINE_AA);
  const cv::Point com = f.px(plane.com().x, plane.com().y);
  cv::arrowedLine(
      img, com,
      f.px(plane.com().x + 0.3 * plane.velocity().x, plane.com().y + 0.3 * plane.velocity().y),
      kArrow, 2, cv::LINE_AA, 0, 0.25);
  cv::circle(img, com, 8, kBlack, cv::FILLED, cv::LINE_AA);
  cv::circle(img, com, 4, kWhite, cv::FILLED, cv::LINE_AA);
  legend(img, plot,
         {{Entry::kDot, kRed, "feasible foothold"},
          {Entry::kDot, kBlue, "infeasible capture point"},
          {Entry::kLine, kBlack, "push line"}});
  if (r.capture.choice.chosen) {  // the chosen step, under the footholds
    const capture::Candidate& c = r.capture.candidates[*r.capture.choice.chosen];
    const perception::Vec3 w = plane.toWorld(c.x, c.z);
    cv::circle(img, f.px(w.x, w.y), 8, kChosen, 2, cv::LINE_AA);
  }
  // The footholds last, so that nothing hides them: infeasible, then feasible on top.
  for (int pass = 0; pass < 2; ++pass)
    for (const capture::Candidate& c : r.capture.candidates) {
      if (c.feasible() != (pass == 1)) continue;
      const perception::Vec3 w = plane.toWorld(c.x, c.z);
      cv::circle(img, f.px(w.x, w.y), 3, c.feasible() ? kRed : kBlue, cv::FILLED, cv::LINE_8);
    }

  cv::putText(img,
              "top view, coloured by height | push direction (" + fmt("%.2f", plane.dx()) + ", " +
                  fmt("%.2f", plane.dy()) + ") | " + std::to_string(shown) + " points",
              {plot.x, 30}, kFont, 0.55, kBlack, 1, cv::LINE_AA);
  Image out;
  out.width = opt.width, out.height = opt.height, out.px_per_m = f.k, out.u0 = f.u0, out.v0 = f.v0;
  out.png = encode(img);
  return out;
}

namespace {

/// Speed bands of an atlas: at most 8, each a run of the atlas's speeds, coloured from slow
/// (dark) to fast (bright) along a colour map.
struct SpeedBands {
  std::vector<double> lo, hi;  ///< the band's slowest and fastest speed
  std::vector<cv::Scalar> colour;
  [[nodiscard]] int of(double v) const {
    for (std::size_t b = 0; b < hi.size(); ++b)
      if (v <= hi[b] + 1e-9) return static_cast<int>(b);
    return static_cast<int>(hi.size()) - 1;
  }
};

SpeedBands speedBands(const std::vector<double>& speeds) {
  SpeedBands b;
  const std::size_t n = speeds.size(), nb = std::min<std::size_t>(n, 8);
  cv::Mat ramp(1, static_cast<int>(nb), CV_8U), colour;
  for (std::size_t i = 0; i < nb; ++i) {
    const std::size_t first = i * n / nb, last = (i + 1) * n / nb - 1;
    b.lo.push_back(speeds[first]);
    b.hi.push_back(speeds[last]);
    ramp.at<unsigned char>(0, static_cast<int>(i)) =
        static_cast<unsigned char>(nb > 1 ? 40 + 215 * i / (nb - 1) : 200);
  }
  cv::applyColorMap(ramp, colour, cv::COLORMAP_PLASMA);
  for (std::size_t i = 0; i < nb; ++i) {
    const cv::Vec3b c = colour.at<cv::Vec3b>(0, static_cast<int>(i));
    b.colour.emplace_back(c[0], c[1], c[2]);
  }
  return b;
}

std::string bandLabel(const SpeedBands& b, std::size_t i) {
  return b.lo[i] == b.hi[i] ? fmt("%.2f m/s", b.lo[i])
                            : fmt("%.2f", b.lo[i]) + " - " + fmt("%.2f m/s", b.hi[i]);
}

}  // namespace

Image atlasView(const Atlas& a, const ReportOptions& opt) {
  cv::Mat img(opt.height, opt.width, CV_8UC3, kWhite);
  const AtlasRaster& r = a.raster;
  const perception::Vec3& com = a.directions.front().plane.com();
  // The view: the capture region and 0.5 m around the CoM, with a margin; the whole raster
  // when nothing is captured.
  double x0 = com.x - 0.5, x1 = com.x + 0.5, y0 = com.y - 0.5, y1 = com.y + 0.5;
  bool any = false;
  for (int row = 0; row < r.height; ++row)
    for (int col = 0; col < r.width; ++col) {
      if (std::isnan(r.max_speed[r.index(col, row)])) continue;
      any = true;
      const double cx = r.origin_x + col * r.resolution, cy = r.origin_y + row * r.resolution;
      x0 = std::min(x0, cx), x1 = std::max(x1, cx + r.resolution);
      y0 = std::min(y0, cy), y1 = std::max(y1, cy + r.resolution);
    }
  if (any) {
    x0 -= 0.3, x1 += 0.3, y0 -= 0.3, y1 += 0.3;
  } else {
    x0 = r.origin_x, x1 = r.origin_x + r.width * r.resolution;
    y0 = r.origin_y, y1 = r.origin_y + r.height * r.resolution;
  }
  // The points inside the atlas's area.
  auto in_area = [&](auto&& g) {
    forEachViewPoint(a.perception, [&](const perception::Point3f& p) {
      if (!(p.x < x0 || p.x > x1 || p.y < y0 || p.y > y1)) g(p);
    });
  };
  std::size_t n_inside = 0;
  in_area([&](const perception::Point3f&) { ++n_inside; });
  HeightSample zs(n_inside);
  in_area([&](const perception::Point3f& p) { zs.add(p.z); });
  const cv::Rect plot(80, 50, opt.width - 380, opt.height - 110);
  const Frame f = fit(x0, x1, y0, y1, plot);
  const std::pair<double, double> z_range = heightRange(zs.take());
  const double z_lo = z_range.first, z_hi = z_range.second;  // (lambdas capture them)
  // The mapped area in grey, lighter higher.
  const cv::Mat top = splatLevels(in_area, f, plot, [&](float z) {
    return static_cast<unsigned char>(120.0 +
                                      110.0 * std::clamp((z - z_lo) / (z_hi - z_lo), 0.0, 1.0));
  });
  for (int v = 0; v < plot.height; ++v) {
    const std::uint16_t* tv = top.ptr<std::uint16_t>(v);
    for (int u = 0; u < plot.width; ++u) {
      if (!tv[u]) continue;
      const auto g = static_cast<unsigned char>(tv[u] - 1);
      img.at<cv::Vec3b>(plot.y + v, plot.x + u) = cv::Vec3b(g, g, g);
    }
  }
  axes(img, f, plot, "x [m]", "y [m]");
  // The push directions (under the capture region), then the region: each cell with a
  // feasible foothold, by the band of its fastest push.
  const double reach = a.perception_options.filter.crop_radius;
  cv::Mat inside = img(plot);  // drawing on the plot's view clips the rays to it
  for (const AtlasDirection& d : a.directions) {
    const perception::Vec3 tip = d.plane.toWorld(reach, 0.0);
    cv::line(inside, f.px(com.x, com.y) - plot.tl(), f.px(tip.x, tip.y) - plot.tl(), kBlack, 1,
             cv::LINE_AA);
  }
  const SpeedBands bands = speedBands(a.speeds);
  for (int row = 0; row < r.height; ++row)
    for (int col = 0; col < r.width; ++col) {
      const float vmax = r.max_speed[r.index(col, row)];
      if (std::isnan(vmax)) continue;
      const double cx = r.origin_x + col * r.resolution, cy = r.origin_y + row * r.resolution;
      cv::Point p0 = f.px(cx, cy + r.resolution), p1 = f.px(cx + r.resolution, cy);
      if (p1.x - p0.x < 2) p1.x = p0.x + 2;
      if (p1.y - p0.y < 2) p1.y = p0.y + 2;
      cv::rectangle(img, cv::Rect(p0, p1), bands.colour[static_cast<std::size_t>(bands.of(vmax))],
                    cv::FILLED);
    }
  const cv::Point c = f.px(com.x, com.y);
  cv::circle(img, c, 8, kBlack, cv::FILLED, cv::LINE_AA);
  cv::circle(img, c, 4, kWhite, cv::FILLED, cv::LINE_AA);
  // Legend beside the plot: the bands, then the other marks.
  const int lx = plot.x + plot.width + 20;
  int ly = plot.y + 10;
  cv::putText(img, "fastest push captured", {lx, ly}, kFont, 0.5, kBlack, 1, cv::LINE_AA);
  for (std::size_t i = bands.hi.size(); i-- > 0;) {
    ly += 24;
    cv::rectangle(img, {lx, ly - 12}, {lx + 24, ly + 4}, bands.colour[i], cv::FILLED);
    cv::putText(img, bandLabel(bands, i), {lx + 32, ly}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
  ly += 34;
  cv::line(img, {lx, ly - 4}, {lx + 24, ly - 4}, kBlack, 1, cv::LINE_AA);
  cv::putText(img, "push direction", {lx + 32, ly}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  ly += 24;
  cv::circle(img, {lx + 12, ly - 4}, 6, kBlack, cv::FILLED, cv::LINE_AA);
  cv::circle(img, {lx + 12, ly - 4}, 3, kWhite, cv::FILLED, cv::LINE_AA);
  cv::putText(img, "CoM", {lx + 32, ly}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  ly += 24;
  cv::putText(img, "grey: mapped, lighter higher", {lx, ly}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  ly += 20;
  cv::putText(img, fmt("(%.2f", z_lo) + fmt(" to %.2f m)", z_hi), {lx, ly}, kFont, 0.45, kBlack, 1,
              cv::LINE_AA);
  cv::putText(img,
              "capture atlas, top view | " + std::to_string(a.directions.size()) +
                  " directions x " + std::to_string(a.speeds.size()) + " speeds | " +
                  std::to_string(a.feasibleCount()) + " feasible footholds",
              {plot.x, 30}, kFont, 0.55, kBlack, 1, cv::LINE_AA);
  Image out;
  out.width = opt.width, out.height = opt.height, out.px_per_m = f.k, out.u0 = f.u0, out.v0 = f.v0;
  out.png = encode(img);
  return out;
}

namespace {

/// The annular sector between radii r0 < r1 and angles t0 < t1 [rad, counter-clockwise from
/// +x] about the pixel c, as a polygon (y down in the image).
std::vector<cv::Point> sector(cv::Point2d c, double r0, double r1, double t0, double t1) {
  const int n = std::max(2, static_cast<int>(std::ceil((t1 - t0) * r1 / 4.0)));  // 4 px chords
  std::vector<cv::Point> pts;
  auto at = [&](double r, double t) {
    return cv::Point(static_cast<int>(std::lround(c.x + r * std::cos(t))),
                     static_cast<int>(std::lround(c.y - r * std::sin(t))));
  };
  for (int i = 0; i <= n; ++i) pts.push_back(at(r1, t0 + (t1 - t0) * i / n));
  for (int i = n; i >= 0; --i) pts.push_back(at(r0, t0 + (t1 - t0) * i / n));
  return pts;
}

/// Text on a white box with a grey border, `at` its lower-left corner.
void boxedText(cv::Mat& img, const std::string& text, cv::Point at, double scale) {
  int base = 0;
  const cv::Size s = cv::getTextSize(text, kFont, scale, 1, &base);
  const cv::Rect box(at.x - 3, at.y - s.height - 3, s.width + 6, s.height + base + 5);
  cv::rectangle(img, box, kWhite, cv::FILLED);
  cv::rectangle(img, box, kGrey, 1);
  cv::putText(img, text, at, kFont, scale, kBlack, 1, cv::LINE_AA);
}

const cv::Scalar kMissed(255, 222, 200);  // a push no foothold captures: pale blue

}  // namespace

Image polarView(const Atlas& a, const ReportOptions& opt) {
  cv::Mat img(opt.height, opt.width, CV_8UC3, kWhite);
  const std::size_t nd = a.directions.size(), ns = a.speeds.size();
  // Each push is a sector: its direction's angle to halfway to the neighbouring directions
  // (at most 20 deg to a side), its speed's band from halfway to the neighbouring speeds.
  std::vector<double> angle(nd);
  for (std::size_t i = 0; i < nd; ++i)
    angle[i] = std::atan2(a.directions[i].plane.dy(), a.directions[i].plane.dx());
  std::vector<std::size_t> by_angle(nd);
  for (std::size_t i = 0; i < nd; ++i) by_angle[i] = i;
  std::sort(by_angle.begin(), by_angle.end(),
            [&](std::size_t p, std::size_t q) { return angle[p] < angle[q]; });
  const double kCap = 20.0 * kPi / 180.0;
  std::vector<double> t_lo(nd, -kCap), t_hi(nd, kCap);
  for (std::size_t k = 0; k < nd && nd > 1; ++k) {
    const std::size_t i = by_angle[k], next = by_angle[(k + 1) % nd];
    const double gap = k + 1 < nd ? angle[next] - angle[i] : angle[next] + 2.0 * kPi - angle[i];
    t_hi[i] = std::min(kCap, 0.5 * gap);
    t_lo[next] = -std::min(kCap, 0.5 * gap);
  }
  std::vector<std::size_t> by_speed(ns);
  for (std::size_t j = 0; j < ns; ++j) by_speed[j] = j;
  std::sort(by_speed.begin(), by_speed.end(),
            [&](std::size_t p, std::size_t q) { return a.speeds[p] < a.speeds[q]; });
  std::vector<double> v_lo(ns), v_hi(ns);
  for (std::size_t k = 0; k < ns; ++k) {
    const std::size_t j = by_speed[k];
    const double v = a.speeds[j];
    const double below = k > 0 ? 0.5 * (v - a.speeds[by_speed[k - 1]]) : -1.0;
    const double above = k + 1 < ns ? 0.5 * (a.speeds[by_speed[k + 1]] - v) : -1.0;
    const double half =
        below > 0 ? (above > 0 ? std::min(below, above) : below) : (above > 0 ? above : 0.25 * v);
    v_lo[j] = std::max(0.0, k > 0 ? v - below : v - half);
    v_hi[j] = k + 1 < ns ? v + above : v + half;
  }
  const double reach = *std::max_element(v_hi.begin(), v_hi.end());
  // The plot: a square on the left, as high as the canvas allows; the legend and the speeds
  // chart to its right.
  const int top = 74, side = std::max(40, std::min(opt.height - top - 30, opt.width - 460));
  const cv::Rect plot(70, top, side, side);
  const Frame f = fit(-1.08 * reach, 1.08 * reach, -1.08 * reach, 1.08 * reach, plot);
  const cv::Point2d c(f.u0, f.v0);
  std::size_t captured = 0;
  // With capture.max_steps > 1 each push is coloured by the least steps that stop it.
  const bool by_steps = a.capture_options.max_steps > 1;
  const cv::Scalar kTwo(0, 140, 255), kThree(40, 210, 250);  // orange, gold (BGR)
  for (std::size_t i = 0; i < nd; ++i)
    for (std::size_t j = 0; j < ns; ++j) {
      const bool ok = a.push(i, j).feasible > 0;
      captured += ok ? 1 : 0;
      const int steps = a.push(i, j).min_steps;
      const cv::Scalar fill = !by_steps    ? (ok ? kRed : kMissed)
                              : steps == 1 ? kRed
                              : steps == 2 ? kTwo
                              : steps == 3 ? kThree
                                           : kMissed;
      // One pixel of white between neighbouring sectors.
      const double r0 = v_lo[j] * f.k + 1.0, r1 = v_hi[j] * f.k - 1.0;
      if (r1 <= r0) continue;
      const double inset = std::min(1.0 / r1, 0.25 * (t_hi[i] - t_lo[i]));
      const std::vector<cv::Point> poly =
          sector(c, r0, r1, angle[i] + t_lo[i] + inset, angle[i] + t_hi[i] - inset);
      cv::fillPoly(img, std::vector<std::vector<cv::Point>>{poly}, fill, cv::LINE_AA);
    }
  // The axes through the CoM, and the directions named at the rim.
  const int rim = static_cast<int>(std::lround(1.08 * reach * f.k));
  const cv::Point o(static_cast<int>(std::lround(c.x)), static_cast<int>(std::lround(c.y)));
  cv::circle(img, o, static_cast<int>(std::lround(reach * f.k)), kGrey, 1, cv::LINE_AA);
  for (const auto& [dx, dy, name] : {std::make_tuple(1, 0, "+x"), std::make_tuple(0, 1, "+y"),
                                     std::make_tuple(-1, 0, "-x"), std::make_tuple(0, -1, "-y")}) {
    const cv::Point end = o + cv::Point(dx * rim, -dy * rim);
    cv::line(img, o + cv::Point(dx * (rim - 8), -dy * (rim - 8)), end, kBlack, 1, cv::LINE_AA);
    int base = 0;
    const cv::Size s = cv::getTextSize(name, kFont, 0.5, 1, &base);
    const cv::Point at = end + cv::Point(dx > 0   ? 6
                                         : dx < 0 ? -s.width - 6
                                                  : -s.width / 2,
                                         dy > 0   ? -8
                                         : dy < 0 ? s.height + 8
                                                  : s.height / 2);
    cv::putText(img, name, at, kFont, 0.5, kBlack, 1, cv::LINE_AA);
  }
  cv::circle(img, o, 5, kBlack, cv::FILLED, cv::LINE_AA);
  cv::circle(img, o, 2, kWhite, cv::FILLED, cv::LINE_AA);
  // The speeds, each at its band's middle on a white box, along the ray halfway between two
  // directions (no sector under its centre) nearest the lower left, every k-th when they
  // would crowd.
  double ray = -0.75 * kPi, best = 1e300;
  for (std::size_t i = 0; i < nd; ++i) {
    const double t = angle[i] + t_hi[i];
    const double d = std::fabs(std::remainder(t + 0.75 * kPi, 2.0 * kPi));
    if (d < best) best = d, ray = t;
  }
  double last = -1e300;
  for (std::size_t k = 0; k < ns; ++k) {
    const double v = a.speeds[by_speed[k]], r = v * f.k;
    if (r - last < 20.0) continue;
    last = r;
    const std::string text = fmt("%.2f", v);
    int base = 0;
    const cv::Size s = cv::getTextSize(text, kFont, 0.4, 1, &base);
    const cv::Point mid(static_cast<int>(std::lround(c.x + r * std::cos(ray))),
                        static_cast<int>(std::lround(c.y - r * std::sin(ray))));
    boxedText(img, text, mid + cv::Point(-s.width / 2, s.height / 2), 0.4);
  }
  // The legend.
  const int lx = plot.x + plot.width + 40;
  int ly = plot.y + 14;
  auto swatch = [&](const cv::Scalar& colour, const std::string& text) {
    cv::rectangle(img, {lx, ly - 12}, {lx + 26, ly + 4}, colour, cv::FILLED);
    cv::putText(img, text, {lx + 36, ly}, kFont, 0.5, kBlack, 1, cv::LINE_AA);
    ly += 26;
  };
  if (by_steps) {
    swatch(kRed, "stopped in one step: a feasible foothold exists");
    swatch(kTwo, "stopped in two steps");
    if (a.capture_options.max_steps > 2) swatch(kThree, "stopped in three steps");
    swatch(kMissed, "not stopped within " + std::to_string(a.capture_options.max_steps) + " steps");
  } else {
    swatch(kRed, "captured: a feasible foothold exists");
    swatch(kMissed, "not captured: no feasible foothold");
  }
  for (const char* line : {"radius: push speed [m/s], a band per speed",
                           "angle: push direction, counter-clockwise from +x",
                           "(each sector: one push of the atlas)"}) {
    cv::putText(img, line, {lx, ly}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
    ly += 22;
  }
  // The speeds chart: at each speed, how many directions are captured.
  ly += 16;
  cv::putText(img, "directions captured at each speed", {lx, ly}, kFont, 0.5, kBlack, 1,
              cv::LINE_AA);
  ly += 10;
  const int bar_x = lx + 56, bar_w = std::max(20, opt.width - bar_x - 70);
  const int rows_h = std::max(0, plot.y + plot.height - ly);
  const double row = ns > 0 ? std::min(22.0, static_cast<double>(rows_h) / ns) : 0.0;
  double label_at = -1e300;
  for (std::size_t k = ns; k-- > 0;) {  // the fastest on top, as in the plot's upper half
    const std::size_t j = by_speed[k];
    std::size_t n = 0;
    for (std::size_t i = 0; i < nd; ++i) n += a.push(i, j).feasible > 0 ? 1 : 0;
    const double y0 = ly + (ns - 1 - k) * row;
    const int h = std::max(1, static_cast<int>(std::floor(row * 0.7)));
    const int y = static_cast<int>(std::lround(y0 + 0.15 * row));
    cv::rectangle(img, cv::Rect(bar_x, y, bar_w, h), kMissed, cv::FILLED);
    const int w = static_cast<int>(std::lround(bar_w * static_cast<double>(n) / nd));
    if (w > 0) cv::rectangle(img, cv::Rect(bar_x, y, w, h), kRed, cv::FILLED);
    if (y0 - label_at >= 14.0) {
      label_at = y0;
      const int ty = y + std::max(h / 2 + 5, 5);
      cv::putText(img, fmt("%.2f", a.speeds[j]), {lx, ty}, kFont, 0.4, kBlack, 1, cv::LINE_AA);
      cv::putText(img, std::to_string(n) + "/" + std::to_string(nd), {bar_x + bar_w + 6, ty}, kFont,
                  0.4, kBlack, 1, cv::LINE_AA);
    }
  }
  const perception::Vec3& com = a.directions.front().plane.com();
  const std::string title = "pushes captured, by direction and speed: " + std::to_string(captured) +
                            " of " + std::to_string(nd * ns);
  cv::putText(img, title, {plot.x, 26}, kFont, 0.6, kBlack, 1, cv::LINE_AA);
  const double v0 = a.speeds[by_speed.front()], v1 = a.speeds[by_speed.back()];
  cv::putText(img,
              std::to_string(nd) + " directions x " + std::to_string(ns) + " speeds (" +
                  fmt("%.2f", v0) + " to " + fmt("%.2f m/s)", v1) + " | CoM (" +
                  fmt("%.2f", com.x) + ", " + fmt("%.2f", com.y) + ", " + fmt("%.2f", com.z) +
                  ") m | vz " + fmt("%.2f m/s", a.vz) +
                  (a.capture_options.swing.enabled ? " | with a swing" : ""),
              {plot.x, 48}, kFont, 0.45, kGrey, 1, cv::LINE_AA);
  Image out;
  out.width = opt.width, out.height = opt.height, out.px_per_m = f.k, out.u0 = f.u0, out.v0 = f.v0;
  out.title = title;
  out.png = encode(img);
  return out;
}

}  // namespace opencv
}  // namespace footholds::pipeline

extern "C" const footholds::pipeline::detail::ReportBackend* footholds_report_backend() {
  using namespace footholds::pipeline;
  static const detail::ReportBackend backend{detail::kReportAbi, opencv::imageThreads,
                                             opencv::sideView,   opencv::topView,
                                             opencv::atlasView,  opencv::polarView};
  return &backend;
}
