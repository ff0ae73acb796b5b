#include "sim/verify.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "capture/feasibility.h"
#include "common/error.h"
#include "pipeline/capture_io.h"
#include "pipeline/files.h"
#include "pipeline/json_util.h"

namespace footholds::sim {
namespace {

using nlohmann::json;

[[noreturn]] void malformed(const std::string& source, const std::string& what) {
  throw Error(ErrorKind::kInput, "'" + source + "': " + what);
}

bool isDirectory(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::vector<std::string> violationNames(std::uint32_t bits) {
  std::vector<std::string> names;
  for (int i = 0; i < capture::kViolationCount; ++i)
    if (bits & (1u << i)) names.emplace_back(capture::violationName(i));
  return names;
}

/// The capture problem a foothold map was solved from: its terrain, its terrain's shape, and
/// its capture section's state, limits and swing, as a problem document.
json problemOfMap(const json& map, const std::string& source) {
  auto need = [&](const json& j, const char* key, const char* where) -> const json& {
    if (!j.is_object() || !j.contains(key))
      malformed(source, std::string(where) + " has no '" + key + "'");
    return j.at(key);
  };
  const json& capture = need(map, "capture", "the map");
  json problem;
  problem["terrain"] = need(map, "terrain", "the map");
  for (const char* key : {"vertex_uncertainty", "vertex_height_uncertainty"})
    if (map.contains(key)) problem[key] = map.at(key);
  for (const char* key : {"gravity", "state", "resolution", "limits", "method"})
    problem[key] = need(capture, key, "the map's capture");
  if (capture.contains("shooting") && !capture.at("shooting").is_null())
    problem["shooting"] = capture.at("shooting");
  if (capture.contains("max_steps")) problem["max_steps"] = capture.at("max_steps");
  if (capture.contains("swing") && !capture.at("swing").is_null()) {
    const json& swing = capture.at("swing");
    if (!swing.is_object()) malformed(source, "capture.swing is not an object");
    json s;
    for (const char* key : {"stance", "start", "model", "time", "min_time", "max_speed", "height",
                            "clearance", "max_step"})
      if (swing.contains(key) && !swing.at(key).is_null()) s[key] = swing.at(key);
    problem["swing"] = s;
  }
  return problem;
}

/// The map's candidates must be the solution of its problem (the same list, in order): a map
/// that was edited, or written by another version, is refused rather than replayed wrongly.
void matchCandidates(const json& map, const std::vector<capture::Candidate>& solved,
                     const std::string& source, std::vector<VerifyCandidate>& out) {
  const json& list =
      map.at("capture").contains("candidates") ? map.at("capture").at("candidates") : json();
  if (!list.is_array()) malformed(source, "capture.candidates is not a list");
  if (list.size() != solved.size())
    malformed(source, "its " + std::to_string(list.size()) +
                          " candidates are not the solution of its terrain and state (" +
                          std::to_string(solved.size()) + " candidates): was the map edited?");
  for (std::size_t i = 0; i < solved.size(); ++i) {
    const json& c = list[i];
    const capture::Candidate& s = solved[i];
    const bool same = c.is_object() && c.contains("x") && c.at("x").is_number() &&
                      c.contains("z") && c.at("z").is_number() && c.contains("feasible") &&
                      c.at("feasible").is_boolean() &&
                      std::fabs(c.at("x").get<double>() - s.x) <= 1e-9 &&
                      std::fabs(c.at("z").get<double>() - s.z) <= 1e-9 &&
                      c.at("feasible").get<bool>() == s.feasible();
    if (!same)
      malformed(source, "candidate " + std::to_string(i) +
                            " is not the solution of the map's terrain and state: was the map "
                            "edited?");
    VerifyCandidate& v = out[i];
    if (c.contains("world")) {
      const json& wj = c.at("world");
      if (!wj.is_array() || wj.size() != 3 || !wj[0].is_number() || !wj[1].is_number() ||
          !wj[2].is_number())
        malformed(source, "candidate " + std::to_string(i) + ": world is not 3 numbers");
      v.world =
          std::array<double, 3>{wj[0].get<double>(), wj[1].get<double>(), wj[2].get<double>()};
    }
  }
}

json stateJson(const capture::State& s) {
  return {{"x", s.x}, {"z", s.z}, {"vx", s.vx}, {"vz", s.vz}};
}

json orNull(double v, bool present) { return present ? json(v) : json(nullptr); }

}  // namespace

const char* selectionName(Selection s) {
  switch (s) {
    case Selection::kChosen:
      return "chosen";
    case Selection::kCandidate:
      return "candidate";
    case Selection::kAllFeasible:
      return "all_feasible";
    case Selection::kAll:
      return "all";
    case Selection::kPlan:
      return "plan";
  }
  return "?";
}

VerifyInput loadVerifyInput(const std::string& path) {
  VerifyInput in;
  in.path = isDirectory(path) ? path + "/footholds.json" : path;
  if (isDirectory(path) && ::access(in.path.c_str(), F_OK) != 0) {
    if (::access((path + "/msg-0000").c_str(), F_OK) == 0)
      throw Error(ErrorKind::kInput, "'" + path +
                                         "' holds a recording's runs, one folder per "
                                         "message: name one of them (e.g. " +
                                         path + "/msg-0000)");
    throw Error(ErrorKind::kInput, "'" + path +
                                       "' holds no footholds.json (a run's output folder "
                                       "was expected)");
  }
  const json doc = pipeline::parseJsonDocument(pipeline::readFile(in.path), in.path);
  if (!doc.is_object()) malformed(in.path, "not a JSON object");
  const std::string schema = doc.contains("schema") && doc.at("schema").is_string()
                                 ? doc.at("schema").get<std::string>()
                                 : "";
  pipeline::CaptureProblem problem;
  if (schema == "footholds.map/1") {
    in.kind = "map";
    problem = pipeline::parseCaptureProblem(pipeline::dumpJson(problemOfMap(doc, in.path)),
                                            in.path + " (its capture problem)");
  } else if (schema.empty()) {
    in.kind = "problem";
    problem = pipeline::parseCaptureProblem(pipeline::dumpJson(doc), in.path);
  } else if (schema == "footholds.capture/1") {
    malformed(in.path,
              "a footholds.capture/1 result holds no terrain: verify the problem file "
              "it was solved from");
  } else {
    malformed(in.path, "a " + schema +
                           " document: verify reads a run's footholds.json "
                           "(footholds.map/1) or a capture problem");
  }
  const pipeline::CaptureReport report = pipeline::solveCaptureProblem(problem, {});
  in.terrain = problem.terrain;
  in.gravity = problem.options.gravity;
  in.friction = problem.options.limits.friction;
  in.push = problem.state;
  // (A swing from a CoM at rest is no swing: the core resolves none.)
  in.swing = report.swing.has_value();
  in.model = problem.options.swing.model;
  in.options = problem.options;
  if (report.swing) in.stance = report.swing->stance;
  in.candidates.resize(report.candidates.size());
  for (std::size_t i = 0; i < report.candidates.size(); ++i) {
    in.candidates[i].index = static_cast<long>(i);
    in.candidates[i].candidate = report.candidates[i];
    in.candidates[i].violations = violationNames(report.candidates[i].violations);
  }
  if (report.choice.chosen) in.chosen = static_cast<long>(*report.choice.chosen);
  if (in.kind == "map") matchCandidates(doc, report.candidates, in.path, in.candidates);
  return in;
}

std::vector<long> selectCandidates(const VerifyInput& input, Selection selection,
                                   std::optional<long> index) {
  const long n = static_cast<long>(input.candidates.size());
  std::vector<long> out;
  switch (selection) {
    case Selection::kCandidate:
    case Selection::kPlan: {
      const char* flag = selection == Selection::kPlan ? "--plan " : "--candidate ";
      if (!index || *index < 0 || *index >= n)
        throw Error(ErrorKind::kUsage, flag + (index ? std::to_string(*index) : std::string("?")) +
                                           " is out of range: '" + input.path + "' has " +
                                           std::to_string(n) + " candidate(s)" +
                                           (n ? ", 0 to " + std::to_string(n - 1) : std::string()));
      const int steps = input.candidates[static_cast<std::size_t>(*index)].candidate.steps;
      if (selection == Selection::kPlan && steps < 2)
        throw Error(
            ErrorKind::kUsage,
            flag + std::to_string(*index) +
                ": the candidate has no plan of more than "
                "one step (" +
                (input.options.max_steps < 2
                     ? std::string("the input was not "
                                   "solved with max_steps > 1")
                     : "its steps: " + (steps == 1 ? std::string("1, "
                                                                 "it captures alone: --candidate")
                                                   : std::string("none within max_steps"))) +
                ")");
      out.push_back(*index);
      break;
    }
    case Selection::kChosen:
      if (input.chosen) out.push_back(*input.chosen);
      break;
    case Selection::kAllFeasible:
    case Selection::kAll:
      for (long i = 0; i < n; ++i)
        if (selection == Selection::kAll ||
            input.candidates[static_cast<std::size_t>(i)].candidate.feasible())
          out.push_back(i);
      break;
  }
  return out;
}

Step stepOf(const VerifyInput& input, const VerifyCandidate& v) {
  const capture::Candidate& c = v.candidate;
  Step s;
  s.push = input.push;
  s.swing = input.swing;
  s.model = input.model;
  s.stance = input.stance;
  s.swing_time = c.swing_time;
  s.foothold = {c.x, c.z};
  s.a = c.a;
  s.b = c.b;
  s.touchdown = input.swing ? c.touchdown : input.push;
  // The ground under the foothold: its own segment's normal (at a vertex the nearest segment
  // could be the neighbour).
  const capture::Point2 p =
      input.terrain[static_cast<std::size_t>(c.polyline)][static_cast<std::size_t>(c.segment)];
  const capture::Point2 q =
      input.terrain[static_cast<std::size_t>(c.polyline)][static_cast<std::size_t>(c.segment) + 1];
  const double len = std::hypot(q.x - p.x, q.z - p.z);
  if (len > 0.0) s.foothold_normal = capture::Point2{-(q.z - p.z) / len, (q.x - p.x) / len};
  return s;
}

Step planOf(const VerifyInput& input, const VerifyCandidate& v) {
  const capture::Candidate& c = v.candidate;
  FOOTHOLDS_REQUIRE(c.steps >= 2 && input.swing,
                    "candidate " + std::to_string(v.index) + " has no plan of more than one step");
  Step s = stepOf(input, v);
  const capture::CaptureOptions& o = input.options;
  const capture::TerrainIndex index(input.terrain);
  // The plan's footholds: this candidate's, then its next ones; each step between is followed
  // by the swing to the next foothold, its time by the law from that stance foot.
  std::vector<capture::Point2> feet{{c.x, c.z}};
  for (int k = 0; k + 1 < c.steps; ++k) feet.push_back(c.next[static_cast<std::size_t>(k)]);
  capture::State td = c.touchdown;
  for (std::size_t k = 0; k + 1 < feet.size(); ++k) {
    const double T = o.swing.timeFor(feet[k + 1].x, feet[k].x);
    s.between.push_back({feet[k], T});
    if (k + 2 < feet.size()) {
      const capture::Fall fall(td, feet[k], o.swing.model, o.gravity, T);
      td = fall.at(T);
    }
  }
  // The last step as the core evaluates it: a candidate from the last touchdown's stance.
  capture::CaptureOptions last = o;
  last.max_steps = 1;
  last.swing.stance = feet[feet.size() - 2];
  last.swing.start = feet[feet.size() - 2];
  std::vector<capture::Candidate> cands;
  capture::enumerateCandidates(index, td, last, cands);
  const capture::Point2 end = feet.back();
  const auto it = std::find_if(cands.begin(), cands.end(), [&](const capture::Candidate& k) {
    return k.x == end.x && k.z == end.z && k.feasible();
  });
  FOOTHOLDS_REQUIRE(it != cands.end(), "candidate " + std::to_string(v.index) +
                                           ": its plan's last step is not found again");
  s.foothold = end;
  s.a = it->a;
  s.b = it->b;
  s.touchdown = it->touchdown;
  const capture::Point2 p =
      input.terrain[static_cast<std::size_t>(it->polyline)][static_cast<std::size_t>(it->segment)];
  const capture::Point2 q = input.terrain[static_cast<std::size_t>(it->polyline)]
                                         [static_cast<std::size_t>(it->segment) + 1];
  const double len = std::hypot(q.x - p.x, q.z - p.z);
  s.foothold_normal.reset();
  if (len > 0.0) s.foothold_normal = capture::Point2{-(q.z - p.z) / len, (q.x - p.x) / len};
  return s;
}

std::string verifyJson(const VerifyInput& input, Selection selection, const Options& options,
                       const std::vector<Replayed>& replayed, const std::string& note) {
  json doc;
  doc["schema"] = "footholds.verify/1";
  doc["input"] = {
      {"file", input.path}, {"kind", input.kind}, {"candidates", input.candidates.size()}};
  doc["engine"] = engineName();
  doc["model"] = {
      {"mass", options.mass},
      {"foot_radius", options.foot_radius},
      {"time_step", options.time_step},
      {"max_time", options.max_time},
      {"gravity", input.gravity},
      {"friction", input.friction ? json(*input.friction) : json(nullptr)},
      {"swing", input.swing ? json(capture::swingModelName(input.model)) : json(nullptr)},
      {"rest_speed", options.rest_speed},
      {"rest_distance", options.rest_distance},
      {"max_slip", options.max_slip},
      {"lift_off", options.lift_off}};
  doc["selection"] = selectionName(selection);
  json list = json::array();
  long captured = 0, feasible = 0, feasible_captured = 0, friction_only = 0, friction_slipped = 0;
  for (const Replayed& r : replayed) {
    const VerifyCandidate& v = *r.candidate;
    const capture::Candidate& c = v.candidate;
    const Result& res = r.result;
    json e;
    e["index"] = v.index;
    e["x"] = c.x;
    e["z"] = c.z;
    if (v.world) e["world"] = *v.world;
    e["feasible"] = c.feasible();
    e["violations"] = v.violations;
    if (input.swing) e["swing_time"] = c.swing_time;
    if (selection == Selection::kPlan) {
      // The plan replayed: its footholds in order (this candidate's first), and where the
      // engine's CoM was as each later one landed.
      json feet = json::array({{c.x, c.z}});
      for (int k = 0; k + 1 < c.steps; ++k)
        feet.push_back(
            {c.next[static_cast<std::size_t>(k)].x, c.next[static_cast<std::size_t>(k)].z});
      e["steps"] = c.steps;
      e["plan"] = std::move(feet);
      json tds = json::array();
      for (const capture::State& s : res.touchdowns) tds.push_back(stateJson(s));
      e["later_touchdowns"] = std::move(tds);
    }
    e["captured"] = res.captured;
    e["outcome"] = res.outcome;
    e["time_to_rest"] = orNull(res.time, res.captured);
    e["end_time"] = res.time;
    e["distance"] = res.distance;
    e["speed"] = res.speed;
    e["max_slip"] = res.max_slip;
    e["stance_slip"] = res.stance_slip;
    e["step_slip"] = res.step_slip;
    e["min_leg_force_g"] = res.min_leg_force_g ? json(*res.min_leg_force_g) : json(nullptr);
    e["min_stance_force_g"] =
        res.min_stance_force_g ? json(*res.min_stance_force_g) : json(nullptr);
    if (res.touchdown) {
      e["touchdown"] = stateJson(*res.touchdown);
      e["touchdown_error"] = {{"position", std::hypot(res.touchdown->x - c.touchdown.x,
                                                      res.touchdown->z - c.touchdown.z)},
                              {"velocity", std::hypot(res.touchdown->vx - c.touchdown.vx,
                                                      res.touchdown->vz - c.touchdown.vz)}};
    } else {
      e["touchdown"] = nullptr;
    }
    list.push_back(std::move(e));
    captured += res.captured ? 1 : 0;
    if (c.feasible()) {
      ++feasible;
      feasible_captured += res.captured ? 1 : 0;
    }
    const bool only_friction = v.violations.size() == 1 && (v.violations[0] == "friction" ||
                                                            v.violations[0] == "stance_friction");
    if (only_friction) {
      ++friction_only;
      // (The foot whose friction fails: the stance foot's during the swing, else the step's.)
      const double slid = v.violations[0] == "stance_friction" ? res.stance_slip : res.step_slip;
      friction_slipped += (!res.captured && slid > options.max_slip) ? 1 : 0;
    }
  }
  doc["candidates"] = std::move(list);
  const long judged = feasible + friction_only;
  doc["summary"] = {
      {"replayed", replayed.size()},
      {"captured", captured},
      {"feasible", feasible},
      {"feasible_captured", feasible_captured},
      {"friction_only", friction_only},
      {"friction_only_slipped", friction_slipped},
      {"agreement", judged ? json(static_cast<double>(feasible_captured + friction_slipped) /
                                  static_cast<double>(judged))
                           : json(nullptr)}};
  doc["note"] = note.empty() ? json(nullptr) : json(note);
  return pipeline::dumpJson(doc, 2) + "\n";
}

}  // namespace footholds::sim
