// The capture core's footholds replayed in DART (sim/replay.h): the physics engine, not the
// core's equations, decides whether the robot comes to rest. On the paper's Fig. 9 terrain,
// stairs up, stairs down and a 15 degree slope with mu = 0.3, with and without a swing.
#include "sim/replay.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "capture/feasibility.h"
#include "common/error.h"
#include "sim/verify.h"

namespace footholds::sim {
namespace {

using nlohmann::json;

const double kTan15 = std::tan(15.0 * M_PI / 180.0);

json problem(const std::string& name) {
  std::ifstream in(std::string(FOOTHOLDS_DATASETS) + "/capture/" + name);
  EXPECT_TRUE(in.good()) << name;
  return json::parse(in);
}

VerifyInput solve(const json& doc) {
  char path[] = "/tmp/footholds-sim-XXXXXX";
  const int fd = ::mkstemp(path);
  EXPECT_GE(fd, 0);
  {
    std::ofstream out(path);
    out << doc.dump();
  }
  ::close(fd);
  VerifyInput in = loadVerifyInput(path);
  std::remove(path);
  return in;
}

struct Case {
  const char* name;
  const char* file;
  json swing;                // null: no swing
  bool has_feasible = true;  // false: a case for the friction test only
  bool mirrored = false;     // the problem mirrored about x = 0: the push along -x
};

std::vector<Case> cases() {
  return {
      {"fig9", "fig9_uneven.json", nullptr},
      {"fig9_pendulum", "fig9_uneven.json", {{"time", 0.3}}},
      {"fig9_lip", "fig9_uneven.json", {{"time", 0.2}, {"model", "lip"}}},
      {"stairs_up", "stairs_up.json", nullptr},
      {"stairs_up_pendulum", "stairs_up.json", {{"time", 0.1}}},
      {"stairs_up_law", "stairs_up.json", {{"min_time", 0.05}, {"max_speed", 8.0}}},
      {"stairs_up_mirrored", "stairs_up.json", nullptr, true, true},
      {"stairs_up_pendulum_mirrored", "stairs_up.json", {{"time", 0.1}}, true, true},
      {"stairs_down", "stairs_down.json", nullptr},
      {"stairs_down_pendulum", "stairs_down.json", {{"time", 0.15}}},
      {"slope15", "slope15_mu03.json", nullptr},
      {"slope15_pendulum", "slope15_mu03.json", {{"time", 0.2}, {"stance", {0.2, 0.2 * kTan15}}}},
      {"slope15_stance_slips", "slope15_mu03.json", {{"time", 0.1}}, false},
      {"slope15_lip",
       "slope15_mu03.json",
       {{"time", 0.1}, {"model", "lip"}, {"stance", {0.1, 0.1 * kTan15}}}},
  };
}

json withSwing(json doc, const json& swing) {
  if (!swing.is_null()) doc["swing"] = swing;
  return doc;
}

/// The problem mirrored about x = 0 (each polyline reversed, so x still increases along it).
json mirror(json doc) {
  doc["state"]["x"] = -doc["state"]["x"].get<double>();
  doc["state"]["vx"] = -doc["state"]["vx"].get<double>();
  json terrain = json::array();
  for (const json& line : doc["terrain"]) {
    json out = json::array();
    for (auto it = line.rbegin(); it != line.rend(); ++it)
      out.push_back({-(*it)[0].get<double>(), (*it)[1].get<double>()});
    terrain.push_back(out);
  }
  doc["terrain"] = terrain;
  return doc;
}

json caseProblem(const Case& c) {
  json doc = withSwing(problem(c.file), c.swing);
  return c.mirrored ? mirror(doc) : doc;
}

class Agreement : public ::testing::TestWithParam<Case> {};

// Every feasible candidate comes to rest above its foothold: speed under 0.05 m/s within
// 0.03 m, its foot sliding less than 5 mm, no lift-off, and its leg never pulling.
TEST_P(Agreement, EveryFeasibleCandidateComesToRest) {
  const Case& c = GetParam();
  const VerifyInput in = solve(caseProblem(c));
  int feasible = 0, rested = 0;
  for (const VerifyCandidate& v : in.candidates) {
    if (!v.candidate.feasible()) continue;
    ++feasible;
    const Result r = replay(in.terrain, in.gravity, in.friction, stepOf(in, v));
    rested += r.captured ? 1 : 0;
    EXPECT_TRUE(r.captured) << c.name << " x=" << v.candidate.x << ": " << r.outcome;
    EXPECT_EQ(r.outcome, "rest");
    EXPECT_LT(r.speed, 0.05);
    EXPECT_LT(r.distance, 0.03);
    EXPECT_LT(r.max_slip, 0.005);
    ASSERT_TRUE(r.min_leg_force_g);
    EXPECT_GT(*r.min_leg_force_g, 0.0) << "the leg pulled";
    if (in.swing) {
      ASSERT_TRUE(r.touchdown);
      ASSERT_TRUE(r.min_stance_force_g);
      EXPECT_GT(*r.min_stance_force_g, 0.0);
      // The engine's fall and the core's agree at touchdown (the engine's integrator, the
      // held leg's spring, the foot's contact: to a millimetre and a centimetre per second).
      EXPECT_NEAR(r.touchdown->x, v.candidate.touchdown.x, 1e-3);
      EXPECT_NEAR(r.touchdown->z, v.candidate.touchdown.z, 1e-3);
      EXPECT_NEAR(r.touchdown->vx, v.candidate.touchdown.vx, 1e-2);
      EXPECT_NEAR(r.touchdown->vz, v.candidate.touchdown.vz, 1e-2);
    }
  }
  if (c.has_feasible)
    EXPECT_GT(feasible, 0) << c.name << ": the case must hold feasible candidates";
  std::printf("[agreement] %-22s feasible %d, came to rest in DART %d\n", c.name, feasible, rested);
}

/// The largest friction ratio (tangential / normal) of a candidate's capture motion (the
/// core's, to leave out the ones within 3% of mu: the engine's friction is exact to about 1%).
double frictionRatioOf(const VerifyInput& in, const capture::Candidate& c) {
  const capture::Point2 p = in.terrain[c.polyline][c.segment],
                        q = in.terrain[c.polyline][c.segment + 1];
  const double d = c.x - c.touchdown.x;
  const capture::CapturedMotion m{c.a, 2.0 * c.a * d + c.b, c.com_height, d};
  return capture::frictionRatio(m, (q.z - p.z) / (q.x - p.x));
}

// The candidates that fail only by friction (at the foothold, or at the stance foot during
// the swing) slip in DART: in the problem as it is, and with 0.3 of its friction (the kinematic
// limits com_height and leg_length kept, the others left out).
TEST_P(Agreement, CandidatesInfeasibleOnlyByFrictionSlip) {
  const Case& c = GetParam();
  json doc = caseProblem(c);
  const json limits = doc["limits"];
  const double mu0 = limits["friction"].get<double>();
  int only = 0, slipped = 0, marginal = 0, feasible = 0, rested = 0;
  for (const double mu : {mu0, 0.3 * mu0}) {
    if (mu != mu0)
      doc["limits"] = {{"friction", mu},
                       {"com_height", limits["com_height"]},
                       {"leg_length", limits["leg_length"]}};
    const VerifyInput in = solve(doc);
    for (const VerifyCandidate& v : in.candidates) {
      const bool friction_only = v.violations.size() == 1 && (v.violations[0] == "friction" ||
                                                              v.violations[0] == "stance_friction");
      if (!friction_only && !v.candidate.feasible()) continue;
      if (v.candidate.feasible() || v.violations[0] == "friction") {
        if (std::fabs(frictionRatioOf(in, v.candidate) / mu - 1.0) < 0.03) {
          ++marginal;
          continue;
        }
      }
      const Result r = replay(in.terrain, in.gravity, in.friction, stepOf(in, v));
      if (v.candidate.feasible()) {
        ++feasible;
        rested += r.captured ? 1 : 0;
        EXPECT_TRUE(r.captured) << c.name << " mu " << mu << " x=" << v.candidate.x << ": "
                                << r.outcome;
        continue;
      }
      ++only;
      // The foot whose friction fails slides more than 5 mm: the stance foot during the
      // swing, or the step's foot after touchdown. (It may then slide off its ground and lift
      // off, or the CoM fall back: whatever comes first ends the replay.)
      const bool stance = v.violations[0] == "stance_friction";
      const bool slid = !r.captured && (stance ? r.stance_slip : r.step_slip) > 0.005;
      slipped += slid ? 1 : 0;
      EXPECT_TRUE(slid) << c.name << " mu " << mu << " x=" << v.candidate.x << " ("
                        << v.violations[0] << "): " << r.outcome << ", slip "
                        << (stance ? r.stance_slip : r.step_slip);
    }
  }
  EXPECT_GT(only + feasible, 0) << c.name << ": nothing to judge";
  std::printf(
      "[agreement] %-22s friction only %d, slipped in DART %d; feasible %d, at rest %d; "
      "%d within 3%% of mu left out\n",
      c.name, only, slipped, feasible, rested, marginal);
}

INSTANTIATE_TEST_SUITE_P(Problems, Agreement, ::testing::ValuesIn(cases()),
                         [](const auto& info) { return std::string(info.param.name); });

// The replay can fail: a feasible candidate's foothold moved 5 cm on (the same path), or its
// path bent (a 20% larger a), does not come to rest.
TEST(Replay, WrongStepsDoNotComeToRest) {
  const VerifyInput in = solve(problem("stairs_up.json"));
  int tried = 0;
  for (const VerifyCandidate& v : in.candidates) {
    if (!v.candidate.feasible()) continue;
    ++tried;
    Step far = stepOf(in, v);
    far.foothold.x += 0.05;
    const Result r1 = replay(in.terrain, in.gravity, in.friction, far);
    EXPECT_FALSE(r1.captured) << v.candidate.x;
    Step bent = stepOf(in, v);
    bent.a += 0.2 * std::max(1.0, std::fabs(bent.a));
    const Result r2 = replay(in.terrain, in.gravity, in.friction, bent);
    EXPECT_FALSE(r2.captured) << v.candidate.x;
    EXPECT_TRUE(r2.outcome == "overshot" || r2.outcome == "fell_back") << r2.outcome;
  }
  EXPECT_GT(tried, 0);
}

// A rigid stance leg under a CoM too fast for it would have to pull (g cos theta < L theta'^2
// from the start): in DART the light foot lifts off; the core calls it stance_force.
TEST(Replay, ARigidLegThatMustPullLiftsOff) {
  json doc = problem("stairs_up.json");
  doc["state"]["vx"] = 3.2;  // v^2 / L = 11.4 > g at L = 0.9
  doc["limits"] = json::object();
  doc["swing"] = {{"time", 0.1}};
  const VerifyInput in = solve(doc);
  ASSERT_FALSE(in.candidates.empty());
  for (const VerifyCandidate& v : in.candidates) {
    ASSERT_EQ(v.violations, std::vector<std::string>{"stance_force"});
    const Result r = replay(in.terrain, in.gravity, in.friction, stepOf(in, v));
    EXPECT_EQ(r.outcome, "stance_lifted_off");
    EXPECT_FALSE(r.captured);
    break;  // one is enough: every candidate shares the fall
  }
}

// N-step capture: a push no one step stops (every candidate infeasible), stopped in two. The
// engine replays each plan (the step between, then the capture) and the robot comes to rest;
// its CoM lands on the second foothold where the core predicts.
TEST(Replay, TwoStepPlansUpStairsComeToRest) {
  const VerifyInput in = solve(problem("stairs_two_steps.json"));
  int replayed = 0;
  for (const VerifyCandidate& v : in.candidates) {
    EXPECT_FALSE(v.candidate.feasible());
    if (v.candidate.steps != 2 || replayed >= 3) continue;
    const Step s = planOf(in, v);
    ASSERT_EQ(s.between.size(), 1u);
    EXPECT_EQ(s.between[0].foothold.x, v.candidate.x);
    EXPECT_EQ(s.foothold.x, v.candidate.next[0].x);
    const Result r = replay(in.terrain, in.gravity, in.friction, s);
    EXPECT_TRUE(r.captured) << v.candidate.x << ": " << r.outcome;
    EXPECT_EQ(r.outcome, "rest");
    ASSERT_TRUE(r.touchdown.has_value());
    EXPECT_EQ(r.touchdowns.size(), 1u);
    EXPECT_NEAR(r.touchdown->x, s.touchdown.x, 0.01);
    EXPECT_NEAR(r.touchdown->z, s.touchdown.z, 0.01);
    EXPECT_NEAR(r.touchdown->vx, s.touchdown.vx, 0.05);
    EXPECT_NEAR(r.touchdown->vz, s.touchdown.vz, 0.05);
    ++replayed;
  }
  EXPECT_EQ(replayed, 3);
  // A candidate without a plan of more than one step is refused.
  EXPECT_THROW(planOf(in, in.candidates.front().candidate.steps == 2 ? in.candidates.back()
                                                                     : in.candidates.front()),
               Error);
}

TEST(Replay, RefusesWhatCannotBeSetUp) {
  const capture::Terrain flat{{{-1.0, 0.0}, {2.0, 0.0}}};
  Step s;
  s.push = {0.0, 0.9, 1.0, 0.0};
  s.touchdown = s.push;
  s.foothold = {0.3, 0.0};
  auto kind = [&](const Step& step, const Options& o) {
    try {
      replay(flat, 9.81, 0.8, step, o);
    } catch (const Error& e) {
      return static_cast<int>(e.kind());
    }
    return 0;
  };
  const int usage = static_cast<int>(ErrorKind::kUsage);
  s.a = std::nan("");
  EXPECT_EQ(kind(s, {}), usage);
  s.a = 0.0;
  Options o;
  o.time_step = 0.0;  // would never end
  EXPECT_EQ(kind(s, o), usage);
  o = Options{};
  o.max_time = -1.0;
  EXPECT_EQ(kind(s, o), usage);
  s.swing = true;
  s.stance = {0.0, 1.0};  // above the CoM
  s.swing_time = 0.1;
  EXPECT_EQ(kind(s, {}), usage);
}

}  // namespace
}  // namespace footholds::sim
