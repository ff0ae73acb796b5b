// `footholds verify` through the binary: a run's folder, a capture problem, and bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "test_support.h"

namespace {

using footholds::testing::absentOrEmpty;
using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;
using nlohmann::json;

const std::string kData = FOOTHOLDS_SOURCE_DIR "/datasets";

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

class VerifyCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds-verify-"); }
  void TearDown() override { removeTree(dir_); }
  void write(const std::string& name, const json& doc) {
    std::ofstream(dir_ + "/" + name) << doc.dump();
  }
  std::string dir_;
};

// A run with a swing on the real stairs, then its chosen step replayed: verify.json names the
// map's chosen candidate (its world position), the robot comes to rest, verify.png is a
// 1280 x 720 PNG.
TEST_F(VerifyCli, ReplaysARunsChosenStep) {
  const auto run = runFootholds("run " + kData +
                                    "/real/ori_entrance_stairs_06.pcd --com 1.6,0.85,1.5 "
                                    "--vel 1.2,0,0 --sensor-origin -0.029,-0.006,0.988 "
                                    "--swing-time 0.2 --no-images -q --out " +
                                    dir_ + "/run",
                                dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  const json map = json::parse(slurp(dir_ + "/run/footholds.json"));
  ASSERT_FALSE(map["capture"]["chosen"].is_null());
  const auto r = runFootholds("verify " + dir_ + "/run --out " + dir_ + "/v", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("1 came to rest"), std::string::npos) << r.err;
  const json v = json::parse(slurp(dir_ + "/v/verify.json"));
  EXPECT_EQ(v["schema"], "footholds.verify/1");
  EXPECT_EQ(v["selection"], "chosen");
  ASSERT_EQ(v["candidates"].size(), 1u);
  const json& c = v["candidates"][0];
  const long k = map["capture"]["chosen"]["index"].get<long>();
  EXPECT_EQ(c["index"].get<long>(), k);
  EXPECT_EQ(c["world"], map["capture"]["candidates"][k]["world"]);
  EXPECT_TRUE(c["captured"].get<bool>());
  EXPECT_EQ(c["outcome"], "rest");
  EXPECT_LT(c["speed"].get<double>(), 0.05);
  EXPECT_LT(c["distance"].get<double>(), 0.03);
  EXPECT_LT(c["max_slip"].get<double>(), 0.005);
  EXPECT_NEAR(c["swing_time"].get<double>(), 0.2, 1e-12);
  // The engine's touchdown against the map's (the core's fall).
  const json& t = map["capture"]["candidates"][k]["touchdown"];
  EXPECT_NEAR(c["touchdown"]["x"].get<double>(), t["x"].get<double>(), 1e-3);
  EXPECT_NEAR(c["touchdown"]["vx"].get<double>(), t["vx"].get<double>(), 1e-2);
  const cv::Mat png = cv::imread(dir_ + "/v/verify.png");
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 1280);
  EXPECT_EQ(png.rows, 720);
}

// A capture problem is solved as `footholds capture` solves it; --all-feasible replays each
// feasible candidate, --candidate K one, with the agreement in the summary.
TEST_F(VerifyCli, ReplaysAProblemsCandidates) {
  const std::string problem = kData + "/capture/fig9_uneven.json";
  const auto r =
      runFootholds("verify " + problem + " --all-feasible --no-images --out " + dir_ + "/v", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json v = json::parse(slurp(dir_ + "/v/verify.json"));
  EXPECT_EQ(v["input"]["kind"], "problem");
  const auto solved = runFootholds("capture " + problem + " -q", dir_);
  const json cap = json::parse(solved.out);
  ASSERT_EQ(v["candidates"].size(), cap["summary"]["feasible"].get<std::size_t>());
  for (const json& c : v["candidates"]) {
    EXPECT_TRUE(cap["candidates"][c["index"].get<std::size_t>()]["feasible"].get<bool>());
    EXPECT_TRUE(c["captured"].get<bool>()) << c.dump();
  }
  EXPECT_EQ(v["summary"]["agreement"].get<double>(), 1.0);
  EXPECT_FALSE(exists(dir_ + "/v/verify.png"));
  // One infeasible candidate by its index: replayed all the same, its verdict the engine's.
  const auto one = runFootholds("verify " + problem + " --candidate 0 --out " + dir_ + "/w", dir_);
  ASSERT_EQ(one.code, 0) << one.err;
  const json w = json::parse(slurp(dir_ + "/w/verify.json"));
  ASSERT_EQ(w["candidates"].size(), 1u);
  EXPECT_EQ(w["candidates"][0]["index"], 0);
  EXPECT_EQ(w["candidates"][0]["feasible"], cap["candidates"][0]["feasible"]);
  // Candidate 0 lies 1 cm ahead of the CoM: its path climbs kilometres (com_height, leg_length
  // and leg_force fail); the engine does not bring it to rest there either.
  EXPECT_FALSE(w["candidates"][0]["captured"].get<bool>());
  EXPECT_NE(w["candidates"][0]["outcome"], "rest");
  EXPECT_TRUE(exists(dir_ + "/w/verify.png"));
}

// --plan K: a candidate's plan of two steps up stairs, replayed whole; the first candidate of
// the problem (no plan) is refused.
TEST_F(VerifyCli, ReplaysATwoStepPlan) {
  const std::string problem = kData + "/capture/stairs_two_steps.json";
  const json cap = json::parse(runFootholds("capture " + problem + " -q", dir_).out);
  long k = -1;
  for (std::size_t i = 0; i < cap["candidates"].size() && k < 0; ++i)
    if (cap["candidates"][i]["steps"] == 2) k = static_cast<long>(i);
  ASSERT_GE(k, 0);
  const auto r = runFootholds(
      "verify " + problem + " --plan " + std::to_string(k) + " --no-images --out " + dir_ + "/v",
      dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json v = json::parse(slurp(dir_ + "/v/verify.json"));
  EXPECT_EQ(v["selection"], "plan");
  ASSERT_EQ(v["candidates"].size(), 1u);
  const json& c = v["candidates"][0];
  EXPECT_EQ(c["steps"], 2);
  EXPECT_EQ(c["plan"][1], cap["candidates"][static_cast<std::size_t>(k)]["next_footholds"][0]);
  EXPECT_TRUE(c["captured"].get<bool>()) << c.dump();
  EXPECT_EQ(c["later_touchdowns"].size(), 1u);
  const auto bad = runFootholds("verify " + problem + " --plan 0 --out " + dir_ + "/w", dir_);
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--plan 0"), std::string::npos) << bad.err;
}

// --all on flat ground with little friction: the candidates the core rejects only for
// friction slide in the engine; the summary counts them.
TEST_F(VerifyCli, AllCandidatesAgreeOnFriction) {
  write("flat.json", {{"state", {{"x", 0.0}, {"z", 0.9}, {"vx", 1.0}, {"vz", 0.0}}},
                      {"terrain", {{{-1.0, 0.0}, {3.0, 0.0}}}},
                      {"resolution", 0.02},
                      {"limits", {{"friction", 0.3}, {"leg_force_g", {0.0, 3.0}}}}});
  const auto r =
      runFootholds("verify " + dir_ + "/flat.json --all --no-images -q --out " + dir_ + "/v", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json v = json::parse(slurp(dir_ + "/v/verify.json"));
  const json& sum = v["summary"];
  EXPECT_EQ(sum["replayed"].get<std::size_t>(), v["candidates"].size());
  EXPECT_GE(sum["friction_only"].get<int>(), 5);
  EXPECT_EQ(sum["feasible_captured"], sum["feasible"]);
  EXPECT_EQ(sum["friction_only_slipped"], sum["friction_only"]);
  EXPECT_EQ(sum["agreement"].get<double>(), 1.0);
  for (const json& c : v["candidates"])
    if (c["violations"] == json::array({"friction"})) {
      EXPECT_FALSE(c["captured"].get<bool>());
      EXPECT_GT(c["step_slip"].get<double>(), 0.005);
      EXPECT_TRUE(c["min_stance_force_g"].is_null());  // no swing
    }
}

// A map from a shooting run (its shooting options in the map) is re-solved with them.
TEST_F(VerifyCli, ReplaysAShootingRunsMap) {
  std::ofstream(dir_ + "/shoot.yaml") << "capture:\n  method: shooting\n  shooting: {dt: 0.002}\n";
  const auto run = runFootholds("run " + kData +
                                    "/real/ori_entrance_stairs_06.pcd --com 1.6,0.85,1.5 "
                                    "--vel 1.2,0,0 --config " +
                                    dir_ + "/shoot.yaml --no-images -q --out " + dir_ + "/run",
                                dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  const auto r = runFootholds("verify " + dir_ + "/run --no-images -q --out " + dir_ + "/v", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json v = json::parse(slurp(dir_ + "/v/verify.json"));
  ASSERT_EQ(v["candidates"].size(), 1u);
  EXPECT_TRUE(v["candidates"][0]["captured"].get<bool>());
}

// No feasible candidate: exit 0, a clear note, no made-up result (no candidates, no picture).
TEST_F(VerifyCli, NoFeasibleCandidateIsANoteNotAResult) {
  json doc = json::parse(slurp(kData + "/capture/fig9_uneven.json"));
  doc["limits"]["com_height"] = {2.0, 2.1};
  write("none.json", doc);
  const auto r = runFootholds("verify " + dir_ + "/none.json --out " + dir_ + "/v", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1);
  EXPECT_NE(r.err.find("no feasible candidate"), std::string::npos) << r.err;
  const json v = json::parse(slurp(dir_ + "/v/verify.json"));
  EXPECT_TRUE(v["candidates"].empty());
  EXPECT_FALSE(v["note"].is_null());
  EXPECT_EQ(v["summary"]["replayed"], 0);
  EXPECT_FALSE(exists(dir_ + "/v/verify.png"));
}

// Bad inputs: one error line, the documented exit code, nothing written.
TEST_F(VerifyCli, BadInputsFailCleanly) {
  const std::string problem = kData + "/capture/fig9_uneven.json";
  struct Bad {
    std::string args;
    int code;
    std::string says;
  };
  json capture_result = json::parse(runFootholds("capture " + problem + " -q", dir_).out);
  write("result.json", capture_result);
  write("notjson.json", json::object());
  std::ofstream(dir_ + "/broken.json") << "{\"terrain\": [";
  const auto run = runFootholds("run " + kData +
                                    "/real/ori_entrance_stairs_06.pcd --com 1.6,0.85,1.5 "
                                    "--vel 1.2,0,0 --no-images -q --out " +
                                    dir_ + "/run",
                                dir_);
  ASSERT_EQ(run.code, 0) << run.err;
  json map = json::parse(slurp(dir_ + "/run/footholds.json"));
  map["capture"]["candidates"][3]["x"] = map["capture"]["candidates"][3]["x"].get<double>() + 0.005;
  write("edited.json", map);
  const std::vector<Bad> bad = {
      {"verify " + dir_ + "/missing.json", 3, "missing.json"},
      {"verify " + dir_, 3, "holds no footholds.json"},
      {"verify " + dir_ + "/broken.json", 3, "broken.json"},
      {"verify " + dir_ + "/result.json", 3, "holds no terrain"},
      {"verify " + dir_ + "/notjson.json", 3, "notjson.json"},
      {"verify " + dir_ + "/edited.json", 3, "was the map edited"},
      {"verify " + problem + " --candidate 999", 2, "out of range"},
      {"verify " + problem + " --candidate -1", 2, "out of range"},
      {"verify " + problem + " --time-step 0", 2, "--time-step"},
      {"verify " + problem + " --chosen --all", 2, "exclude"},
  };
  for (const Bad& b : bad) {
    const auto r = runFootholds(b.args + " --out " + dir_ + "/out", dir_);
    EXPECT_EQ(r.code, b.code) << b.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << b.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("footholds: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(b.says), std::string::npos) << b.args << ": " << r.err;
    EXPECT_TRUE(absentOrEmpty(dir_ + "/out/verify.json")) << b.args;
    EXPECT_FALSE(exists(dir_ + "/out/verify.json")) << b.args;
  }
}

}  // namespace
