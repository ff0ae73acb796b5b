#include "pipeline/report.h"

#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "common/error.h"

namespace footholds::pipeline {
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(120, 120, 120), kLightGrey(225, 225, 225),
    kWhite(255, 255, 255), kRed(kFeasibleBgr[0], kFeasibleBgr[1], kFeasibleBgr[2]),
    kBlue(kInfeasibleBgr[0], kInfeasibleBgr[1], kInfeasibleBgr[2]), kPath(90, 90, 235),
    kBand(150, 220, 150), kArrow(0, 140, 0);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// A tick step (1, 2 or 5 times a power of ten) giving at least `min_px` between ticks.
double tickStep(double px_per_m, double min_px) {
  for (double p = 1e-3; p < 1e4; p *= 10.0)
    for (double m : {1.0, 2.0, 5.0})
      if (m * p * px_per_m >= min_px) return m * p;
  return 1e4;
}

struct Frame {
  double k = 1.0, u0 = 0.0, v0 = 0.0;
  [[nodiscard]] cv::Point px(double a, double b) const {
    return {static_cast<int>(std::lround(u0 + k * a)), static_cast<int>(std::lround(v0 - k * b))};
  }
};

/// Fits [a0, a1] x [b0, b1] into the plot rectangle with one scale (metric), centred.
Frame fit(double a0, double a1, double b0, double b1, const cv::Rect& plot) {
  Frame f;
  f.k = std::min(plot.width / std::max(a1 - a0, 1e-6), plot.height / std::max(b1 - b0, 1e-6));
  f.u0 = plot.x + 0.5 * (plot.width - f.k * (a1 - a0)) - f.k * a0;
  f.v0 = plot.y + plot.height - 0.5 * (plot.height - f.k * (b1 - b0)) + f.k * b0;
  return f;
}

void axes(cv::Mat& img, const Frame& f, const cv::Rect& plot, const std::string& xlabel,
          const std::string& ylabel) {
  const double step = tickStep(f.k, 60.0);
  const int prec = step < 0.1 ? 2 : (step < 1.0 ? 1 : 0);
  const std::string tf = "%." + std::to_string(prec) + "f";
  const double a0 = (plot.x - f.u0) / f.k, a1 = (plot.x + plot.width - f.u0) / f.k;
  const double b0 = (f.v0 - plot.y - plot.height) / f.k, b1 = (f.v0 - plot.y) / f.k;
  for (double a = std::ceil(a0 / step) * step; a <= a1; a += step) {
    const int u = f.px(a, 0).x;
    cv::line(img, {u, plot.y}, {u, plot.y + plot.height}, kLightGrey, 1);
    cv::line(img, {u, plot.y + plot.height}, {u, plot.y + plot.height + 5}, kBlack, 1);
    const std::string t = fmt(tf.c_str(), std::fabs(a) < 1e-9 ? 0.0 : a);
    cv::putText(img, t, {u - 4 * static_cast<int>(t.size()), plot.y + plot.height + 20}, kFont,
                0.45, kBlack, 1, cv::LINE_AA);
  }
  for (double b = std::ceil(b0 / step) * step; b <= b1; b += step) {
    const int v = f.px(0, b).y;
    cv::line(img, {plot.x, v}, {plot.x + plot.width, v}, kLightGrey, 1);
    cv::line(img, {plot.x - 5, v}, {plot.x, v}, kBlack, 1);
    const std::string t = fmt(tf.c_str(), std::fabs(b) < 1e-9 ? 0.0 : b);
    cv::putText(img, t, {plot.x - 10 - 8 * static_cast<int>(t.size()), v + 4}, kFont, 0.45, kBlack,
                1, cv::LINE_AA);
  }
  cv::rectangle(img, plot, kBlack, 1);
  cv::putText(
      img, xlabel,
      {plot.x + plot.width / 2 - 4 * static_cast<int>(xlabel.size()), plot.y + plot.height + 42},
      kFont, 0.5, kBlack, 1, cv::LINE_AA);
  cv::putText(img, ylabel, {8, plot.y - 10}, kFont, 0.5, kBlack, 1, cv::LINE_AA);
}

/// libpng's write callback: appends to the vector (no C++ exception may cross libpng).
void appendPng(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<unsigned char>*>(png_get_io_ptr(png));
  try {
    out->insert(out->end(), data, data + n);
  } catch (...) {
    png_error(png, "out of memory");
  }
}

/// The PNG of an 8-bit BGR image, encoded by libpng (OpenCV's imgcodecs would load some 140
/// shared libraries, ~0.2 s, for this one call: docs/ARCHITECTURE.md, "Start-up"). Fast
/// settings: these plots are mostly flat colour, which run-length coding handles well.
std::vector<unsigned char> encode(const cv::Mat& img) {
  FOOTHOLDS_REQUIRE(img.type() == CV_8UC3 && img.isContinuous(), "a continuous 8-bit BGR image");
  std::vector<unsigned char> out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.rows));
  for (int v = 0; v < img.rows; ++v)
    rows[static_cast<std::size_t>(v)] = const_cast<png_bytep>(img.ptr(v));
  bool ok = png && info;
  if (ok && setjmp(png_jmpbuf(png)) == 0) {  // libpng reports errors by longjmp here
    png_set_write_fn(png, &out, appendPng, nullptr);
    png_set_IHDR(png, info, static_cast<png_uint_32>(img.cols), static_cast<png_uint_32>(img.rows),
                 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_RLE);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_rows(png, info, rows.data());
    png_write_png(png, info, PNG_TRANSFORM_BGR, nullptr);  // OpenCV keeps B, G, R
  } else {
    ok = false;
  }
  png_destroy_write_struct(png ? &png : nullptr, info ? &info : nullptr);
  if (!ok || out.empty()) throw Error(ErrorKind::kInternal, "internal error: PNG encoding failed");
  return out;
}

/// A legend entry: a filled dot, a line, or a band swatch, in a colour.
struct Entry {
  enum Kind { kDot, kLine, kSwatch } kind;
  cv::Scalar colour;
  std::string label;
};

void legend(cv::Mat& img, const cv::Rect& plot, const std::vector<Entry>& items) {
  const int w = 250, h = 22 * static_cast<int>(items.size()) + 10;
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
    cv::putText(img, e.label, {p.x + 22, p.y + 5}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  }
}

}  // namespace

void setImageThreads(int threads) { cv::setNumThreads(threads > 0 ? threads : -1); }

Image renderSideView(const RunResult& r, const ReportOptions& opt) {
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
  // CoM paths of the feasible footholds (at most 12, evenly spread).
  std::vector<const capture::Candidate*> feasible;
  for (const capture::Candidate& c : cands)
    if (c.feasible()) feasible.push_back(&c);
  const std::size_t paths = std::min<std::size_t>(12, feasible.size());
  for (std::size_t i = 0; i < paths; ++i) {
    const capture::Candidate& c =
        *feasible[paths == 1 ? 0 : i * (feasible.size() - 1) / (paths - 1)];
    std::vector<cv::Point> pts;
    for (int j = 0; j <= 60; ++j) {
      const double x = s.x + (c.x - s.x) * j / 60.0, u = x - s.x;
      pts.push_back(f.px(x, (c.a * u + c.b) * u + s.z));
    }
    cv::polylines(img, pts, false, kPath, 1, cv::LINE_AA);
  }
  for (const capture::Polyline& line : r.problem.terrain) {
    std::vector<cv::Point> pts;
    for (const capture::Point2& p : line) pts.push_back(f.px(p.x, p.z));
    cv::polylines(img, pts, false, kBlack, 2, cv::LINE_AA);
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
  legend(img, plot, items);
  // The footholds last, so that nothing hides them: infeasible, then feasible on top.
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

Image renderTopView(const RunResult& r, const ReportOptions& opt) {
  cv::Mat img(opt.height, opt.width, CV_8UC3, kWhite);
  std::vector<perception::Point3f> pts;
  if (r.perception.input) {
    pts = r.perception.input->points();
  } else if (r.perception.map) {
    pts = r.perception.map->occupiedCenters();
  }
  pts.erase(std::remove_if(pts.begin(), pts.end(),
                           [](const perception::Point3f& p) {
                             return !std::isfinite(p.x) || !std::isfinite(p.y) ||
                                    !std::isfinite(p.z);
                           }),
            pts.end());
  const perception::PushPlane& plane = r.plane;
  const perception::FilterOptions& fo = r.perception_options.filter;
  const perception::Vec3 tip = plane.toWorld(fo.crop_radius, 0.0);
  const perception::Vec3 tail = plane.toWorld(-fo.crop_behind, 0.0);
  double x0 = std::min({tip.x, tail.x}), x1 = std::max({tip.x, tail.x});
  double y0 = std::min({tip.y, tail.y}), y1 = std::max({tip.y, tail.y});
  std::vector<float> zs;
  for (const auto& p : pts) {
    x0 = std::min<double>(x0, p.x), x1 = std::max<double>(x1, p.x);
    y0 = std::min<double>(y0, p.y), y1 = std::max<double>(y1, p.y);
    zs.push_back(p.z);
  }
  const cv::Rect plot(80, 50, opt.width - 190, opt.height - 110);
  const Frame f = fit(x0 - 0.1, x1 + 0.1, y0 - 0.1, y1 + 0.1, plot);
  // Height map: the highest point per pixel, splatted over about 2 cm.
  double z_lo = 0.0, z_hi = 1.0;
  if (!zs.empty()) {
    std::sort(zs.begin(), zs.end());
    z_lo = zs[zs.size() / 50], z_hi = zs[zs.size() - 1 - zs.size() / 50];
    if (z_hi <= z_lo) z_hi = z_lo + 0.1;
  }
  cv::Mat height(plot.height, plot.width, CV_32F,
                 cv::Scalar(-std::numeric_limits<float>::infinity()));
  const int r_px = std::max(0, static_cast<int>(std::lround(0.01 * f.k)));
  for (const auto& p : pts) {
    const cv::Point q = f.px(p.x, p.y);
    for (int du = -r_px; du <= r_px; ++du)
      for (int dv = -r_px; dv <= r_px; ++dv) {
        const int u = q.x + du - plot.x, v = q.y + dv - plot.y;
        if (u < 0 || v < 0 || u >= plot.width || v >= plot.height) continue;
        float& h = height.at<float>(v, u);
        h = std::max(h, p.z);
      }
  }
  cv::Mat grey(plot.height, plot.width, CV_8U), mask(plot.height, plot.width, CV_8U);
  for (int v = 0; v < plot.height; ++v)
    for (int u = 0; u < plot.width; ++u) {
      const float h = height.at<float>(v, u);
      mask.at<unsigned char>(v, u) = std::isfinite(h) ? 255 : 0;
      grey.at<unsigned char>(v, u) =
          static_cast<unsigned char>(std::clamp((h - z_lo) / (z_hi - z_lo), 0.0, 1.0) * 255.0);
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
  // The footholds last, so that nothing hides them: infeasible, then feasible on top.
  for (int pass = 0; pass < 2; ++pass)
    for (const capture::Candidate& c : r.capture.candidates) {
      if (c.feasible() != (pass == 1)) continue;
      const perception::Vec3 w = plane.toWorld(c.x, c.z);
      cv::circle(img, f.px(w.x, w.y), 3, c.feasible() ? kRed : kBlue, cv::FILLED, cv::LINE_8);
    }
  cv::putText(img,
              "top view, coloured by height | push direction (" + fmt("%.2f", plane.dx()) + ", " +
                  fmt("%.2f", plane.dy()) + ") | " + std::to_string(pts.size()) + " points",
              {plot.x, 30}, kFont, 0.55, kBlack, 1, cv::LINE_AA);
  Image out;
  out.width = opt.width, out.height = opt.height, out.px_per_m = f.k, out.u0 = f.u0, out.v0 = f.v0;
  out.png = encode(img);
  return out;
}

}  // namespace footholds::pipeline
