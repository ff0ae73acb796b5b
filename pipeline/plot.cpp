#include "pipeline/plot.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "pipeline/png.h"

namespace footholds::pipeline::plot {
namespace {
/// At most this many ticks per axis, whatever the extent (the step gives about 20).
constexpr long kMaxTicks = 200;
const cv::Scalar kBlack(0, 0, 0), kLightGrey(225, 225, 225);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
}  // namespace

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// A tick step (1, 2 or 5 times a power of ten) giving at least `min_px` between ticks, at
/// any scale.
double tickStep(double px_per_m, double min_px) {
  const double want = min_px / std::max(px_per_m, 1e-300);
  const double p = std::pow(10.0, std::floor(std::log10(std::max(want, 1e-300))));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= want) return m * p;
  return 10.0 * p;
}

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
  const double first_a = std::ceil(a0 / step);
  for (long i = 0; i < kMaxTicks && (first_a + static_cast<double>(i)) * step <= a1; ++i) {
    const double a = (first_a + static_cast<double>(i)) * step;
    const int u = f.px(a, 0).x;
    cv::line(img, {u, plot.y}, {u, plot.y + plot.height}, kLightGrey, 1);
    cv::line(img, {u, plot.y + plot.height}, {u, plot.y + plot.height + 5}, kBlack, 1);
    const std::string t = fmt(tf.c_str(), std::fabs(a) < 1e-9 ? 0.0 : a);
    cv::putText(img, t, {u - 4 * static_cast<int>(t.size()), plot.y + plot.height + 20}, kFont,
                0.45, kBlack, 1, cv::LINE_AA);
  }
  const double first_b = std::ceil(b0 / step);
  for (long i = 0; i < kMaxTicks && (first_b + static_cast<double>(i)) * step <= b1; ++i) {
    const double b = (first_b + static_cast<double>(i)) * step;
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

/// The PNG of an 8-bit BGR image.
std::vector<unsigned char> encode(const cv::Mat& img) {
  FOOTHOLDS_REQUIRE(img.type() == CV_8UC3 && img.isContinuous(), "a continuous 8-bit BGR image");
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.rows));
  for (int v = 0; v < img.rows; ++v)
    rows[static_cast<std::size_t>(v)] = const_cast<png_bytep>(img.ptr(v));
  // OpenCV keeps B, G, R.
  return detail::writePng(img.cols, img.rows, 8, PNG_COLOR_TYPE_RGB, rows, PNG_TRANSFORM_BGR);
}

}  // namespace footholds::pipeline::plot
