// Internal: the plotting helpers of the images (report.cpp, and verify's filmstrip): a metric
// frame from plane coordinates to pixels, axes with ticks in metres, PNG encoding. OpenCV.
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace footholds::pipeline::plot {

/// printf of one number.
std::string fmt(const char* f, double v);

/// A tick step (1, 2 or 5 times a power of ten) giving at least `min_px` between ticks, at
/// any scale.
double tickStep(double px_per_m, double min_px);

/// A metric projection: pixel (u0 + k a, v0 - k b) of plane point (a, b).
struct Frame {
  double k = 1.0, u0 = 0.0, v0 = 0.0;
  /// The pixel of (a, b); far outside the image it is clamped (OpenCV clips what it draws).
  /// Inline: a top view places every point of a cloud with it.
  [[nodiscard]] cv::Point px(double a, double b) const {
    return {pixel(u0 + k * a), pixel(v0 - k * b)};
  }

 private:
  /// std::lround of v clamped to [-1e6, 1e6] (NaN: -1e6), without a call: the truncation is
  /// exact there, and so is the fraction left.
  static int pixel(double v) {
    const double c = std::isnan(v) ? -1e6 : std::clamp(v, -1e6, 1e6);
    const auto t = static_cast<int>(c);  // towards zero
    const double frac = c - static_cast<double>(t);
    // Halves away from zero, without a branch (a cloud's points round either way at random).
    return t + static_cast<int>(frac >= 0.5) - static_cast<int>(frac <= -0.5);
  }
};

/// Fits [a0, a1] x [b0, b1] into the plot rectangle with one scale (metric), centred.
Frame fit(double a0, double a1, double b0, double b1, const cv::Rect& plot);

/// Grid lines, ticks in metres and the axis labels of a plot rectangle.
void axes(cv::Mat& img, const Frame& f, const cv::Rect& plot, const std::string& xlabel,
          const std::string& ylabel);

/// The PNG of an 8-bit BGR image.
std::vector<unsigned char> encode(const cv::Mat& img);

}  // namespace footholds::pipeline::plot
