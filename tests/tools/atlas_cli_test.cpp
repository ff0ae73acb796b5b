// `footholds atlas` through the binary, on the bundled real stairs: atlas.json against
// `footholds run` for the same velocity, the raster layers (16-bit PNG) and the PLY point set
// against the pushes' candidates, the images, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "perception/point_cloud.h"
#include "test_support.h"

namespace {

using namespace footholds::testing;  // NOLINT: the test helpers
using nlohmann::json;

const std::string kStairs = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";
const std::string kPose = " --com 1.6,0.85,1.5 --sensor-origin -0.029,-0.006,0.988";

class AtlasCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds_atlas_"); }
  void TearDown() override { removeTree(dir_); }
  footholds::testing::CliRun cli(const std::string& args) { return runFootholds(args, dir_); }
  std::string dir_;
};

TEST_F(AtlasCli, ACaptureProblemInStepsAndItsBadKeys) {
  // The capture command reads max_steps and swing.max_step; bad values are usage errors.
  const std::string base =
      R"({"state": {"x": 0, "z": 0.95, "vx": 1.2, "vz": 0},
          "terrain": [[[-1, 0], [0.45, 0], [0.45, 0.15], [0.75, 0.15], [0.75, 0.3], [1.05, 0.3],
                       [1.05, 0.45], [1.35, 0.45], [1.35, 0.6], [1.65, 0.6]]],
          "limits": {"com_height": [0.6, 1.1], "leg_length": [0.3, 1.3], "leg_force_g": [0, 3],
                     "friction": 0.8, "max_slope": 30, "edge_margin": 0.03, "clearance": 0.3})";
  auto problem = [&](const std::string& extra) {
    const std::string path = dir_ + "/p.json";
    std::ofstream(path) << base + extra + "}";
    return cli("capture " + path + " --quiet --out " + dir_ + "/r.json");
  };
  const auto ok = problem(R"(, "max_steps": 2, "swing": {"time": 0.3, "max_step": 0.8})");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const json r = json::parse(slurp(dir_ + "/r.json"));
  EXPECT_EQ(r["max_steps"], 2);
  EXPECT_EQ(r["swing"]["max_step"], 0.8);
  EXPECT_EQ(r["summary"]["steps"]["2"].get<int>() > 0, true);
  EXPECT_TRUE(r["summary"]["min_steps"].is_null() || r["summary"]["min_steps"] == 2);
  for (const json& c : r["candidates"]) {
    if (c["steps"] != 2) continue;
    EXPECT_EQ(c["next_footholds"].size(), 1u);
    EXPECT_LE(std::fabs(c["next_footholds"][0][0].get<double>() - c["x"].get<double>()), 0.8);
  }
  EXPECT_EQ(problem(R"(, "max_steps": 4, "swing": {"time": 0.3})").code, 2);
  EXPECT_EQ(problem(R"(, "max_steps": 1.5, "swing": {"time": 0.3})").code, 2);
  EXPECT_EQ(problem(R"(, "max_steps": 2)").code, 2);
  EXPECT_EQ(problem(R"(, "swing": {"time": 0.3, "max_step": -1})").code, 2);
  // Three steps over 31 m of ground without a step length limit or a leg length: refused after
  // a bounded search (capture::kMaxStepPairs), naming what bounds it.
  {
    const std::string path = dir_ + "/long.json";
    std::ofstream(path) << R"({"state": {"x": 0, "z": 0.95, "vx": 4.0, "vz": 0},
        "terrain": [[[-1, 0], [30, 0]]], "max_steps": 3, "limits": {"com_height": [0.94, 0.95]},
        "swing": {"model": "lip", "time": 0.3}})";
    const auto r = cli("capture " + path + " --quiet --out " + dir_ + "/long_r.json");
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.find("swing.max_step"), std::string::npos) << r.err;
    EXPECT_FALSE(exists(dir_ + "/long_r.json"));
  }
  // Without max_steps the result is as before: no steps anywhere.
  ASSERT_EQ(problem(R"(, "swing": {"time": 0.3})").code, 0);
  const json one = json::parse(slurp(dir_ + "/r.json"));
  EXPECT_FALSE(one.contains("max_steps"));
  EXPECT_FALSE(one["summary"].contains("min_steps"));
  for (const json& c : one["candidates"]) EXPECT_FALSE(c.contains("steps"));
}

TEST_F(AtlasCli, InStepsEveryPushIsTheRunOfItsVelocityAndTheStepsLayerItsLeast) {
  // N-step capture: push (direction 0, 1.5 m/s) of a 2-step atlas is the 2-step run of that
  // velocity, candidate for candidate (steps, next footholds, second footholds); the push's
  // first_steps are its candidates' runs by steps; the raster's steps layer holds, per cell,
  // the least steps of the candidates inside it.
  const std::string out = dir_ + "/atlas";
  const std::string steps = " --swing-time 0.25 --swing-model lip --max-steps 2";
  const auto r = cli("atlas " + kStairs + kPose + steps +
                     " --directions 4 --speeds 1.0:1.5:0.5 -q --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const json a = json::parse(slurp(out + "/atlas.json"));
  const json& push = a["pushes"][1];
  ASSERT_EQ(push["speed"].get<double>(), 1.5);
  const auto rr = cli("run " + kStairs + kPose + " --vel 1.5,0,0" + steps +
                      " --no-images -q --out " + dir_ + "/run");
  ASSERT_EQ(rr.code, 0) << rr.err;
  const json m = json::parse(slurp(dir_ + "/run/footholds.json"));
  EXPECT_EQ(m["capture"]["max_steps"], 2);
  EXPECT_EQ(m["capture"]["summary"]["min_steps"], push["summary"]["min_steps"]);
  EXPECT_EQ(m["capture"]["summary"]["steps"], push["summary"]["steps"]);
  ASSERT_EQ(m["capture"]["candidates"].size(), push["candidates"].size());
  int two = 0;
  for (std::size_t i = 0; i < push["candidates"].size(); ++i) {
    json c = push["candidates"][i];
    EXPECT_EQ(c, m["capture"]["candidates"][i]);
    two += c["steps"] == 2 ? 1 : 0;
  }
  EXPECT_GT(two, 0) << "no first step of this push needs two steps";
  // first_steps: every candidate with steps n lies in exactly one run of "n".
  for (const char* n : {"1", "2"}) {
    int in_runs = 0, want = 0;
    for (const json& run : push["first_steps"][n]) in_runs += run["candidates"].get<int>();
    for (const json& c : push["candidates"])
      want += !c["steps"].is_null() && std::to_string(c["steps"].get<int>()) == n ? 1 : 0;
    EXPECT_EQ(in_runs, want) << n;
  }
  // The steps layer: the least steps of the candidates (of every push) in each cell.
  const json h = json::parse(slurp(out + "/raster.json"));
  ASSERT_TRUE(h["layers"].contains("steps"));
  const cv::Mat img = cv::imread(out + "/raster_steps.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_16UC1);
  const double x0 = h["origin"][0], y0 = h["origin"][1], res = h["resolution"];
  const int height = h["height"];
  std::map<std::pair<int, int>, int> least;
  for (const json& p : a["pushes"])
    for (const json& c : p["candidates"]) {
      if (c["steps"].is_null()) continue;
      const int col = static_cast<int>(std::floor((c["world"][0].get<double>() - x0) / res));
      const int row = static_cast<int>(std::floor((c["world"][1].get<double>() - y0) / res));
      int& l = least.try_emplace({col, row}, 9).first->second;
      l = std::min(l, c["steps"].get<int>());
    }
  ASSERT_FALSE(least.empty());
  int nonzero = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) nonzero += img.at<std::uint16_t>(y, x) > 0 ? 1 : 0;
  EXPECT_EQ(nonzero, static_cast<int>(least.size()));
  for (const auto& [cell, l] : least)
    EXPECT_EQ(img.at<std::uint16_t>(height - 1 - cell.second, cell.first), l);
  // Without a swing more than one step is refused, as is a fourth.
  EXPECT_EQ(cli("atlas " + kStairs + kPose + " --max-steps 2 --speeds 1 -q --out " + out).code, 2);
  EXPECT_EQ(
      cli("run " + kStairs + kPose + " --vel 1,0,0 --swing-time 0.3 --max-steps 4 -q --out " + out)
          .code,
      2);
}

TEST_F(AtlasCli, WithASwingEveryPushIsTheRunOfItsVelocityWithThatSwing) {
  // The same swing for atlas and run: push (direction 0, 1.0 m/s) is the run's capture,
  // candidate for candidate, each from the touchdown state a 0.3 s swing gives.
  const std::string out = dir_ + "/atlas";
  const std::string swing = " --swing-time 0.3 --swing-model lip";
  const auto r = cli("atlas " + kStairs + kPose + swing +
                     " --directions 4 --speeds 1.0:1.4:0.4 --no-images -q --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const json a = json::parse(slurp(out + "/atlas.json"));
  const json& push = a["pushes"][0];
  ASSERT_EQ(push["speed"], 1.0);
  ASSERT_TRUE(push.contains("swing"));
  EXPECT_EQ(push["swing"]["model"], "lip");
  const auto rr = cli("run " + kStairs + kPose + " --vel 1.0,0,0" + swing +
                      " --no-images -q --out " + dir_ + "/run");
  ASSERT_EQ(rr.code, 0) << rr.err;
  const json m = json::parse(slurp(dir_ + "/run/footholds.json"));
  EXPECT_EQ(m["capture"]["swing"], push["swing"]);
  EXPECT_EQ(m["capture"]["chosen"], push["chosen"]);
  ASSERT_EQ(m["capture"]["candidates"].size(), push["candidates"].size());
  for (std::size_t i = 0; i < push["candidates"].size(); ++i) {
    json c = push["candidates"][i];
    EXPECT_DOUBLE_EQ(c["swing_time"].get<double>(), 0.3);
    EXPECT_EQ(c, m["capture"]["candidates"][i]);
  }
  // The swing changes what the atlas catches: the pushes' candidates differ from no swing.
  const auto r0 = cli("atlas " + kStairs + kPose +
                      " --directions 4 --speeds 1.0:1.4:0.4 --no-images -q --out " + dir_ + "/a0");
  ASSERT_EQ(r0.code, 0) << r0.err;
  const json a0 = json::parse(slurp(dir_ + "/a0/atlas.json"));
  EXPECT_FALSE(a0["pushes"][0].contains("swing"));
  EXPECT_NE(a0["pushes"][0]["candidates"], push["candidates"]);
}

TEST_F(AtlasCli, RealStairsEveryOutputAgrees) {
  const std::string out = dir_ + "/atlas";
  const auto r =
      cli("atlas " + kStairs + kPose + " --directions 12 --speeds 0.6:1.8:0.4 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("footholds: atlas: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one summary line: " << r.err;
  const json a = json::parse(slurp(out + "/atlas.json"));
  EXPECT_EQ(a["schema"], "footholds.atlas/1");
  ASSERT_EQ(a["speeds"].size(), 4u);
  ASSERT_EQ(a["directions"].size(), 12u);
  ASSERT_EQ(a["pushes"].size(), 48u);
  EXPECT_EQ(a["directions"][3]["direction"], json::array({0.0, 1.0}));  // a quarter turn, exact

  // Direction 0 and 3 at 1.0 m/s are the runs of those velocities, candidate for candidate.
  for (const auto& [index, vel] :
       {std::make_pair(0, std::string("1.0,0,0")), std::make_pair(3, std::string("0,1.0,0"))}) {
    const std::string run_out = dir_ + "/run" + std::to_string(index);
    const auto rr =
        cli("run " + kStairs + kPose + " --vel " + vel + " --no-images -q --out " + run_out);
    ASSERT_EQ(rr.code, 0) << rr.err;
    const json m = json::parse(slurp(run_out + "/footholds.json"));
    const json& push = a["pushes"][static_cast<std::size_t>(index * 4 + 1)];
    ASSERT_EQ(push["speed"], 1.0);
    ASSERT_EQ(push["direction_index"], index);
    EXPECT_EQ(m["terrain"], a["directions"][static_cast<std::size_t>(index)]["terrain"]);
    EXPECT_EQ(m["capture"]["candidates"], push["candidates"]) << "direction " << index;
    EXPECT_EQ(m["capture"]["straight_path"], push["straight_path"]);
  }

  // The raster layers against the pushes' feasible footholds.
  const json h = json::parse(slurp(out + "/raster.json"));
  EXPECT_EQ(h["schema"], "footholds.raster/1");
  const int w = h["width"], ht = h["height"];
  const double res = h["resolution"], ox = h["origin"][0], oy = h["origin"][1];
  EXPECT_EQ(res, 0.02);
  EXPECT_EQ(w, ht);
  EXPECT_NEAR(ox + 0.5 * w * res, 1.6, 1e-9);  // the CoM at the centre of the middle cell
  auto layer = [&](const char* name) {
    const cv::Mat m =
        cv::imread(out + "/" + std::string(h["layers"][name]["file"]), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(m.type(), CV_16UC1) << name;
    EXPECT_EQ(m.cols, w);
    EXPECT_EQ(m.rows, ht);
    return m;
  };
  const cv::Mat vmax = layer("max_speed"), vmin = layer("min_speed"), ndir = layer("directions");
  const double smax = h["layers"]["max_speed"]["scale"], omax = h["layers"]["max_speed"]["offset"];
  std::map<std::pair<int, int>, std::pair<double, double>> speeds;  // (col, image row)
  std::map<std::pair<int, int>, std::set<int>> dirs;
  int feasible = 0;
  for (const json& p : a["pushes"])
    for (const json& c : p["candidates"]) {
      if (!c["feasible"].get<bool>()) continue;
      ++feasible;
      const int col = static_cast<int>(std::floor((c["world"][0].get<double>() - ox) / res));
      const int row = static_cast<int>(std::floor((c["world"][1].get<double>() - oy) / res));
      const std::pair<int, int> key{col, ht - 1 - row};
      const double v = p["speed"];
      auto it = speeds.emplace(key, std::make_pair(v, v)).first;
      it->second.first = std::min(it->second.first, v);
      it->second.second = std::max(it->second.second, v);
      dirs[key].insert(p["direction_index"].get<int>());
    }
  ASSERT_GT(feasible, 50);
  int cells = 0;
  for (int v = 0; v < ht; ++v)
    for (int u = 0; u < w; ++u) {
      const auto it = speeds.find({u, v});
      const unsigned px = vmax.at<unsigned short>(v, u);
      ASSERT_EQ(px != 0, it != speeds.end()) << u << ", " << v;
      if (it == speeds.end()) continue;
      ++cells;
      EXPECT_NEAR(omax + smax * px, it->second.second, 0.5 * smax);
      EXPECT_NEAR(omax + smax * vmin.at<unsigned short>(v, u), it->second.first, 0.5 * smax);
      EXPECT_EQ(ndir.at<unsigned short>(v, u), dirs[std::make_pair(u, v)].size());
    }
  EXPECT_GT(cells, 30);

  // The PLY point set: every feasible foothold, read by the project's own loader.
  const footholds::perception::LoadedInput ply =
      footholds::perception::loadInput(out + "/atlas.ply");
  EXPECT_EQ(ply.points, static_cast<std::size_t>(feasible));
  EXPECT_EQ(a["point_set"]["points"], feasible);

  // The images, at the report size, with what they show.
  for (const char* img : {"atlas.png", "polar.png"}) {
    const cv::Mat m = cv::imread(out + "/" + img, cv::IMREAD_COLOR);
    ASSERT_FALSE(m.empty()) << img;
    EXPECT_EQ(m.cols, 1280);
    EXPECT_EQ(m.rows, 720);
  }
  const cv::Mat polar = cv::imread(out + "/polar.png", cv::IMREAD_COLOR);
  int red = 0;
  for (int v = 0; v < polar.rows; ++v)
    for (int u = 0; u < polar.cols; ++u)
      red += polar.at<cv::Vec3b>(v, u) == cv::Vec3b(0, 0, 255) ? 1 : 0;
  EXPECT_GT(red, 100);
  EXPECT_EQ(a["report"]["images"], true);
}

TEST_F(AtlasCli, NoImagesAndADirectionList) {
  const std::string out = dir_ + "/atlas";
  const auto r = cli("atlas " + kStairs + kPose +
                     " --direction-list '1,0;0,-2' --speeds 1.1 --no-images --raster-resolution "
                     "0.05 --vz 0.1 -q --out " +
                     out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_FALSE(exists(out + "/atlas.png"));
  EXPECT_FALSE(exists(out + "/polar.png"));
  const json a = json::parse(slurp(out + "/atlas.json"));
  EXPECT_EQ(a["directions"][1]["direction"], json::array({0.0, -1.0}));
  EXPECT_EQ(a["pushes"][0]["state"]["vz"], 0.1);
  EXPECT_EQ(json::parse(slurp(out + "/raster.json"))["resolution"], 0.05);
  EXPECT_EQ(a["report"]["images"], false);
}

TEST_F(AtlasCli, BadInputIsOneLineAndNoOutput) {
  const std::string out = dir_ + "/atlas";
  struct Case {
    std::string args;
    int code;
    std::string fragment;
  };
  for (const Case& c : std::vector<Case>{
           {kStairs + kPose + " --speeds 0:1:0.5", 2, "--speeds"},
           {kStairs + kPose + " --speeds 1:0.5:0.1", 2, "MAX must be at least MIN"},
           {kStairs + kPose + " --speeds fast", 2, "MIN:MAX:STEP"},
           {kStairs + kPose + " --speeds 1 --directions 0", 2, "--directions"},
           {kStairs + kPose + " --speeds 1 --direction-list '1,0;2,0'", 2, "repeats"},
           {kStairs + kPose + " --speeds 1 --direction-list '0,0'", 2, "is zero"},
           {kStairs + kPose + " --speeds 1 --direction-list ''", 2, "--direction-list takes"},
           {kStairs + kPose + " --speeds 1:1e300:1e-300", 2, "infinitely many"},
           {kStairs + kPose + " --speeds 1:1e300:1e-3", 2, "at most 1000 speeds"},
           {kStairs + kPose + " --speeds 1 --directions 4 --direction-list '1,0'", 2, "excludes"},
           {kStairs + kPose + " --speeds 1 --raster-resolution 0", 2, "--raster-resolution"},
           {kStairs + " --com 1.6,0.85,nan --speeds 1", 2, "--com"},
           {kStairs + kPose, 2, "--speeds"},
           {dir_ + "/missing.pcd" + kPose + " --speeds 1", 3, "missing.pcd"},
       }) {
    const auto r = cli("atlas " + c.args + " --out " + out);
    EXPECT_EQ(r.code, c.code) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("footholds: error: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_TRUE(absentOrEmpty(out)) << c.args;
  }
}

}  // namespace
