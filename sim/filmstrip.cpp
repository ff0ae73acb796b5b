// verify.png: the recovery drawn over the push plane's terrain (sim/verify.h).
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "pipeline/plot.h"
#include "sim/verify.h"

namespace footholds::sim {
namespace {

const cv::Scalar kInk(40, 40, 40), kTerrain(90, 90, 90), kRest(60, 160, 60), kFailed(170, 170, 170),
    kTrace(200, 90, 30), kFootholdOk(40, 40, 220), kFootholdBad(200, 80, 40), kStance(0, 0, 0);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFigurePeriod = 0.05;  // [s] between the stick figures

std::string describe(const VerifyCandidate& v, const Result& r) {
  using pipeline::plot::fmt;
  std::string s =
      "candidate " + std::to_string(v.index) + " at x = " + fmt("%.2f", v.candidate.x) + " m: ";
  if (r.captured)
    s += "came to rest after " + fmt("%.2f", r.time) + " s, " + fmt("%.3f", r.distance) +
         " m from above the foothold, at " + fmt("%.3f", r.speed) + " m/s";
  else
    s += "did not come to rest (" + r.outcome + " at " + fmt("%.2f", r.time) + " s)";
  s += ", largest slip " + fmt("%.2f", r.max_slip * 1000.0) + " mm";
  return s;
}

}  // namespace

std::vector<unsigned char> filmstripPng(const VerifyInput& input,
                                        const std::vector<Replayed>& replayed, int width,
                                        int height) {
  namespace plot = pipeline::plot;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Rect area(70, 60, width - 100, height - 170);
  // The extent: every replayed motion and its foothold, the stance foot, some terrain around.
  double x0 = input.push.x, x1 = input.push.x, z0 = input.push.z, z1 = input.push.z;
  auto grow = [&](double x, double z) {
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    z0 = std::min(z0, z);
    z1 = std::max(z1, z);
  };
  if (input.swing) grow(input.stance.x, input.stance.z);
  for (const Replayed& r : replayed) {
    grow(r.candidate->candidate.x, r.candidate->candidate.z);
    for (const Frame& f : r.result.film) grow(f.com.x, f.com.z);
  }
  const double pad = 0.15 * std::max(x1 - x0, z1 - z0) + 0.05;
  x0 -= pad;
  x1 += pad;
  for (const capture::Polyline& line : input.terrain)
    for (const capture::Point2& p : line)
      if (p.x >= x0 && p.x <= x1) z0 = std::min(z0, p.z);
  z0 -= 0.05;
  z1 += 0.1;
  const plot::Frame axes_frame = plot::fit(x0, x1, z0, z1, area);
  plot::axes(img, axes_frame, area, "x along the push [m]", "z [m]");
  // What lies in the plot is drawn into its rectangle (OpenCV clips there).
  cv::Mat view = img(area);
  plot::Frame f = axes_frame;
  f.u0 -= area.x;
  f.v0 -= area.y;
  for (const capture::Polyline& line : input.terrain) {
    std::vector<cv::Point> pts;
    for (const capture::Point2& p : line) pts.push_back(f.px(p.x, p.z));
    cv::polylines(view, pts, false, kTerrain, 2, cv::LINE_AA);
  }
  // The other candidates: their CoM traces.
  for (std::size_t i = 1; i < replayed.size(); ++i) {
    std::vector<cv::Point> pts;
    for (const Frame& fr : replayed[i].result.film) pts.push_back(f.px(fr.com.x, fr.com.z));
    cv::polylines(view, pts, false, replayed[i].result.captured ? kRest : kFailed, 1, cv::LINE_AA);
    const capture::Candidate& c = replayed[i].candidate->candidate;
    cv::circle(view, f.px(c.x, c.z), 3, replayed[i].result.captured ? kRest : kFailed, cv::FILLED,
               cv::LINE_AA);
  }
  std::string title = "footholds verify (" + std::string(engineName()) + "): nothing replayed";
  if (!replayed.empty()) {
    const Replayed& first = replayed.front();
    const std::vector<Frame>& film = first.result.film;
    // Stick figures every kFigurePeriod, light to dark with time.
    const double t_end = film.empty() ? 0.0 : film.back().t;
    long last_slot = -1;
    for (std::size_t i = 0; i < film.size(); ++i) {
      const long slot = static_cast<long>(std::floor(film[i].t / kFigurePeriod + 1e-9));
      if (slot == last_slot && i + 1 != film.size()) continue;
      last_slot = slot;
      const double shade = t_end > 0.0 ? film[i].t / t_end : 1.0;
      // BGR: the stance leg during the swing teal, the step's leg grey, darker with time.
      const cv::Scalar leg =
          film[i].swing ? cv::Scalar(200 - 80 * shade, 190 - 80 * shade, 120 - 80 * shade)
                        : cv::Scalar(210 - 170 * shade, 210 - 170 * shade, 210 - 170 * shade);
      cv::line(view, f.px(film[i].foot.x, film[i].foot.z), f.px(film[i].com.x, film[i].com.z), leg,
               1, cv::LINE_AA);
      cv::circle(view, f.px(film[i].com.x, film[i].com.z), 4, leg, cv::FILLED, cv::LINE_AA);
    }
    std::vector<cv::Point> trace;
    for (const Frame& fr : film) trace.push_back(f.px(fr.com.x, fr.com.z));
    cv::polylines(view, trace, false, kTrace, 2, cv::LINE_AA);
    if (input.swing) {
      const cv::Point s = f.px(input.stance.x, input.stance.z);
      cv::rectangle(view, {s.x - 5, s.y - 5}, {s.x + 5, s.y + 5}, kStance, cv::FILLED);
    }
    const capture::Candidate& c = first.candidate->candidate;
    cv::circle(view, f.px(c.x, c.z), 7, first.result.captured ? kFootholdOk : kFootholdBad,
               cv::FILLED, cv::LINE_AA);
    if (!film.empty())
      cv::circle(view, f.px(film.back().com.x, film.back().com.z), 9, kInk, 2, cv::LINE_AA);
    title = describe(*first.candidate, first.result);
  }
  cv::putText(img, title, {20, 30}, kFont, 0.55, kInk, 1, cv::LINE_AA);
  const int y = height - 45;
  const std::string legend =
      "stick figure every 50 ms (light to dark in time; teal: the stance leg during the "
      "swing)   blue line: CoM   square: stance foot   dot: foothold (red: at rest, blue: not)";
  cv::putText(img, legend, {20, y}, kFont, 0.42, kInk, 1, cv::LINE_AA);
  if (replayed.size() > 1)
    cv::putText(img,
                "thin lines: the other " + std::to_string(replayed.size() - 1) +
                    " replayed candidates' CoM (green: came to rest, grey: did not)",
                {20, y + 20}, kFont, 0.42, kInk, 1, cv::LINE_AA);
  return plot::encode(img);
}

}  // namespace footholds::sim
