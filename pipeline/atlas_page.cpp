#include "pipeline/atlas_page.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "capture/feasibility.h"
#include "pipeline/atlas.h"
#include "pipeline/json_util.h"
#include "pipeline/png.h"
#include "pipeline/report.h"
#include "pipeline/view_points.h"

namespace footholds::pipeline {
namespace {

using nlohmann::json;

/// A coordinate of the page's data: to 1e-6 (a micrometre, or 1e-6 m/s), which keeps the page
/// small; the exact values are atlas.json's.
double micro(double v) { return std::fabs(v) < 1e9 ? std::round(v * 1e6) / 1e6 : v; }

std::string hexColour(const unsigned char bgr[3]) {
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", bgr[2], bgr[1], bgr[0]);
  return b;
}

std::string base64(const std::vector<unsigned char>& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = static_cast<std::uint32_t>(bytes[i]) << 16;
    if (n > 1) v |= static_cast<std::uint32_t>(bytes[i + 1]) << 8;
    if (n > 2) v |= bytes[i + 2];
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += n > 1 ? kDigits[(v >> 6) & 63] : '=';
    out += n > 2 ? kDigits[v & 63] : '=';
  }
  return out;
}

/// The world area the top view shows: the CoM and 0.5 m around it, every candidate of every
/// push and every direction's terrain (along its push line), with a margin.
struct View {
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;
};

View viewOf(const Atlas& a) {
  const perception::Vec3& com = a.directions.front().plane.com();
  View v{com.x - 0.5, com.x + 0.5, com.y - 0.5, com.y + 0.5};
  auto add = [&v](const perception::Vec3& w) {
    v.x0 = std::min(v.x0, w.x), v.x1 = std::max(v.x1, w.x);
    v.y0 = std::min(v.y0, w.y), v.y1 = std::max(v.y1, w.y);
  };
  for (const AtlasDirection& d : a.directions)
    for (const capture::Polyline& line : d.terrain)
      for (const capture::Point2& p : line) add(d.plane.toWorld(p.x, p.z));
  for (const AtlasPush& p : a.pushes) {
    const perception::PushPlane& plane = a.directions[static_cast<std::size_t>(p.direction)].plane;
    for (const capture::Candidate& c : p.candidates) add(plane.toWorld(c.x, c.z));
  }
  v.x0 -= 0.2, v.x1 += 0.2, v.y0 -= 0.2, v.y1 += 0.2;
  return v;
}

/// The mapped area under the top view: the highest point of each cell of a grid over the view
/// (at most 500 cells a side, 5 mm at the finest), grey by height as atlas.png draws it
/// (lighter higher, between the 2nd and 98th percentiles of the cells' tops), transparent
/// where nothing was seen. A grey + alpha PNG as a data URI: nothing for the page to fetch.
json heightMap(const perception::PerceptionResult& p, const View& v) {
  const double cell = std::max(0.005, std::max(v.x1 - v.x0, v.y1 - v.y0) / 500.0);
  const int w = std::max(1, static_cast<int>(std::ceil((v.x1 - v.x0) / cell)));
  const int h = std::max(1, static_cast<int>(std::ceil((v.y1 - v.y0) / cell)));
  const float kNone = -std::numeric_limits<float>::infinity();
  std::vector<float> top(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), kNone);
  forEachViewPoint(p, [&](const perception::Point3f& q) {
    const float x = q.x, y = q.y, z = q.z;
    const double u = std::floor((x - v.x0) / cell), r = std::floor((v.y1 - y) / cell);
    if (!(u >= 0.0 && r >= 0.0 && u < w && r < h)) return;
    float& t = top[static_cast<std::size_t>(r) * static_cast<std::size_t>(w) +
                   static_cast<std::size_t>(u)];
    t = std::max(t, z);
  });
  // A cell between sampled ones (points sparser than the cells) takes its neighbours' top.
  std::vector<float> filled = top;
  for (int r = 0; r < h; ++r)
    for (int u = 0; u < w; ++u) {
      float& t = filled[static_cast<std::size_t>(r) * static_cast<std::size_t>(w) +
                        static_cast<std::size_t>(u)];
      if (t != kNone) continue;
      for (int dr = -1; dr <= 1; ++dr)
        for (int du = -1; du <= 1; ++du) {
          const int rr = r + dr, uu = u + du;
          if (rr < 0 || uu < 0 || rr >= h || uu >= w) continue;
          t = std::max(t, top[static_cast<std::size_t>(rr) * static_cast<std::size_t>(w) +
                              static_cast<std::size_t>(uu)]);
        }
    }
  std::vector<float> zs;
  for (float z : filled)
    if (z != kNone) zs.push_back(z);
  if (zs.empty()) return nullptr;
  auto rank = [&zs](std::size_t k) {
    std::nth_element(zs.begin(), zs.begin() + static_cast<std::ptrdiff_t>(k), zs.end());
    return static_cast<double>(zs[k]);
  };
  const double z_lo = rank(zs.size() / 50);
  double z_hi = rank(zs.size() - 1 - zs.size() / 50);
  if (z_hi <= z_lo) z_hi = z_lo + 0.1;
  std::vector<unsigned char> pixels(2 * filled.size(), 0);
  for (std::size_t i = 0; i < filled.size(); ++i) {
    if (filled[i] == kNone) continue;
    const double t = std::clamp((filled[i] - z_lo) / (z_hi - z_lo), 0.0, 1.0);
    pixels[2 * i] = static_cast<unsigned char>(std::lround(120.0 + 110.0 * t));
    pixels[2 * i + 1] = 255;
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(h));
  for (int r = 0; r < h; ++r)
    rows[static_cast<std::size_t>(r)] = pixels.data() + 2 * static_cast<std::size_t>(r) * w;
  const std::vector<unsigned char> png =
      detail::writePng(w, h, 8, PNG_COLOR_TYPE_GRAY_ALPHA, rows, PNG_TRANSFORM_IDENTITY);
  return {{"image", "data:image/png;base64," + base64(png)},
          {"x0", v.x0},
          {"y1", v.y1},
          {"cell", cell},
          {"width", w},
          {"height", h},
          {"z_lo", z_lo},
          {"z_hi", z_hi}};
}

/// What the page tells about its input: the cloud, its format and counts, a recording's
/// message (its topic, frame id, stamp), the sensor origin.
json pageInput(const AtlasRequest& req, const Atlas& a) {
  const json in = inputJson(a.perception, req.cloud, req.bag, req.sensor_origin);
  json out = json::object();
  for (const char* k : {"cloud", "format", "points", "points_used", "bag", "sensor_origin"})
    if (in.contains(k)) out[k] = in[k];
  return out;
}

/// One push's data: its candidates in atlas.json's order, each as the array of
/// kCandidateFields.
constexpr const char* kCandidateFields[] = {"x",          "y", "z", "s",  "zp", "com_height",
                                            "violations", "a", "b", "tx", "tz"};

json pushData(const Atlas& a, std::size_t k) {
  const AtlasPush& p = a.pushes[k];
  const perception::PushPlane& plane = a.directions[static_cast<std::size_t>(p.direction)].plane;
  json cands = json::array();
  for (const capture::Candidate& c : p.candidates) {
    const perception::Vec3 w = plane.toWorld(c.x, c.z);
    cands.push_back({micro(w.x), micro(w.y), micro(w.z), micro(c.x), micro(c.z),
                     micro(c.com_height), c.violations, micro(c.a), micro(c.b),
                     micro(c.touchdown.x), micro(c.touchdown.z)});
  }
  return {{"direction", p.direction},
          {"speed", p.speed},
          {"feasible", p.feasible},
          {"candidates", std::move(cands)}};
}

/// The data but the pushes (which writeAtlasPage streams).
json pageHead(const AtlasRequest& req, const Atlas& a) {
  const perception::Vec3& com = a.directions.front().plane.com();
  json dirs = json::array();
  for (const AtlasDirection& d : a.directions) {
    json terrain = json::array();
    for (const capture::Polyline& line : d.terrain) {
      json l = json::array();
      for (const capture::Point2& q : line) l.push_back({micro(q.x), micro(q.z)});
      terrain.push_back(std::move(l));
    }
    dirs.push_back({{"direction", {d.plane.dx(), d.plane.dy()}}, {"terrain", std::move(terrain)}});
  }
  json violations = json::array();
  for (int i = 0; i < capture::kViolationCount; ++i)
    violations.push_back(capture::violationName(i));
  json fields = json::array();
  for (const char* f : kCandidateFields) fields.push_back(f);
  const View v = viewOf(a);
  return {{"schema", kAtlasPageSchema},
          {"input", pageInput(req, a)},
          {"com", {com.x, com.y, com.z}},
          {"vz", a.vz},
          {"speeds", a.speeds},
          {"swing", a.capture_options.swing.enabled},
          {"violations", std::move(violations)},
          {"candidate_fields", std::move(fields)},
          {"directions", std::move(dirs)},
          {"feasible_footholds", a.feasibleCount()},
          {"view", {v.x0, v.x1, v.y0, v.y1}},
          {"height_map", heightMap(a.perception, v)},
          {"colours",
           {{"feasible", hexColour(kFeasibleBgr)}, {"infeasible", hexColour(kInfeasibleBgr)}}}};
}

// The page around the data. Static markup only: every text the data brings is put into the
// document by the script, through textContent.
constexpr const char* kHead = R"html(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>footholds capture atlas</title>
<style>
body { font-family: sans-serif; margin: 12px; color: #111; background: #fff; }
h1 { font-size: 18px; margin: 0 0 4px; }
#subtitle { margin: 0 0 10px; color: #444; font-size: 13px; }
#controls { display: flex; gap: 28px; align-items: center; flex-wrap: wrap; }
.sliders { display: grid; grid-template-columns: 110px 300px 230px; gap: 8px 10px;
           align-items: center; font-size: 14px; }
.sliders input { width: 300px; }
#readout { grid-column: 1 / 4; font-size: 14px; font-weight: bold; }
.keys { grid-column: 1 / 4; margin: 0; font-size: 12px; color: #555; }
.legend { font-size: 13px; line-height: 22px; }
.legend svg { vertical-align: middle; margin-right: 6px; }
#views { display: flex; gap: 16px; flex-wrap: wrap; margin-top: 10px; align-items: flex-start; }
figure { margin: 0; }
figcaption { font-size: 13px; color: #333; max-width: 630px; }
svg text { font-size: 12px; font-family: sans-serif; fill: #111; }
.grid { stroke: #e1e1e1; stroke-width: 1; }
.frame { fill: none; stroke: #000; stroke-width: 1; }
.push-line { stroke: #8a8a8a; stroke-width: 1; }
.push-line.selected { stroke: #000; stroke-width: 2; }
.push-line.halo { stroke: #fff; stroke-width: 5; }
.terrain { fill: none; stroke: #000; stroke-width: 2; stroke-linejoin: round; }
.com-path { fill: none; stroke: rgb(235, 90, 90); stroke-width: 1.5; }
.velocity { stroke: rgb(0, 140, 0); stroke-width: 2; fill: rgb(0, 140, 0); }
.foothold.hover { stroke: #000; stroke-width: 2; }
.dial-ring { fill: #fafafa; stroke: #999; }
.spoke { stroke-width: 2; stroke-linecap: round; }
.spoke.captured { stroke: #ff0000; }
.spoke.missed { stroke: #b9c6ee; }
.hand { stroke: #000; stroke-width: 3; stroke-linecap: round; }
#dial { cursor: pointer; touch-action: none; }
#dial:focus { outline: 2px solid #36f; }
#tip { position: fixed; pointer-events: none; background: #fffff2; border: 1px solid #888;
       padding: 4px 6px; font-size: 12px; white-space: pre; z-index: 2; }
</style>
</head>
<body>
<main id="atlas">
<h1 id="title">footholds capture atlas</h1>
<p id="subtitle"></p>
<section id="controls">
<svg id="dial" width="190" height="190" tabindex="0" role="slider" aria-label="push direction"
     aria-valuemin="0" aria-valuemax="0" aria-valuenow="0"></svg>
<div class="sliders">
<label for="direction">push direction</label>
<input type="range" id="direction" min="0" max="0" step="1" value="0">
<span id="direction-value"></span>
<label for="speed">push speed</label>
<input type="range" id="speed" min="0" max="0" step="1" value="0">
<span id="speed-value"></span>
<output id="readout" for="direction speed"></output>
<p class="keys">Keys: arrows on the dial or a slider step it; anywhere else [ and ] turn the
direction, - and + change the speed. The address's #d=DIRECTION&amp;s=SPEED (indices) selects a
push.</p>
</div>
<div class="legend">
<div><svg width="14" height="14"><circle cx="7" cy="7" r="5" fill="#ff0000"/></svg>feasible foothold</div>
<div><svg width="14" height="14"><circle cx="7" cy="7" r="5" fill="#0000ff"/></svg>infeasible capture point</div>
<div><svg width="22" height="14"><line x1="1" y1="7" x2="21" y2="7" stroke="#000" stroke-width="2"/></svg>push line (top) / terrain (profile)</div>
<div><svg width="22" height="14"><line x1="1" y1="7" x2="21" y2="7" stroke="rgb(235,90,90)" stroke-width="2"/></svg>CoM path of a feasible foothold</div>
<div><svg width="22" height="14"><line x1="1" y1="7" x2="21" y2="7" stroke="rgb(0,140,0)" stroke-width="2"/></svg>CoM velocity (0.3 s)</div>
<div><svg width="22" height="14"><line x1="1" y1="7" x2="21" y2="7" stroke="#ff0000" stroke-width="2"/></svg>dial: a direction captured at this speed</div>
<div id="height-legend"></div>
</div>
</section>
<section id="views">
<figure>
<svg id="top" width="640" height="620" role="img" aria-label="top view"></svg>
<figcaption>Top view, world x and y (north up, as atlas.png): the mapped area in grey (lighter
higher), every push direction's line, the picked push's line in black and its footholds.</figcaption>
</figure>
<figure>
<svg id="profile" width="640" height="470" role="img" aria-label="terrain profile"></svg>
<figcaption>The push plane's side view (as report.png): s along the push and z, the terrain,
the CoM with its velocity, the CoM paths of the feasible footholds (paper eq. (15)) and the
capture points.</figcaption>
</figure>
</section>
<div id="tip" hidden></div>
</main>
<script type="application/json" id="atlas-data">)html";

constexpr const char* kScript = R"js(</script>
<script>
(() => {
  "use strict";
  const $ = (id) => document.getElementById(id);
  const D = JSON.parse($("atlas-data").textContent);
  const NS = $("top").namespaceURI;
  const ND = D.directions.length, NV = D.speeds.length;
  const F = {};
  D.candidate_fields.forEach((name, i) => { F[name] = i; });
  const RED = D.colours.feasible, BLUE = D.colours.infeasible;
  const fx = (v, n) => Number(v).toFixed(n);
  const angle = (d) => Math.atan2(d[1], d[0]) * 180 / Math.PI;
  const pushAt = (d, s) => D.pushes[d * NV + s];

  function make(parent, name, attrs) {
    const e = document.createElementNS(NS, name);
    for (const k of Object.keys(attrs || {})) e.setAttribute(k, String(attrs[k]));
    if (parent) parent.appendChild(e);
    return e;
  }
  function label(parent, x, y, s, attrs) {
    const t = make(parent, "text", Object.assign({ x: x, y: y }, attrs || {}));
    t.textContent = s;
    return t;
  }
  function clear(e) { while (e.firstChild) e.removeChild(e.firstChild); }
  function tickStep(k, minPx) {
    const want = minPx / Math.max(k, 1e-300);
    const p = Math.pow(10, Math.floor(Math.log10(want)));
    for (const m of [1, 2, 5, 10]) if (m * p >= want) return m * p;
    return 10 * p;
  }
  // [a0, a1] x [b0, b1] fitted into the rectangle r with one scale, centred:
  // u = u0 + k a, v = v0 - k b (as the PNGs' projections).
  function fit(a0, a1, b0, b1, r) {
    const k = Math.min(r.w / Math.max(a1 - a0, 1e-6), r.h / Math.max(b1 - b0, 1e-6));
    const u0 = r.x + 0.5 * (r.w - k * (a1 - a0)) - k * a0;
    const v0 = r.y + r.h - 0.5 * (r.h - k * (b1 - b0)) + k * b0;
    return { k: k, r: r, u0: u0, v0: v0, u: (a) => u0 + k * a, v: (b) => v0 - k * b };
  }
  function axes(g, f, xlabel, ylabel) {
    const r = f.r, step = tickStep(f.k, 60), prec = step < 0.1 ? 2 : step < 1 ? 1 : 0;
    const a0 = (r.x - f.u0) / f.k, a1 = (r.x + r.w - f.u0) / f.k;
    const b0 = (f.v0 - r.y - r.h) / f.k, b1 = (f.v0 - r.y) / f.k;
    for (let i = Math.ceil(a0 / step), n = 0; i * step <= a1 && n < 200; ++i, ++n) {
      const a = i * step, u = f.u(a);
      make(g, "line", { x1: u, y1: r.y, x2: u, y2: r.y + r.h, class: "grid" });
      label(g, u, r.y + r.h + 16, fx(Math.abs(a) < 1e-9 ? 0 : a, prec), { "text-anchor": "middle" });
    }
    for (let i = Math.ceil(b0 / step), n = 0; i * step <= b1 && n < 200; ++i, ++n) {
      const b = i * step, v = f.v(b);
      make(g, "line", { x1: r.x, y1: v, x2: r.x + r.w, y2: v, class: "grid" });
      label(g, r.x - 6, v + 4, fx(Math.abs(b) < 1e-9 ? 0 : b, prec), { "text-anchor": "end" });
    }
    make(g, "rect", { x: r.x, y: r.y, width: r.w, height: r.h, class: "frame" });
    label(g, r.x + r.w / 2, r.y + r.h + 36, xlabel, { "text-anchor": "middle" });
    label(g, 4, r.y - 10, ylabel, {});
  }
  function clipped(svg, id, r) {
    const clip = make(make(svg, "defs"), "clipPath", { id: id });
    make(clip, "rect", { x: r.x, y: r.y, width: r.w, height: r.h });
    return make(svg, "g", { "clip-path": "url(#" + id + ")" });
  }
  function violations(bits) {
    const out = [];
    for (let i = 0; i < D.violations.length; ++i) if (bits & (1 << i)) out.push(D.violations[i]);
    return out;
  }
  function tipText(c, d, s) {
    const dir = D.directions[d].direction, ok = c[F.violations] === 0;
    return (ok ? "feasible foothold" : "infeasible capture point (violates: " +
              violations(c[F.violations]).join(", ") + ")") +
      "\nworld x " + fx(c[F.x], 3) + ", y " + fx(c[F.y], 3) + ", z " + fx(c[F.z], 3) + " m" +
      "\npush plane s " + fx(c[F.s], 3) + " m, z " + fx(c[F.zp], 3) + " m" +
      "\nCoM height at rest " + fx(c[F.com_height], 3) + " m (CoM z " +
      fx(c[F.zp] + c[F.com_height], 3) + " m)" +
      "\npush " + fx(D.speeds[s], 2) + " m/s towards (" + fx(dir[0], 3) + ", " + fx(dir[1], 3) +
      "), " + fx(angle(dir), 1) + " deg";
  }
  function foothold(g, c, k, u, v, r, d, s) {
    const ok = c[F.violations] === 0;
    return make(g, "circle", {
      cx: u, cy: v, r: r, fill: ok ? RED : BLUE, class: "foothold " + (ok ? "feasible" : "infeasible"),
      "data-index": k, "data-x": c[F.x], "data-y": c[F.y], "data-z": c[F.z], "data-s": c[F.s],
      "data-com-height": c[F.com_height], "data-tip": tipText(c, d, s),
    });
  }

  // Header.
  const input = D.input || {};
  $("title").textContent = "footholds capture atlas: " + String(input.cloud || "");
  document.title = "footholds atlas: " + String(input.cloud || "");
  let sub = "CoM (" + D.com.map((v) => fx(v, 2)).join(", ") + ") m, vz " + fx(D.vz, 2) +
    " m/s | " + ND + " directions x " + NV + " speeds (" + fx(D.speeds[0], 2) + " to " +
    fx(D.speeds[NV - 1], 2) + " m/s) | " + D.feasible_footholds + " feasible footholds";
  if (input.bag) {
    sub += " | message " + input.bag.message;
    if (input.bag.topic !== undefined) sub += " of " + String(input.bag.topic);
    sub += ", frame " + String(input.bag.frame_id);
  }
  if (D.swing) sub += " | with a swing: each path from its touchdown";
  $("subtitle").textContent = sub;
  if (D.height_map) {
    $("height-legend").textContent = "grey: mapped, lighter higher (" +
      fx(D.height_map.z_lo, 2) + " to " + fx(D.height_map.z_hi, 2) + " m)";
  }

  // The top view: what does not change with the push.
  const top = $("top"), TR = { x: 56, y: 24, w: 570, h: 550 };
  const ft = fit(D.view[0], D.view[1], D.view[2], D.view[3], TR);
  top.setAttribute("data-px-per-m", ft.k);
  top.setAttribute("data-origin-px", ft.u0 + "," + ft.v0);
  axes(make(top, "g"), ft, "x [m]", "y [m]");
  const topPlot = clipped(top, "top-clip", TR);
  if (D.height_map) {
    const h = D.height_map;
    make(topPlot, "image", {
      href: h.image, x: ft.u(h.x0), y: ft.v(h.y1), width: h.width * h.cell * ft.k,
      height: h.height * h.cell * ft.k, preserveAspectRatio: "none", class: "height-map",
      style: "image-rendering: pixelated",
    });
  }
  function lineEnds(i) {
    let s0 = 0, s1 = 0.5;
    for (const line of D.directions[i].terrain)
      for (const q of line) s0 = Math.min(s0, q[0]), s1 = Math.max(s1, q[0]);
    const d = D.directions[i].direction;
    return [D.com[0] + s0 * d[0], D.com[1] + s0 * d[1], D.com[0] + s1 * d[0], D.com[1] + s1 * d[1]];
  }
  const pushLines = D.directions.map((dir, i) => {
    const e = lineEnds(i);
    return make(topPlot, "line", {
      x1: ft.u(e[0]), y1: ft.v(e[1]), x2: ft.u(e[2]), y2: ft.v(e[3]), class: "push-line",
      "data-direction": i,
    });
  });
  const topPush = make(topPlot, "g", { id: "top-push" });

  // The dial.
  const dial = $("dial"), DC = 95, DR = 76;
  dial.setAttribute("aria-valuemax", ND - 1);
  make(dial, "circle", { cx: DC, cy: DC, r: DR + 8, class: "dial-ring" });
  label(dial, DC + DR + 10, DC + 4, "+x", { "text-anchor": "end" });
  label(dial, DC, 12, "+y", { "text-anchor": "middle" });
  const spokes = D.directions.map((dir, i) => make(dial, "line", {
    x1: DC + 0.25 * DR * dir.direction[0], y1: DC - 0.25 * DR * dir.direction[1],
    x2: DC + DR * dir.direction[0], y2: DC - DR * dir.direction[1], class: "spoke",
    "data-direction": i,
  }));
  const hand = make(dial, "line", { x1: DC, y1: DC, x2: DC, y2: DC, class: "hand" });
  const knob = make(dial, "circle", { cx: DC, cy: DC, r: 6, fill: "#000" });
  make(dial, "circle", { cx: DC, cy: DC, r: 4, fill: "#000" });

  // The profile: one direction's push plane, its extent over all the direction's pushes.
  const prof = $("profile"), PR = { x: 56, y: 24, w: 570, h: 400 };
  function profileFrame(d) {
    let a0 = 0, a1 = 0, b0 = D.com[2], b1 = D.com[2];
    for (const line of D.directions[d].terrain)
      for (const q of line) a0 = Math.min(a0, q[0]), a1 = Math.max(a1, q[0]),
        b0 = Math.min(b0, q[1]), b1 = Math.max(b1, q[1]);
    for (let s = 0; s < NV; ++s)
      for (const c of pushAt(d, s).candidates) a0 = Math.min(a0, c[F.s]), a1 = Math.max(a1, c[F.s]);
    return fit(a0 - 0.1, a1 + 0.1, b0 - 0.1, Math.max(b1 + 0.1, D.com[2] + 0.15), PR);
  }
  function drawProfile(d, s) {
    clear(prof);
    const f = profileFrame(d), p = pushAt(d, s), v = D.speeds[s];
    prof.setAttribute("data-px-per-m", f.k);
    prof.setAttribute("data-origin-px", f.u0 + "," + f.v0);
    axes(make(prof, "g"), f, "s along the push [m]", "z [m]");
    const g = clipped(prof, "profile-clip", PR);
    for (const line of D.directions[d].terrain)
      make(g, "polyline", { points: line.map((q) => f.u(q[0]) + "," + f.v(q[1])).join(" "), class: "terrain" });
    // The CoM paths (paper eq. (15): z = (a u + b) u + z_t, u = x - x_t from the touchdown, or
    // the push) of at most 12 feasible footholds, evenly spread.
    const feasible = p.candidates.filter((c) => c[F.violations] === 0);
    const shown = Math.min(12, feasible.length);
    for (let i = 0; i < shown; ++i) {
      const c = feasible[shown > 1 ? Math.round(i * (feasible.length - 1) / (shown - 1)) : 0];
      const pts = [];
      for (let j = 0; j <= 40; ++j) {
        const x = c[F.tx] + (c[F.s] - c[F.tx]) * j / 40, u = x - c[F.tx];
        pts.push(f.u(x) + "," + f.v((c[F.a] * u + c[F.b]) * u + c[F.tz]));
      }
      make(g, "polyline", { points: pts.join(" "), class: "com-path" });
    }
    const cu = f.u(0), cv = f.v(D.com[2]);
    const tu = f.u(0.3 * v), tv = f.v(D.com[2] + 0.3 * D.vz);
    const len = Math.hypot(tu - cu, tv - cv);
    make(g, "line", { x1: cu, y1: cv, x2: tu, y2: tv, class: "velocity" });
    if (len > 1) {
      const ux = (tu - cu) / len, uy = (tv - cv) / len, hl = Math.min(10, 0.4 * len);
      make(g, "polygon", {
        class: "velocity", points: [tu + "," + tv,
          (tu - hl * ux - 0.5 * hl * uy) + "," + (tv - hl * uy + 0.5 * hl * ux),
          (tu - hl * ux + 0.5 * hl * uy) + "," + (tv - hl * uy - 0.5 * hl * ux)].join(" "),
      });
    }
    make(g, "circle", { cx: cu, cy: cv, r: 8, fill: "#000", class: "com" });
    make(g, "circle", { cx: cu, cy: cv, r: 4, fill: "#fff" });
    // Infeasible first, then the feasible on top (as the PNGs draw them).
    for (const pass of [false, true])
      p.candidates.forEach((c, k) => {
        if ((c[F.violations] === 0) === pass) foothold(g, c, k, f.u(c[F.s]), f.v(c[F.zp]), 4, d, s);
      });
  }

  function drawTop(d, s) {
    clear(topPush);
    pushLines.forEach((e, i) => e.setAttribute("class", i === d ? "push-line selected" : "push-line"));
    const e = lineEnds(d);
    make(topPush, "line", { x1: ft.u(e[0]), y1: ft.v(e[1]), x2: ft.u(e[2]), y2: ft.v(e[3]), class: "push-line halo" });
    make(topPush, "line", { x1: ft.u(e[0]), y1: ft.v(e[1]), x2: ft.u(e[2]), y2: ft.v(e[3]), class: "push-line selected" });
    const dir = D.directions[d].direction, v = D.speeds[s];
    const cu = ft.u(D.com[0]), cv = ft.v(D.com[1]);
    const tu = ft.u(D.com[0] + 0.3 * v * dir[0]), tv = ft.v(D.com[1] + 0.3 * v * dir[1]);
    make(topPush, "line", { x1: cu, y1: cv, x2: tu, y2: tv, class: "velocity" });
    make(topPush, "circle", { cx: cu, cy: cv, r: 8, fill: "#000", class: "com" });
    make(topPush, "circle", { cx: cu, cy: cv, r: 4, fill: "#fff" });
    const g = make(topPush, "g", { id: "top-footholds" });
    const p = pushAt(d, s);
    for (const pass of [false, true])
      p.candidates.forEach((c, k) => {
        if ((c[F.violations] === 0) === pass) foothold(g, c, k, ft.u(c[F.x]), ft.v(c[F.y]), 3.5, d, s);
      });
  }

  function drawDial(d, s) {
    spokes.forEach((e, i) => e.setAttribute("class", "spoke " + (pushAt(i, s).feasible > 0 ? "captured" : "missed")));
    const dir = D.directions[d].direction;
    hand.setAttribute("x2", DC + DR * dir[0]);
    hand.setAttribute("y2", DC - DR * dir[1]);
    knob.setAttribute("cx", DC + DR * dir[0]);
    knob.setAttribute("cy", DC - DR * dir[1]);
    dial.setAttribute("aria-valuenow", d);
    dial.setAttribute("aria-valuetext", "direction " + d + ", " + fx(angle(dir), 1) + " degrees");
  }

  const dirIn = $("direction"), speedIn = $("speed"), main = $("atlas");
  dirIn.max = String(ND - 1);
  speedIn.max = String(NV - 1);
  const state = { d: -1, s: -1 };
  function select(d, s, fromAddress) {
    if (!Number.isInteger(d) || !Number.isInteger(s) || d < 0 || d >= ND || s < 0 || s >= NV) return;
    const same = d === state.d && s === state.s;
    state.d = d, state.s = s;
    dirIn.value = String(d);
    speedIn.value = String(s);
    if (!same) {
      const dir = D.directions[d].direction, p = pushAt(d, s);
      $("direction-value").textContent = d + ": (" + fx(dir[0], 3) + ", " + fx(dir[1], 3) + "), " + fx(angle(dir), 1) + " deg";
      $("speed-value").textContent = fx(D.speeds[s], 2) + " m/s";
      $("readout").textContent = "push " + fx(D.speeds[s], 2) + " m/s towards " + fx(angle(dir), 1) +
        " deg: " + p.feasible + " feasible footholds, " + (p.candidates.length - p.feasible) +
        " infeasible capture points";
      main.setAttribute("data-direction", d);
      main.setAttribute("data-speed", s);
      drawDial(d, s);
      drawTop(d, s);
      drawProfile(d, s);
    }
    if (!fromAddress) {
      try { history.replaceState(null, "", "#d=" + d + "&s=" + s); } catch (e) { /* a file URL may refuse */ }
    }
  }
  function fromAddress() {
    const q = new URLSearchParams(location.hash.replace(/^#/, ""));
    const d = q.has("d") ? Number(q.get("d")) : state.d, s = q.has("s") ? Number(q.get("s")) : state.s;
    select(d, s, true);
  }

  dirIn.addEventListener("input", () => select(Number(dirIn.value), state.s, false));
  speedIn.addEventListener("input", () => select(state.d, Number(speedIn.value), false));
  function step(dd, ds) { select(((state.d + dd) % ND + ND) % ND, Math.min(NV - 1, Math.max(0, state.s + ds)), false); }
  dial.addEventListener("keydown", (ev) => {
    const k = { ArrowRight: 1, ArrowUp: 1, ArrowLeft: -1, ArrowDown: -1 }[ev.key];
    if (k !== undefined) { step(k, 0); ev.preventDefault(); }
    else if (ev.key === "PageUp" || ev.key === "PageDown") { step(0, ev.key === "PageUp" ? 1 : -1); ev.preventDefault(); }
  });
  function pick(ev) {
    const r = dial.getBoundingClientRect();
    const x = ev.clientX - r.left - DC, y = DC - (ev.clientY - r.top);
    if (Math.hypot(x, y) < 4) return;
    const t = Math.atan2(y, x);
    let best = state.d, bestGap = Infinity;
    D.directions.forEach((dir, i) => {
      const gap = Math.abs(Math.atan2(Math.sin(t - Math.atan2(dir.direction[1], dir.direction[0])),
                                      Math.cos(t - Math.atan2(dir.direction[1], dir.direction[0]))));
      if (gap < bestGap) bestGap = gap, best = i;
    });
    select(best, state.s, false);
  }
  dial.addEventListener("pointerdown", (ev) => { dial.setPointerCapture(ev.pointerId); dial.focus(); pick(ev); });
  dial.addEventListener("pointermove", (ev) => { if (ev.buttons) pick(ev); });
  document.addEventListener("keydown", (ev) => {
    if (ev.target instanceof HTMLInputElement || ev.target === dial || ev.altKey || ev.ctrlKey || ev.metaKey) return;
    const m = { "[": [-1, 0], "]": [1, 0], "-": [0, -1], "+": [0, 1], "=": [0, 1] }[ev.key];
    if (m) { step(m[0], m[1]); ev.preventDefault(); }
  });
  window.addEventListener("hashchange", fromAddress);

  // The numbers on hover, and the same foothold ringed in the other view.
  const tip = $("tip");
  let ringed = [];
  function unring() { ringed.forEach((e) => e.classList.remove("hover")); ringed = []; }
  function hover(ev) {
    const c = ev.target instanceof Element ? ev.target.closest(".foothold") : null;
    unring();
    if (!c) { tip.hidden = true; return; }
    tip.textContent = c.getAttribute("data-tip");
    tip.hidden = false;
    tip.style.left = Math.min(ev.clientX + 14, window.innerWidth - tip.offsetWidth - 4) + "px";
    tip.style.top = Math.min(ev.clientY + 14, window.innerHeight - tip.offsetHeight - 4) + "px";
    const k = c.getAttribute("data-index");
    for (const svg of [top, prof]) {
      const twin = svg.querySelector('.foothold[data-index="' + k + '"]');
      if (twin) twin.classList.add("hover"), ringed.push(twin);
    }
  }
  for (const svg of [top, prof]) {
    svg.addEventListener("mousemove", hover);
    svg.addEventListener("mouseleave", () => { unring(); tip.hidden = true; });
  }

  state.d = -1;
  select(0, Math.floor(NV / 2), true);
  fromAddress();
})();
</script>
</body>
</html>
)js";

}  // namespace

std::string scriptSafeJson(const std::string& text) {
  std::string out;
  out.reserve(text.size() + text.size() / 16);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else if (c == '\xE2' && i + 2 < text.size() && text[i + 1] == '\x80' &&
               (text[i + 2] == '\xA8' || text[i + 2] == '\xA9')) {
      out += text[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";  // line and paragraph separators
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

void writeAtlasPage(std::ostream& out, const AtlasRequest& req, const Atlas& a) {
  out << kHead;
  // The head's object, then the pushes appended as its last member, one at a time.
  std::string head = scriptSafeJson(dumpJson(pageHead(req, a)));
  head.pop_back();  // its closing brace
  out << head << ",\"pushes\":[";
  for (std::size_t k = 0; k < a.pushes.size(); ++k)
    out << (k ? "," : "") << scriptSafeJson(dumpJson(pushData(a, k)));
  out << "]}" << kScript;
}

std::string atlasPage(const AtlasRequest& req, const Atlas& a) {
  std::ostringstream out;
  writeAtlasPage(out, req, a);
  return out.str();
}

}  // namespace footholds::pipeline
