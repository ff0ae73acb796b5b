#include "pipeline/capture_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "pipeline/capture_json.h"
#include "pipeline/json_util.h"

namespace footholds::pipeline {
namespace {

const char* kMinimal = R"({"state": {"x": 0, "z": 1, "vx": 1, "vz": 0},
                           "terrain": [[[-1, 0], [2, 0]]]})";

std::string withField(const std::string& field) {
  return std::string(R"({"state": {"x": 0, "z": 1, "vx": 1, "vz": 0},
                        "terrain": [[[-1, 0], [2, 0]]], )") +
         field + "}";
}

void expectError(const std::string& text, ErrorKind kind, const std::string& fragment) {
  try {
    parseCaptureProblem(text, "p.json");
    FAIL() << "expected an error for " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("p.json: ", 0), 0u) << e.what();
  }
}

TEST(CaptureProblem, DefaultsAndParsing) {
  const CaptureProblem p = parseCaptureProblem(kMinimal, "p.json");
  EXPECT_DOUBLE_EQ(p.options.gravity, 9.81);
  EXPECT_DOUBLE_EQ(p.options.resolution, 0.01);
  EXPECT_EQ(p.options.method, capture::Method::kExact);
  EXPECT_FALSE(p.options.limits.com_height);
  ASSERT_EQ(p.terrain.size(), 1u);
  EXPECT_DOUBLE_EQ(p.terrain[0][1].x, 2.0);
  EXPECT_DOUBLE_EQ(p.state.z, 1.0);
}

TEST(CaptureProblem, LimitsWithOpenEndsAndNulls) {
  const CaptureProblem p = parseCaptureProblem(
      withField(R"("limits": {"com_height": [0.6, null], "friction": null, "max_slope": 20})"),
      "p.json");
  ASSERT_TRUE(p.options.limits.com_height);
  EXPECT_DOUBLE_EQ(p.options.limits.com_height->lo, 0.6);
  EXPECT_EQ(p.options.limits.com_height->hi, capture::kInf);
  EXPECT_FALSE(p.options.limits.friction);
  EXPECT_DOUBLE_EQ(*p.options.limits.max_slope, 20.0);
}

TEST(CaptureProblem, MalformedInputIsAnInputError) {
  expectError("{\"state\": ", ErrorKind::kInput, "malformed JSON");
  expectError("[1, 2]", ErrorKind::kInput, "must be a JSON object");
  expectError(R"({"terrain": []})", ErrorKind::kInput, "state is missing");
  expectError(R"({"state": {"x": 0, "z": 1, "vx": 1}, "terrain": []})", ErrorKind::kInput,
              "state.vz is missing");
  expectError(R"({"state": {"x": "0", "z": 1, "vx": 1, "vz": 0}, "terrain": []})",
              ErrorKind::kInput, "state.x must be a number");
  expectError(R"({"state": {"x": 0, "z": 1, "vx": 1, "vz": 0}, "terrain": [[[0, 0, 1]]]})",
              ErrorKind::kInput, "terrain[0][0] must be [x, z]");
}

TEST(CaptureProblem, InvalidValuesAreUsageErrors) {
  expectError(withField(R"("resolution": -0.01)"), ErrorKind::kUsage,
              "resolution must be a positive number (got -0.01)");
  expectError(withField(R"("limits": {"com_height": [1.1, 0.6]})"), ErrorKind::kUsage,
              "limits.com_height has min 1.1 > max 0.6");
  expectError(withField(R"("method": "euler")"), ErrorKind::kUsage, "unknown method 'euler'");
  expectError(withField(R"("resolutoin": 0.01)"), ErrorKind::kUsage,
              "resolutoin is not a known key");
  expectError(withField(R"("limits": {"frction": 0.5})"), ErrorKind::kUsage,
              "limits.frction is not a known key");
  expectError(withField(R"("shooting": {"dt": 0})"), ErrorKind::kUsage, "shooting.dt");
  expectError(withField(R"("shooting": {"max_iterations": 2.5})"), ErrorKind::kUsage,
              "shooting.max_iterations must be a whole number");
  expectError(withField(R"("gravity": -9.81)"), ErrorKind::kUsage, "gravity");
  expectError(R"({"state": {"x": 0, "z": 1, "vx": 1, "vz": 0}, "terrain": [[[0, 0]]]})",
              ErrorKind::kUsage, "terrain[0] has 1 vertex(es)");
  expectError(withField(R"("vertex_height_uncertainty": [[0.1]])"), ErrorKind::kUsage,
              "vertex_height_uncertainty[0] has 1 value(s) for 2 vertices");
  expectError(withField(R"("vertex_height_uncertainty": [[0.1, -1]])"), ErrorKind::kUsage,
              "vertex_height_uncertainty[0] holds a value outside [0, 1000] m");
  expectError(withField(R"("vertex_height_uncertainty": 3)"), ErrorKind::kInput,
              "vertex_height_uncertainty must be a list of lists");
}

TEST(CaptureProblem, HeightUncertaintyIsReadAndRaisesTheClearance) {
  const CaptureProblem p =
      parseCaptureProblem(withField(R"("vertex_height_uncertainty": [[0.25, 0.25]],
                                       "limits": {"clearance": 0.6})"),
                          "p.json");
  ASSERT_EQ(p.vertex_height_uncertainty.size(), 1u);
  EXPECT_DOUBLE_EQ(p.vertex_height_uncertainty[0][1], 0.25);
  CaptureProblem q = p;
  q.vertex_height_uncertainty.clear();
  int differ = 0;
  const auto a = solveCaptureProblem(p, {}).candidates, b = solveCaptureProblem(q, {}).candidates;
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i].violations & ~a[i].violations, 0u);  // only more is flagged, never less
    differ += a[i].violations != b[i].violations ? 1 : 0;
  }
  EXPECT_GT(differ, 0);
}

TEST(CaptureProblem, ASwingBlockIsReadAndEveryCandidateLandsAfterItsOwnTime) {
  const CaptureProblem p =
      parseCaptureProblem(withField(R"("swing": {"stance": [0, 0], "model": "lip", "min_time": 0.1,
                             "max_speed": 4, "height": 0.12, "clearance": 0.03})"),
                          "p.json");
  const capture::SwingOptions& w = p.options.swing;
  ASSERT_TRUE(w.enabled);
  EXPECT_EQ(w.model, capture::SwingModel::kLip);
  EXPECT_DOUBLE_EQ(*w.max_speed, 4.0);
  EXPECT_FALSE(w.time);
  EXPECT_DOUBLE_EQ(w.height, 0.12);
  const CaptureReport rep = solveCaptureProblem(p, {});
  ASSERT_TRUE(rep.swing);
  EXPECT_FALSE(rep.straight_path);  // each step its own time: no single straight path
  const nlohmann::json doc = nlohmann::json::parse(captureResultJson(p, {}, rep));
  EXPECT_EQ(doc["swing"]["model"], "lip");
  EXPECT_DOUBLE_EQ(doc["swing"]["vertical_velocity_dropped"].get<double>(), 0.0);
  ASSERT_FALSE(doc["candidates"].empty());
  for (const nlohmann::json& c : doc["candidates"])
    EXPECT_DOUBLE_EQ(c["swing_time"].get<double>(), 0.1 + std::fabs(c["x"].get<double>()) / 4.0);
  // Bad blocks name the field.
  expectError(withField(R"("swing": {"time": 0.2, "max_speed": 3})"), ErrorKind::kUsage,
              "swing.time or swing.max_speed");
  expectError(withField(R"("swing": {"time": 0.2, "model": "spring"})"), ErrorKind::kUsage,
              "swing.model");
  expectError(withField(R"("swing": {"time": 0.2, "stnace": [0, 0]})"), ErrorKind::kUsage,
              "swing.stnace is not a known key");
  expectError(withField(R"("swing": {"time": 0.2, "stance": [0]})"), ErrorKind::kInput,
              "swing.stance must be [x, z]");
}

TEST(CaptureResult, DocumentEchoesWhatWasUsed) {
  const CaptureProblem p = parseCaptureProblem(
      withField(R"("limits": {"com_height": [0.6, null], "leg_length": [0.0, 1.4]})"), "p.json");
  CaptureRequest req;
  req.curvature = 0.0;
  req.target = capture::Point2{0.3, 0.0};
  const CaptureReport r = solveCaptureProblem(p, req);
  const nlohmann::json doc = nlohmann::json::parse(captureResultJson(p, req, r));
  EXPECT_EQ(doc["schema"], "footholds.capture/1");
  EXPECT_EQ(doc["method"], "exact");
  EXPECT_EQ(doc["limits"].size(), 2u);  // limits not checked are left out
  EXPECT_TRUE(doc["limits"]["com_height"][1].is_null());
  EXPECT_EQ(doc["candidates"].size(), r.candidates.size());
  EXPECT_EQ(doc["summary"]["candidates"], r.candidates.size());
  EXPECT_FALSE(doc.contains("shooting"));
  // --curvature 0 is the straight path.
  EXPECT_DOUBLE_EQ(doc["capture_point"]["x"].get<double>(),
                   doc["straight_path"]["x"].get<double>());
  EXPECT_TRUE(doc["target"]["a"].is_number());
  for (const auto& c : doc["candidates"]) {
    EXPECT_EQ(c["feasible"].get<bool>(), c["violations"].empty());
    EXPECT_FALSE(c.contains("iterations"));
  }
}

TEST(StreamedJson, WritesTheBytesOfTheWholeDocumentsDump) {
  // The array at several depths, empty, of scalars and of nested objects: the streamed text is
  // nlohmann's own dump(2) of the document with the array in place.
  std::vector<nlohmann::json> items;
  for (int i = 0; i < 5; ++i)
    items.push_back({{"x", 0.1 * i},
                     {"v", nlohmann::json::array({"edge", i})},
                     {"o", {{"k", i}}},
                     {"e", nlohmann::json::array()}});
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{5}}) {
    for (int depth = 0; depth < 3; ++depth) {
      nlohmann::json doc = {{"a", 1}, {"z", "last"}}, whole = doc;
      nlohmann::json* at = &doc;
      nlohmann::json* wat = &whole;
      for (int d = 0; d < depth; ++d) at = &(*at)["inner"], wat = &(*wat)["inner"];
      (*at)["list"] = kStreamedArray;
      (*wat)["list"] = nlohmann::json::array();
      for (std::size_t i = 0; i < n; ++i) (*wat)["list"].push_back(items[i]);
      for (int indent : {2, -1}) {
        std::ostringstream out;
        writeStreamedJson(
            out, doc, n, [&](std::size_t i) { return items[i]; }, indent);
        EXPECT_EQ(out.str(), whole.dump(indent)) << "n " << n << ", depth " << depth;
      }
    }
  }
}

TEST(CaptureResult, TheStreamedDocumentIsTheDumpOfTheWholeOne) {
  for (const char* method : {"exact", "shooting"}) {
    CaptureProblem p = parseCaptureProblem(
        withField(R"("limits": {"com_height": [0.6, 1.0], "leg_length": [0.0, 1.2]})"), "p.json");
    p.options.method = capture::parseMethod(method);
    CaptureRequest req;
    req.curvature = 0.0;
    const CaptureReport r = solveCaptureProblem(p, req);
    ASSERT_GT(r.candidates.size(), 3u);
    EXPECT_EQ(captureResultJson(p, req, r),
              captureResultObject(p, req, r, nullptr, true).dump(2) + "\n")
        << method;
  }
}

TEST(CaptureResult, AGridThatWouldNotFitIsRefusedAtOnce) {
  // 3 m of terrain at 1 micrometre: 3e6 positions, over the 2e6 that fit.
  const CaptureProblem p = parseCaptureProblem(
      R"({"state": {"x": 0, "z": 0.95, "vx": 1, "vz": 0}, "terrain": [[[-1, 0], [3, 0]]],
          "resolution": 0.000001})",
      "p.json");
  try {
    (void)solveCaptureProblem(p, CaptureRequest{});
    FAIL() << "a grid of 3e6 positions must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUsage);
    EXPECT_NE(std::string(e.what()).find("candidate positions on this terrain (more than 2000000)"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace footholds::pipeline
