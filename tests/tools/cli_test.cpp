// Integration tests of the footholds binary: exit codes, one-line errors, outputs.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace {

using footholds::testing::absentOrEmpty;
using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;

using nlohmann::json;

using Outcome = footholds::testing::CliRun;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds_cli_"); }
  void TearDown() override { removeTree(dir_); }

  Outcome run(const std::string& args) { return runFootholds(args, dir_); }

  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  /// An error run: the documented code, nothing on stdout, one stderr line naming `what`.
  void expectError(const Outcome& r, int code, const std::string& what) {
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(r.err.rfind("footholds: error: ", 0), 0u) << r.err;
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  }

  std::string dir_;
  const std::string sample_ =
      std::string(FOOTHOLDS_SOURCE_DIR) + "/datasets/capture/fig9_uneven.json";
};

constexpr double g = 9.81;

TEST_F(Cli, SampleProblemMatchesTheClosedForms) {
  const Outcome r = run("capture " + sample_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["schema"], "footholds.capture/1");
  EXPECT_EQ(d["method"], "exact");
  // Fig. 9 state (1.0, 0.8), (1.0, -0.4); the straight path lands on the tread at z = 0.08:
  // paper eq. (11).
  const double k = -0.4, x0 = 1.0, z0 = 0.8, vx = 1.0;
  const double xi =
      x0 + k * vx * vx / (2 * g) + vx * std::sqrt((z0 - 0.08) / g + std::pow(k * vx / (2 * g), 2));
  EXPECT_NEAR(d["straight_path"]["x"].get<double>(), xi, 1e-9);
  EXPECT_DOUBLE_EQ(d["straight_path"]["z"].get<double>(), 0.08);
  // Each candidate's a is Algorithm 2's closed form (CAPTURE_MATH.md).
  int feasible = 0;
  for (const json& c : d["candidates"]) {
    const double D = c["x"].get<double>() - x0;
    const double H = z0 + k * D - c["z"].get<double>();
    const double a = (2 * H / (D * D)) * (vx * vx * H / (g * D * D) - 1);
    EXPECT_NEAR(c["a"].get<double>(), a, 1e-9 * std::max(1.0, std::fabs(a)));
    EXPECT_NEAR(c["com_height"].get<double>(), a * D * D + H, 1e-9);
    feasible += c["feasible"].get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(d["summary"]["candidates"], d["candidates"].size());
  EXPECT_EQ(d["summary"]["feasible"], feasible);
  EXPECT_GT(feasible, 0);
  EXPECT_LT(feasible, static_cast<int>(d["candidates"].size()));
}

TEST_F(Cli, ShootingMethodAddsIterations) {
  const Outcome r = run("capture " + sample_ + " --method shooting");
  ASSERT_EQ(r.code, 0) << r.err;
  const json d = json::parse(r.out);
  EXPECT_EQ(d["method"], "shooting");
  ASSERT_FALSE(d["candidates"].empty());
  for (const json& c : d["candidates"]) EXPECT_GT(c["iterations"].get<int>(), 0);
  EXPECT_TRUE(d.contains("shooting"));
}

TEST_F(Cli, CurvatureAndTarget) {
  Outcome r = run("capture " + sample_ + " --curvature 2.0");
  ASSERT_EQ(r.code, 0) << r.err;
  json d = json::parse(r.out);
  ASSERT_TRUE(d["capture_point"].is_object());
  // The capture point of a = 2 is a point where Algorithm 2 gives a = 2 back.
  const double x0 = 1.0, z0 = 0.8, k = -0.4;
  const double D = d["capture_point"]["x"].get<double>() - x0;
  const double H = z0 + k * D - d["capture_point"]["z"].get<double>();
  EXPECT_NEAR((2 * H / (D * D)) * (H / (g * D * D) - 1), 2.0, 1e-9);

  r = run("capture " + sample_ + " --target 1.24,0.08");
  ASSERT_EQ(r.code, 0) << r.err;
  d = json::parse(r.out);
  const double Dt = 0.24, Ht = z0 + k * Dt - 0.08;
  EXPECT_NEAR(d["target"]["a"].get<double>(), (2 * Ht / (Dt * Dt)) * (Ht / (g * Dt * Dt) - 1),
              1e-9);
  r = run("capture " + sample_ + " --target 1.24,0.9");  // above the CoM: nothing captures
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(json::parse(r.out)["target"]["a"].is_null());
}

TEST_F(Cli, OutputFileAppearsWhole) {
  const std::string out = dir_ + "/result.json";
  const Outcome r = run("capture " + sample_ + " --output " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(json::parse(slurp(out))["schema"], "footholds.capture/1");
  const Outcome bad = run("capture " + sample_ + " --output " + dir_ + "/no/such/dir/r.json");
  expectError(bad, 3, "cannot write");
  EXPECT_NE(::access((dir_ + "/no").c_str(), F_OK), 0);
}

TEST_F(Cli, CaptureTakesOutAndPrintsItsSummary) {
  const std::string out = dir_ + "/r.json";
  const Outcome r = run("capture " + sample_ + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  const json d = json::parse(slurp(out));
  const std::string line = "footholds: capture: exact, " +
                           std::to_string(d["summary"]["candidates"].get<int>()) + " candidates, " +
                           std::to_string(d["summary"]["feasible"].get<int>()) + " feasible -> " +
                           out + "\n";
  EXPECT_EQ(r.err, line);
  const Outcome q = run("capture " + sample_ + " -q");
  ASSERT_EQ(q.code, 0);
  EXPECT_EQ(q.err, "");
  EXPECT_EQ(json::parse(q.out)["summary"], d["summary"]);
}

TEST_F(Cli, InputErrorsExit3) {
  expectError(run("capture " + dir_ + "/missing.json"), 3, "missing.json");
  expectError(run("capture " + write("bad.json", "{\"state\": [")), 3, "malformed JSON");
  expectError(run("capture " + dir_), 3, "is a directory");
  expectError(run("capture " + write("empty.json", "")), 3, "malformed JSON");
}

TEST_F(Cli, UsageErrorsExit2) {
  const std::string base = R"({"state": {"x": 0, "z": 1, "vx": 1, "vz": 0},
                               "terrain": [[[-1, 0], [2, 0]]])";
  expectError(run("capture " + write("r.json", base + R"(, "resolution": -0.01})")), 2,
              "resolution must be a positive number");
  expectError(run("capture " + write("m.json", base + "}") + " --method euler"), 2,
              "unknown method 'euler'");
  expectError(
      run("capture " + write("l.json", base + R"(, "limits": {"leg_length": [1.4, 0.2]}})")), 2,
      "limits.leg_length has min 1.4 > max 0.2");
  expectError(run("capture " + sample_ + " --bogus"), 2, "--bogus");
  expectError(run("capture"), 2, "problem");
  expectError(run("capture " + sample_ + " --target 1.0"), 2, "--target expects X,Z");
  expectError(run("capture " + sample_ + " --target 1,2 --curvature 1"), 2, "excludes");
  expectError(run("capture " + sample_ + " --curvature abc"), 2, "curvature");
  expectError(run(""), 2, "subcommand");
}

const std::string kReal = FOOTHOLDS_REAL_DATA;
const std::string kStairs = kReal + "/ori_entrance_stairs_06.pcd";
const std::string kStairsArgs =
    " --com 1.6,0.85,1.5 --vel 1,0,0 --sensor-origin -0.029,-0.006,0.988";

TEST_F(Cli, SliceRealStairs) {
  const std::string out = dir_ + "/profile.json";
  const Outcome r = run("slice " + kStairs + kStairsArgs + " --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  // One summary line on stderr, nothing on stdout.
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(r.err.rfind("footholds: slice: 107772 points", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1);
  const json d = json::parse(slurp(out));
  EXPECT_EQ(d["schema"], "footholds.profile/1");
  EXPECT_EQ(d["push_plane"]["com"], json::array({1.6, 0.85, 1.5}));
  EXPECT_EQ(d["push_plane"]["direction"], json::array({1.0, 0.0, 0.0}));
  EXPECT_EQ(d["input"]["points"], 107772);
  EXPECT_TRUE(d["input"]["ray_casting"].get<bool>());
  ASSERT_FALSE(d["runs"].empty());
  double last = -1e9;
  for (const json& run : d["runs"])
    for (const json& p : run) {
      EXPECT_GT(p[0].get<double>(), last);  // increasing s
      last = p[0].get<double>();
    }
  EXPECT_TRUE(run("slice " + kStairs + kStairsArgs + " --out " + out + " --quiet").err.empty());
}

TEST_F(Cli, ASwingMovesEveryFootholdToItsTouchdownState) {
  // The stairs pushed at 1.2 m/s with a 0.3 s swing: every candidate's capture path starts
  // from the same touchdown state, the CoM ahead of and below where it was pushed.
  const Outcome r =
      run("run " + kStairs + kStairsArgs + " --swing-time 0.3 --no-images --out " + dir_ + "/s -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(slurp(dir_ + "/s/footholds.json"));
  const json& c = m["capture"];
  ASSERT_TRUE(c.contains("swing"));
  EXPECT_EQ(c["swing"]["model"], "pendulum");
  EXPECT_DOUBLE_EQ(c["swing"]["time"].get<double>(), 0.3);
  const json& td = c["swing"]["touchdown"];
  EXPECT_GT(td["x"].get<double>(), 0.2);  // it fell forwards ...
  EXPECT_LT(td["z"].get<double>(), 1.5);  // ... and down
  ASSERT_FALSE(c["candidates"].empty());
  for (const json& k : c["candidates"]) {
    EXPECT_DOUBLE_EQ(k["swing_time"].get<double>(), 0.3);
    EXPECT_EQ(k["touchdown"], td);
  }
  EXPECT_FALSE(c["straight_path"].is_null());
  // The chosen step: feasible, and the closest such to the robot.
  if (c["summary"]["feasible"].get<int>() > 0) {
    const json& ch = c["chosen"];
    const json& k = c["candidates"][ch["index"].get<std::size_t>()];
    EXPECT_TRUE(k["feasible"].get<bool>());
    for (const json& o : c["candidates"])
      if (o["feasible"].get<bool>())
        EXPECT_GE(std::fabs(o["x"].get<double>()), std::fabs(ch["x"].get<double>()));
    EXPECT_GT(c["most_robust"]["margin"].get<double>(), 0.0);
  }
  // Without a swing: the document as before, no swing fields.
  ASSERT_EQ(run("run " + kStairs + kStairsArgs + " --no-images --out " + dir_ + "/n -q").code, 0);
  const json n = json::parse(slurp(dir_ + "/n/footholds.json"));
  EXPECT_FALSE(n["capture"].contains("swing"));
  EXPECT_FALSE(n["capture"]["candidates"][0].contains("swing_time"));
  // Bad swing flags: one line, exit 2, naming the flag.
  const std::string base = "run " + kStairs + kStairsArgs + " --no-images --out " + dir_ + "/e ";
  expectError(run(base + "--swing-time -1"), 2, "--swing-time");
  expectError(run(base + "--swing-time 0.3 --swing-max-speed 2"), 2, "--swing-max-speed");
  expectError(run(base + "--swing-max-speed 0"), 2, "--swing-max-speed");
  expectError(run(base + "--stance 1.6,0.85,0.6"), 2, "--stance");
  expectError(run(base + "--swing-time 0.3 --swing-model spring"), 2, "--swing-model");
  expectError(run(base + "--swing-time 0.3 --stance 1.6,0.85,2.0"), 2, "above the stance foot");
  EXPECT_TRUE(absentOrEmpty(dir_ + "/e"));
}

TEST_F(Cli, BagFlagsOnACloudThatIsNotABag) {
  for (const char* flag : {"--topic /points", "--time 1.0"}) {
    const Outcome r = run("run " + kStairs + kStairsArgs + " " + flag + " --out " + dir_ + "/o");
    expectError(r, 2, std::string(flag).substr(0, std::string(flag).find(' ')));
  }
  const Outcome h = run("run --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find(".bag"), std::string::npos) << h.out;
  // Vector flags show their form.
  for (const char* form : {"--com X,Y,Z", "--vel VX,VY,VZ", "--sensor-origin X,Y,Z",
                           "--direction DX,DY", "--pose X,Y,Z,QX,QY,QZ,QW", "--up X,Y,Z"})
    EXPECT_NE(h.out.find(form), std::string::npos) << form << " in\n" << h.out;
}

TEST_F(Cli, SavedOctomapSlicesTheSame) {
  const std::string bt = dir_ + "/map.bt";
  ASSERT_EQ(run("slice " + kStairs + kStairsArgs + " --out " + dir_ + "/a.json --save-octomap " +
                bt + " -q")
                .code,
            0);
  const Outcome r =
      run("slice " + bt + " --com 1.6,0.85,1.5 --vel 1,0,0 --out " + dir_ + "/b.json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const json a = json::parse(slurp(dir_ + "/a.json")), b = json::parse(slurp(dir_ + "/b.json"));
  EXPECT_EQ(b["input"]["format"], "bt");
  std::map<long, double> za;
  for (const json& run : a["runs"])
    for (const json& p : run) za[std::lround(p[0].get<double>() / 0.02)] = p[1].get<double>();
  // Beside a measured step the refined profile has the step instead of bin samples.
  std::vector<double> steps;
  for (const json& list : a["steps"])
    for (const json& st : list) steps.push_back(st["s"].get<double>());
  int same = 0, n = 0;
  for (const json& run : b["runs"])
    for (const json& p : run) {
      bool beside = false;
      for (double s : steps) beside = beside || std::fabs(p[0].get<double>() - s) < 0.03;
      if (beside) continue;
      ++n;
      auto it = za.find(std::lround(p[0].get<double>() / 0.02));
      // From the map alone the height is the voxel centre, not refined by the points.
      if (it != za.end() && std::fabs(it->second - p[1].get<double>()) <= 0.011) ++same;
    }
  EXPECT_GT(n, 100);
  EXPECT_GE(same, n * 9 / 10);
}

TEST_F(Cli, SavedOctomapRoundTripsQuietlyInBothFormats) {
  for (const char* ext : {"bt", "ot"}) {
    const std::string map = dir_ + "/map." + ext;
    const Outcome w = run("slice " + kStairs + kStairsArgs + " --out " + dir_ +
                          "/a.json --save-octomap " + map + " -q");
    ASSERT_EQ(w.code, 0) << w.err;
    EXPECT_EQ(w.out, "") << ext;  // no library chatter with --quiet
    EXPECT_EQ(w.err, "") << ext;
    const Outcome r =
        run("slice " + map + " --com 1.6,0.85,1.5 --vel 1,0,0 --out " + dir_ + "/b.json -q");
    ASSERT_EQ(r.code, 0) << ext << ": " << r.err;
    const json b = json::parse(slurp(dir_ + "/b.json"));
    EXPECT_EQ(b["input"]["format"], ext);
    EXPECT_GT(b["runs"].size(), 0u) << ext;
  }
}

TEST_F(Cli, LidarGroundBetweenTheRingsThroughEveryDocument) {
  // A fine 128-beam lidar 0.7 m up, 4.5 m behind the CoM: its rings 10-20 cm apart, the rays
  // to each next ring 1-2 cm over the gap. slice -> terrain -> run all carry the inferred
  // ground; off, the same gaps stay.
  const std::string pcd = dir_ + "/lidar.pcd";
  ASSERT_EQ(std::system((std::string(FOOTHOLDS_SCENE) +
                         " flat --lidar 128 --lidar-fov -20 5 --lidar-z 0.7 --lidar-x -4.5 --out " +
                         pcd + " 2>/dev/null")
                            .c_str()),
            0);
  const std::string args = pcd + " --com 0,0,1 --vel 1.3,0,0 --sensor-origin -4.5,0,0.7";
  ASSERT_EQ(run("slice " + args + " --out " + dir_ + "/p.json -q").code, 0);
  const json p = json::parse(slurp(dir_ + "/p.json"));
  ASSERT_TRUE(p.contains("inferred"));
  ASSERT_EQ(p["inferred"].size(), p["runs"].size());
  int spans = 0;
  for (std::size_t r = 0; r < p["runs"].size(); ++r)
    for (const json& sp : p["inferred"][r]) {
      ++spans;
      const double s0 = sp["s0"].get<double>(), s1 = sp["s1"].get<double>();
      EXPECT_LT(s0, s1);
      EXPECT_GE(s0, p["runs"][r].front()[0].get<double>());
      EXPECT_LE(s1, p["runs"][r].back()[0].get<double>());
      EXPECT_GE(sp["height"].get<double>(), 0.0);
      EXPECT_LE(sp["height"].get<double>(), 0.03);  // slice.bridge_height
    }
  EXPECT_GT(spans, 2);
  EXPECT_EQ(p["input"]["bridge"]["bridged"].get<int>(), spans);
  // The terrain document keeps them.
  ASSERT_EQ(run("terrain " + dir_ + "/p.json --out " + dir_ + "/t.json -q").code, 0);
  const json t = json::parse(slurp(dir_ + "/t.json"));
  ASSERT_TRUE(t.contains("inferred"));
  EXPECT_EQ(t["inferred"].size(), static_cast<std::size_t>(spans));
  ASSERT_EQ(t["vertex_height_uncertainty"].size(), t["terrain"].size());
  // The run: spans on the map, each candidate flagged where it stands on one.
  ASSERT_EQ(run("run " + args + " --out " + dir_ + "/o -q").code, 0);
  const json m = json::parse(slurp(dir_ + "/o/footholds.json"));
  EXPECT_EQ(m["inferred"], t["inferred"]);
  int on = 0, feasible_on = 0;
  for (const json& c : m["capture"]["candidates"]) {
    const double x = c["x"].get<double>();
    bool inside = false;
    for (const json& sp : m["inferred"])
      inside = inside || (sp["polyline"] == c["polyline"] && x > sp["s0"].get<double>() &&
                          x < sp["s1"].get<double>());
    EXPECT_EQ(c["inferred"].get<bool>(), inside) << x;
    on += inside ? 1 : 0;
    feasible_on += inside && c["feasible"].get<bool>() ? 1 : 0;
  }
  EXPECT_GT(on, 0);
  EXPECT_GT(feasible_on, 0);
  EXPECT_TRUE(exists(dir_ + "/o/report.png"));
  // Off: the same cloud in pieces, nothing inferred.
  write("off.yaml", "slice:\n  bridge_height: 0\n");
  ASSERT_EQ(
      run("slice " + args + " --config " + dir_ + "/off.yaml --out " + dir_ + "/q.json -q").code,
      0);
  const json q = json::parse(slurp(dir_ + "/q.json"));
  EXPECT_FALSE(q.contains("inferred"));
  EXPECT_EQ(q["runs"].size(), p["runs"].size() + static_cast<std::size_t>(spans));
}

TEST_F(Cli, SceneGeneratorToSlice) {
  // The generator's cloud, sliced through the CLI, matches its exact profile.
  const std::string pcd = dir_ + "/ramp.pcd", truth = dir_ + "/ramp.json";
  const int gen = std::system((std::string(FOOTHOLDS_SCENE) + " ramp --yaw 70 --out " + pcd +
                               " --truth " + truth + " 2>/dev/null")
                                  .c_str());
  ASSERT_EQ(gen, 0);
  const json t = json::parse(slurp(truth));
  auto csv = [](const json& a) {
    std::string s;
    for (const json& v : a) s += (s.empty() ? "" : ",") + std::to_string(v.get<double>());
    return s;
  };
  const json dir = {t["direction"][0], t["direction"][1], 0.0};
  const Outcome r =
      run("slice " + pcd + " --com " + csv(t["com"]) + " --vel " + csv(dir) + " --sensor-origin " +
          csv(t["sensor_origin"]) + " --out " + dir_ + "/p.json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::map<long, double> exact;
  for (const json& p : t["profile"])
    if (!p[1].is_null()) exact[std::lround(p[0].get<double>() * 100)] = p[1].get<double>();
  int n = 0;
  const json profile = json::parse(slurp(dir_ + "/p.json"));
  for (const json& run : profile["runs"])
    for (const json& p : run) {
      const double s = p[0].get<double>();
      if (std::fabs(s - 1.0) < 0.05 || std::fabs(s - 2.5) < 0.05) continue;  // ramp kinks
      EXPECT_NEAR(p[1].get<double>(), exact.at(std::lround(s * 100)), 0.032) << s;
      ++n;
    }
  EXPECT_GT(n, 60);
}

TEST_F(Cli, SliceErrors) {
  const std::string out = dir_ + "/never.json";
  expectError(run("slice " + dir_ + "/missing.pcd --com 0,0,1 --vel 1,0,0 --out " + out), 3,
              "missing.pcd");
  expectError(run("slice " + kStairs + " --com 1.6,0.85,1.5 --vel 0,0,-1 --out " + out), 2,
              "--direction");
  expectError(run("slice " + kStairs + " --com 1.6,0.85 --vel 1,0,0 --out " + out), 2,
              "--com expects X,Y,Z");
  expectError(run("slice " + kStairs + " --com 1.6,0.85,1.5 --vel 1,0,nan --out " + out), 2,
              "--vel");
  expectError(
      run("slice " + write("g.pcd", "garbage\x01\x02") + " --com 0,0,1 --vel 1,0,0 --out " + out),
      3, "not a PCD file");
  expectError(run("slice " + kStairs + kStairsArgs + " --config " +
                  write("c.yaml", "slice: {half_widht: 0.1}\n") + " --out " + out),
              2, "slice.half_widht is not a known key");
  // The CoM far from any point: nothing to slice.
  expectError(run("slice " + kStairs + " --com 50,50,1 --vel 1,0,0 --out " + out), 3,
              "no point of the cloud lies near the push plane");
  expectError(run("slice " + kStairs + kStairsArgs + " --out " + dir_ + "/no/dir/p.json"), 3,
              "cannot write");
  EXPECT_NE(::access(out.c_str(), F_OK), 0) << "no output after a failed run";
}

TEST_F(Cli, TerrainFromAProfileFeedsCapture) {
  const std::string prof = dir_ + "/p.json", terr = dir_ + "/t.json";
  ASSERT_EQ(run("slice " + kStairs + kStairsArgs + " --out " + prof + " -q").code, 0);
  const Outcome r = run("terrain " + prof + " --tolerance 0.01 --out " + terr);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("footholds: terrain: ", 0), 0u) << r.err;
  const json t = json::parse(slurp(terr));
  EXPECT_EQ(t["schema"], "footholds.terrain/1");
  EXPECT_EQ(t["tolerance"], 0.01);
  EXPECT_LE(t["stats"]["max_deviation"].get<double>(), 0.01);
  EXPECT_LT(t["stats"]["vertices"].get<int>() * 4, t["stats"]["samples"].get<int>());
  // Every profile sample within the tolerance of the terrain, measured here.
  const json p = json::parse(slurp(prof));
  for (std::size_t i = 0; i < p["runs"].size(); ++i) {
    for (const json& q : p["runs"][i]) {
      double best = 1e9;
      const json& line = t["terrain"][i];
      for (std::size_t k = 0; k + 1 < line.size(); ++k) {
        const double ax = line[k][0], az = line[k][1], bx = line[k + 1][0], bz = line[k + 1][1];
        const double ex = bx - ax, ez = bz - az, l2 = ex * ex + ez * ez;
        const double qx = q[0], qz = q[1];
        const double u = l2 > 0 ? std::clamp(((qx - ax) * ex + (qz - az) * ez) / l2, 0.0, 1.0) : 0;
        best = std::min(best, std::hypot(qx - ax - u * ex, qz - az - u * ez));
      }
      EXPECT_LE(best, 0.01 + 1e-12);
    }
  }
  // The terrain pastes into a capture problem as it is.
  const json problem = {{"state", {{"x", 0.0}, {"z", 1.5}, {"vx", 1.0}, {"vz", 0.0}}},
                        {"terrain", t["terrain"]}};
  const Outcome c = run("capture " + write("problem.json", problem.dump()));
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_GT(json::parse(c.out)["summary"]["candidates"].get<int>(), 0);
}

TEST_F(Cli, TerrainErrors) {
  const std::string out = dir_ + "/never.json";
  expectError(run("terrain " + dir_ + "/none.json --out " + out), 3, "none.json");
  expectError(
      run("terrain " + write("n.json", R"({"runs": [[[0, 0], [0.1, null]]]})") + " --out " + out),
      3, "profile run 0 sample 1 is not finite");
  expectError(run("terrain " + write("w.json", R"({"schema": "footholds.terrain/1", "runs": []})") +
                  " --out " + out),
              3, "expected \"footholds.profile/1\"");
  expectError(run("terrain " + write("g.json", "{\"runs\": [") + " --out " + out), 3,
              "malformed JSON");
  expectError(
      run("terrain " + write("ok.json", R"({"runs": []})") + " --tolerance -1 --out " + out), 2,
      "--tolerance");
  EXPECT_NE(::access(out.c_str(), F_OK), 0);
}

TEST_F(Cli, HelpAndVersion) {
  Outcome r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("capture"), std::string::npos);
  r = run("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("footholds 0."), std::string::npos);
}

}  // namespace
