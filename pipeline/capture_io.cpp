#include "pipeline/capture_io.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>

#include "capture/steps.h"
#include "common/error.h"
#include "pipeline/capture_json.h"
#include "pipeline/files.h"
#include "pipeline/json_util.h"

namespace footholds::pipeline {
namespace {

using capture::Range;
using nlohmann::json;

/// Reads typed values out of a JSON document, naming the key path in every error.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void malformed(const std::string& key, const std::string& what) const {
    throw Error(ErrorKind::kInput, source_ + ": " + key + " " + what);
  }
  [[noreturn]] void invalid(const std::string& key, const std::string& what) const {
    throw Error(ErrorKind::kUsage, source_ + ": " + key + " " + what);
  }

  void onlyKeys(const json& obj, const std::string& where,
                std::initializer_list<const char*> allowed) const {
    for (const auto& item : obj.items()) {
      bool ok = false;
      for (const char* k : allowed) ok = ok || item.key() == k;
      if (!ok) invalid(where + item.key(), "is not a known key");
    }
  }

  const json& object(const json& parent, const char* key, const std::string& where) const {
    const json& v = parent.at(key);
    if (!v.is_object()) malformed(where + key, "must be an object");
    return v;
  }

  double number(const json& v, const std::string& key) const {
    if (!v.is_number()) malformed(key, "must be a number");
    return v.get<double>();
  }
  double number(const json& parent, const char* key, const std::string& where) const {
    if (!parent.contains(key)) malformed(where + key, "is missing");
    return number(parent.at(key), where + key);
  }
  std::optional<double> optionalNumber(const json& parent, const char* key,
                                       const std::string& where) const {
    if (!parent.contains(key) || parent.at(key).is_null()) return std::nullopt;
    return number(parent.at(key), where + key);
  }
  /// [lo, hi], either end null for unbounded; the whole range null or absent for unchecked.
  std::optional<Range> optionalRange(const json& parent, const char* key,
                                     const std::string& where) const {
    if (!parent.contains(key) || parent.at(key).is_null()) return std::nullopt;
    const json& v = parent.at(key);
    const std::string name = where + key;
    if (!v.is_array() || v.size() != 2) malformed(name, "must be [min, max]");
    Range r;
    r.lo = v[0].is_null() ? -capture::kInf : number(v[0], name + "[0]");
    r.hi = v[1].is_null() ? capture::kInf : number(v[1], name + "[1]");
    return r;
  }

 private:
  std::string source_;
};

json rangeJson(const Range& r) {
  return json::array({std::isfinite(r.lo) ? json(r.lo) : json(nullptr),
                      std::isfinite(r.hi) ? json(r.hi) : json(nullptr)});
}

json limitsJson(const capture::Limits& l) {
  json j = json::object();
  if (l.com_height) j["com_height"] = rangeJson(*l.com_height);
  if (l.leg_length) j["leg_length"] = rangeJson(*l.leg_length);
  if (l.leg_force_g) j["leg_force_g"] = rangeJson(*l.leg_force_g);
  if (l.friction) j["friction"] = *l.friction;
  if (l.max_slope) j["max_slope"] = *l.max_slope;
  if (l.edge_margin) j["edge_margin"] = *l.edge_margin;
  if (l.clearance) j["clearance"] = *l.clearance;
  return j;
}

json pointJson(const std::optional<capture::TerrainCapture>& c, bool shooting) {
  if (!c) return nullptr;
  json j = {
      {"x", c->point.x}, {"z", c->point.z}, {"polyline", c->polyline}, {"segment", c->segment}};
  if (shooting) j["iterations"] = c->iterations;
  return j;
}

}  // namespace

CaptureProblem parseCaptureProblem(const std::string& text, const std::string& source) {
  const json doc = parseJsonDocument(text, source);
  const Reader rd(source);
  if (!doc.is_object()) rd.malformed("the document", "must be a JSON object");
  rd.onlyKeys(doc, "",
              {"gravity", "state", "terrain", "vertex_uncertainty", "vertex_height_uncertainty",
               "resolution", "limits", "shooting", "method", "swing", "max_steps"});
  CaptureProblem p;
  capture::CaptureOptions& o = p.options;
  if (auto g = rd.optionalNumber(doc, "gravity", "")) o.gravity = *g;
  if (!doc.contains("state")) rd.malformed("state", "is missing");
  const json& st = rd.object(doc, "state", "");
  rd.onlyKeys(st, "state.", {"x", "z", "vx", "vz"});
  p.state = {rd.number(st, "x", "state."), rd.number(st, "z", "state."),
             rd.number(st, "vx", "state."), rd.number(st, "vz", "state.")};

  if (!doc.contains("terrain")) rd.malformed("terrain", "is missing");
  const json& terrain = doc.at("terrain");
  if (!terrain.is_array()) rd.malformed("terrain", "must be a list of polylines");
  for (std::size_t i = 0; i < terrain.size(); ++i) {
    const std::string name = "terrain[" + std::to_string(i) + "]";
    const json& line = terrain[i];
    if (!line.is_array()) rd.malformed(name, "must be a list of [x, z] vertices");
    capture::Polyline poly;
    poly.reserve(line.size());
    for (std::size_t j = 0; j < line.size(); ++j) {
      const std::string vname = name + "[" + std::to_string(j) + "]";
      const json& v = line[j];
      if (!v.is_array() || v.size() != 2) rd.malformed(vname, "must be [x, z]");
      poly.push_back({rd.number(v[0], vname + "[0]"), rd.number(v[1], vname + "[1]")});
    }
    p.terrain.push_back(std::move(poly));
  }

  // Per-vertex lists in the terrain's shape (their shape is checked with the terrain's).
  auto perVertex = [&](const char* key, std::vector<std::vector<double>>& out) {
    if (!doc.contains(key) || doc.at(key).is_null()) return;
    const json& vu = doc.at(key);
    if (!vu.is_array()) rd.malformed(key, "must be a list of lists (as terrain)");
    for (std::size_t i = 0; i < vu.size(); ++i) {
      const std::string name = std::string(key) + "[" + std::to_string(i) + "]";
      if (!vu[i].is_array()) rd.malformed(name, "must be a list of numbers");
      std::vector<double> line;
      for (std::size_t j = 0; j < vu[i].size(); ++j)
        line.push_back(rd.number(vu[i][j], name + "[" + std::to_string(j) + "]"));
      out.push_back(std::move(line));
    }
  };
  perVertex("vertex_uncertainty", p.vertex_uncertainty);
  perVertex("vertex_height_uncertainty", p.vertex_height_uncertainty);
  if (auto r = rd.optionalNumber(doc, "resolution", "")) o.resolution = *r;
  if (doc.contains("method") && !doc.at("method").is_null()) {
    if (!doc.at("method").is_string()) rd.malformed("method", "must be a string");
    try {
      o.method = capture::parseMethod(doc.at("method").get<std::string>());
    } catch (const Error& e) {
      throw Error(e.kind(), source + ": method: " + e.what());
    }
  }
  if (doc.contains("limits") && !doc.at("limits").is_null()) {
    const json& l = rd.object(doc, "limits", "");
    rd.onlyKeys(l, "limits.",
                {"com_height", "leg_length", "leg_force_g", "friction", "max_slope", "edge_margin",
                 "clearance"});
    o.limits.com_height = rd.optionalRange(l, "com_height", "limits.");
    o.limits.leg_length = rd.optionalRange(l, "leg_length", "limits.");
    o.limits.leg_force_g = rd.optionalRange(l, "leg_force_g", "limits.");
    o.limits.friction = rd.optionalNumber(l, "friction", "limits.");
    o.limits.max_slope = rd.optionalNumber(l, "max_slope", "limits.");
    o.limits.edge_margin = rd.optionalNumber(l, "edge_margin", "limits.");
    o.limits.clearance = rd.optionalNumber(l, "clearance", "limits.");
  }
  if (doc.contains("shooting") && !doc.at("shooting").is_null()) {
    const json& s = rd.object(doc, "shooting", "");
    rd.onlyKeys(s, "shooting.",
                {"dt", "position_tolerance", "velocity_tolerance", "horizon", "max_iterations",
                 "com_height_search"});
    capture::ShootingOptions& so = o.shooting;
    if (auto v = rd.optionalNumber(s, "dt", "shooting.")) so.dt = *v;
    if (auto v = rd.optionalNumber(s, "position_tolerance", "shooting."))
      so.position_tolerance = *v;
    if (auto v = rd.optionalNumber(s, "velocity_tolerance", "shooting."))
      so.velocity_tolerance = *v;
    if (auto v = rd.optionalNumber(s, "horizon", "shooting.")) so.horizon = *v;
    if (auto v = rd.optionalNumber(s, "max_iterations", "shooting.")) {
      if (*v != std::floor(*v) || std::fabs(*v) > 1e9)
        rd.invalid("shooting.max_iterations", "must be a whole number");
      so.max_iterations = static_cast<int>(*v);
    }
    if (auto r = rd.optionalRange(s, "com_height_search", "shooting.")) so.com_height_search = *r;
  }
  if (doc.contains("swing") && !doc.at("swing").is_null()) {
    const json& w = rd.object(doc, "swing", "");
    rd.onlyKeys(w, "swing.",
                {"stance", "start", "model", "time", "min_time", "max_speed", "height", "clearance",
                 "max_step"});
    capture::SwingOptions& so = o.swing;
    so.enabled = true;
    auto point = [&](const char* key) -> std::optional<capture::Point2> {
      if (!w.contains(key) || w.at(key).is_null()) return std::nullopt;
      const json& v = w.at(key);
      const std::string name = std::string("swing.") + key;
      if (!v.is_array() || v.size() != 2) rd.malformed(name, "must be [x, z]");
      return capture::Point2{rd.number(v[0], name + "[0]"), rd.number(v[1], name + "[1]")};
    };
    so.stance = point("stance");
    so.start = point("start");
    if (w.contains("model") && !w.at("model").is_null()) {
      if (!w.at("model").is_string()) rd.malformed("swing.model", "must be a string");
      try {
        so.model = capture::parseSwingModel(w.at("model").get<std::string>());
      } catch (const Error& e) {
        throw Error(e.kind(), source + ": swing.model: " + e.what());
      }
    }
    so.time = rd.optionalNumber(w, "time", "swing.");
    so.max_speed = rd.optionalNumber(w, "max_speed", "swing.");
    if (auto v = rd.optionalNumber(w, "min_time", "swing.")) so.min_time = *v;
    if (auto v = rd.optionalNumber(w, "height", "swing.")) so.height = *v;
    if (auto v = rd.optionalNumber(w, "clearance", "swing.")) so.clearance = *v;
    so.max_step = rd.optionalNumber(w, "max_step", "swing.");
  }
  if (auto v = rd.optionalNumber(doc, "max_steps", "")) {
    if (*v != std::floor(*v) || *v < 1 || *v > 3) rd.invalid("max_steps", "must be 1, 2 or 3");
    o.max_steps = static_cast<int>(*v);
  }
  // Value checks name the field; prefix them with the source.
  try {
    o.validate();
    capture::validateState(p.state);
    const capture::TerrainIndex check(p.terrain, p.vertex_uncertainty, p.vertex_height_uncertainty);
  } catch (const Error& e) {
    throw Error(e.kind(), source + ": " + e.what());
  }
  return p;
}

CaptureProblem loadCaptureProblem(const std::string& path) {
  return parseCaptureProblem(readFile(path), path);
}

CaptureReport solveCaptureProblem(const CaptureProblem& problem, const CaptureRequest& request) {
  const capture::TerrainIndex index(problem.terrain, problem.vertex_uncertainty,
                                    problem.vertex_height_uncertainty);
  CaptureReport r;
  // The swing's fall integrated once, for the candidates and the report.
  const auto sw = capture::resolveSwing(index, problem.state, problem.options);
  capture::enumerateCandidates(index, problem.state, problem.options, r.candidates,
                               sw ? &*sw : nullptr);
  if (problem.options.max_steps > 1)
    r.step_pairs = capture::planSteps(index, problem.state, problem.options, r.candidates);
  r.choice = capture::chooseSteps(r.candidates, index, problem.state);
  if (sw) {
    SwingReport& w = r.swing.emplace();
    w.stance = sw->stance;
    w.start = sw->start;
    w.t_max = sw->t_max;
    w.dropped = sw->fall.droppedVelocity();
    w.force_lost_at = sw->fall.forceLostAt();
    w.friction_lost_at = sw->fall.frictionLostAt();
    if (problem.options.swing.time) w.touchdown = sw->fall.at(*problem.options.swing.time);
  }
  // The straight path from where the CoM is when the foot lands (a fixed swing time), else
  // from the push; none with a swing-time law (each step has its own time).
  if (!r.swing || r.swing->touchdown)
    r.straight_path = capture::firstCapturePoint(
        index, r.swing ? *r.swing->touchdown : problem.state, 0.0, problem.options);
  if (request.curvature) {
    r.capture_point =
        capture::firstCapturePoint(index, problem.state, *request.curvature, problem.options);
  }
  if (request.target) {
    r.target = capture::targetCurvature(problem.state, *request.target, problem.options);
  }
  return r;
}

json captureCandidateJson(const capture::Candidate& c, bool shooting, const WorldMap* world,
                          bool swing, int max_steps) {
  json v = json::array();
  for (int i = 0; i < capture::kViolationCount; ++i)
    if (c.violations & (1u << i)) v.push_back(capture::violationName(i));
  json j = {{"x", c.x},       {"z", c.z}, {"polyline", c.polyline},     {"segment", c.segment},
            {"a", c.a},       {"b", c.b}, {"com_height", c.com_height}, {"feasible", c.feasible()},
            {"violations", v}};
  if (shooting) j["iterations"] = c.iterations;
  if (world) {
    const std::array<double, 3> w = (*world)(c.x, c.z);
    j["world"] = {w[0], w[1], w[2]};
  }
  if (swing) {
    j["swing_time"] = c.swing_time;
    j["touchdown"] = {
        {"x", c.touchdown.x}, {"z", c.touchdown.z}, {"vx", c.touchdown.vx}, {"vz", c.touchdown.vz}};
  }
  if (max_steps > 1) {
    j["steps"] = c.steps > 0 ? json(c.steps) : json(nullptr);
    if (c.steps > 1) {
      json next = json::array(), next_world = json::array();
      for (int k = 0; k + 1 < c.steps && k < 2; ++k) {
        const capture::Point2& p = c.next[static_cast<std::size_t>(k)];
        next.push_back({p.x, p.z});
        if (world) {
          const std::array<double, 3> w = (*world)(p.x, p.z);
          next_world.push_back({w[0], w[1], w[2]});
        }
      }
      j["next_footholds"] = std::move(next);
      if (world) j["next_footholds_world"] = std::move(next_world);
      j["second_footholds"] = {c.second_lo, c.second_hi};
    }
  }
  return j;
}

nlohmann::json captureResultObject(const CaptureProblem& problem, const CaptureRequest& request,
                                   const CaptureReport& report, const WorldMap* world,
                                   bool inline_candidates) {
  const capture::CaptureOptions& o = problem.options;
  const bool shooting = o.method == capture::Method::kShooting;
  json doc;
  doc["schema"] = "footholds.capture/1";
  doc["method"] = capture::methodName(o.method);
  doc["gravity"] = o.gravity;
  doc["state"] = {{"x", problem.state.x},
                  {"z", problem.state.z},
                  {"vx", problem.state.vx},
                  {"vz", problem.state.vz}};
  doc["resolution"] = o.resolution;
  doc["limits"] = limitsJson(o.limits);
  if (shooting) {
    const capture::ShootingOptions& s = o.shooting;
    doc["shooting"] = {{"dt", s.dt},
                       {"position_tolerance", s.position_tolerance},
                       {"velocity_tolerance", s.velocity_tolerance},
                       {"horizon", s.horizon},
                       {"max_iterations", s.max_iterations},
                       {"com_height_search", rangeJson(s.com_height_search)}};
  }
  std::size_t feasible = 0;
  for (const capture::Candidate& c : report.candidates) feasible += c.feasible() ? 1 : 0;
  const bool swing = report.swing.has_value();
  if (swing) {
    const capture::SwingOptions& so = o.swing;
    const SwingReport& w = *report.swing;
    auto finite = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
    json j = {{"model", capture::swingModelName(so.model)},
              {"stance", {w.stance.x, w.stance.z}},
              {"start", {w.start.x, w.start.z}},
              {"height", so.height},
              {"clearance", so.clearance},
              {"max_step", so.max_step ? json(*so.max_step) : json(nullptr)},
              {"stance_force_lost_at", finite(w.force_lost_at)},
              {"stance_friction_lost_at", finite(w.friction_lost_at)}};
    if (so.time) {
      j["time"] = *so.time;
    } else {
      j["min_time"] = so.min_time;
      j["max_speed"] = *so.max_speed;
    }
    j[so.model == capture::SwingModel::kLip ? "vertical_velocity_dropped"
                                            : "radial_velocity_dropped"] = w.dropped;
    if (w.touchdown)
      j["touchdown"] = {{"x", w.touchdown->x},
                        {"z", w.touchdown->z},
                        {"vx", w.touchdown->vx},
                        {"vz", w.touchdown->vz}};
    doc["swing"] = std::move(j);
  }
  if (inline_candidates) {
    json cands = json::array();
    for (const capture::Candidate& c : report.candidates)
      cands.push_back(captureCandidateJson(c, shooting, world, swing, o.max_steps));
    doc["candidates"] = std::move(cands);
  } else {
    doc["candidates"] = kStreamedArray;
  }
  doc["straight_path"] = pointJson(report.straight_path, shooting);
  if (request.curvature) {
    doc["curvature"] = *request.curvature;
    doc["capture_point"] = pointJson(report.capture_point, shooting);
  }
  if (request.target) {
    json t = {{"x", request.target->x}, {"z", request.target->z}};
    t["a"] = report.target ? json(report.target->a) : json(nullptr);
    if (shooting && report.target) t["iterations"] = report.target->iterations;
    doc["target"] = t;
  }
  // The steps a controller takes: the closest feasible candidate, and the most robust one.
  auto pick = [&](const std::optional<std::size_t>& i) {
    if (!i || *i >= report.candidates.size()) return json(nullptr);
    const capture::Candidate& c = report.candidates[*i];
    json j = {{"index", *i}, {"x", c.x}, {"z", c.z}};
    if (world) {
      const std::array<double, 3> wp = (*world)(c.x, c.z);
      j["world"] = {wp[0], wp[1], wp[2]};
    }
    return j;
  };
  doc["chosen"] = pick(report.choice.chosen);
  doc["most_robust"] = pick(report.choice.most_robust);
  if (report.choice.most_robust) doc["most_robust"]["margin"] = report.choice.margin;
  doc["summary"] = {{"candidates", report.candidates.size()}, {"feasible", feasible}};
  if (o.max_steps > 1) {
    // N-step capture (capture/steps.h): the least steps over the candidates, and how many
    // candidates need each.
    std::size_t by[4] = {0, 0, 0, 0};
    int least = 0;
    for (const capture::Candidate& c : report.candidates) {
      ++by[std::clamp(c.steps, 0, 3)];
      if (c.steps > 0 && (least == 0 || c.steps < least)) least = c.steps;
    }
    doc["max_steps"] = o.max_steps;
    doc["summary"]["min_steps"] = least > 0 ? json(least) : json(nullptr);
    doc["summary"]["steps"] = {{"1", by[1]}, {"2", by[2]}, {"3", by[3]}, {"none", by[0]}};
  }
  return doc;
}

void writeCaptureResult(std::ostream& out, const CaptureProblem& problem,
                        const CaptureRequest& request, const CaptureReport& report) {
  const bool shooting = problem.options.method == capture::Method::kShooting;
  writeStreamedJson(out, captureResultObject(problem, request, report, nullptr, false),
                    report.candidates.size(), [&](std::size_t i) {
                      return captureCandidateJson(report.candidates[i], shooting, nullptr,
                                                  report.swing.has_value(),
                                                  problem.options.max_steps);
                    });
  out << "\n";
}

std::string captureResultJson(const CaptureProblem& problem, const CaptureRequest& request,
                              const CaptureReport& report) {
  std::ostringstream out;
  writeCaptureResult(out, problem, request, report);
  return out.str();
}

}  // namespace footholds::pipeline
