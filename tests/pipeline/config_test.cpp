#include "pipeline/config.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace footholds::pipeline {
namespace {

void expectError(const std::string& yaml, ErrorKind kind, const std::string& fragment) {
  try {
    parseConfig(yaml, "c.yaml");
    FAIL() << "expected an error for: " << yaml;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("c.yaml: ", 0), 0u) << e.what();
  }
}

TEST(Config, EmptyMeansDefaults) {
  const Config c = parseConfig("", "c.yaml");
  EXPECT_DOUBLE_EQ(c.perception.filter.crop_radius, 4.0);
  EXPECT_DOUBLE_EQ(c.perception.octomap.resolution, 0.02);
  EXPECT_DOUBLE_EQ(c.perception.slice.max_gap, 0.06);
  EXPECT_DOUBLE_EQ(c.terrain_tolerance, 0.01);
  ASSERT_TRUE(c.capture.limits.leg_force_g);
  EXPECT_DOUBLE_EQ(c.capture.limits.leg_force_g->hi, 3.0);  // the default robot profile
  EXPECT_EQ(c.report.width, 1280);
}

TEST(Config, TheDefaultFileParsesToTheDefaults) {
  const Config d = parseConfig(defaultConfigYaml(), "defaults");
  const Config e;
  EXPECT_EQ(d.perception.filter.voxel_size, e.perception.filter.voxel_size);
  EXPECT_EQ(d.perception.filter.outlier_neighbors, e.perception.filter.outlier_neighbors);
  EXPECT_EQ(d.perception.octomap.max_range, e.perception.octomap.max_range);
  EXPECT_EQ(d.perception.octomap.clamping_min, e.perception.octomap.clamping_min);
  EXPECT_EQ(d.perception.slice.half_width, e.perception.slice.half_width);
  EXPECT_EQ(d.capture.resolution, e.capture.resolution);
  EXPECT_EQ(d.capture.limits.com_height->lo, e.capture.limits.com_height->lo);
  EXPECT_EQ(d.capture.limits.clearance, e.capture.limits.clearance);
  EXPECT_EQ(d.capture.limits.edge_margin, e.capture.limits.edge_margin);
  EXPECT_EQ(d.capture.shooting.com_height_search.hi, e.capture.shooting.com_height_search.hi);
  EXPECT_EQ(d.report.height, e.report.height);
}

TEST(Config, ValuesAndNulls) {
  const Config c = parseConfig(R"(
perception: {voxel_size: 0, crop: false}
octomap: {ray_casting: false, resolution: 0.05}
capture:
  method: shooting
  limits: {friction: null, com_height: [0.5, null]}
)",
                               "c.yaml");
  EXPECT_EQ(c.perception.filter.voxel_size, 0.0);
  EXPECT_FALSE(c.perception.filter.crop);
  EXPECT_FALSE(c.perception.octomap.ray_casting);
  EXPECT_EQ(c.capture.method, capture::Method::kShooting);
  EXPECT_FALSE(c.capture.limits.friction);
  EXPECT_EQ(c.capture.limits.com_height->hi, capture::kInf);
  EXPECT_TRUE(c.capture.limits.leg_length);  // untouched: still the default profile
}

TEST(Config, ErrorsNameTheKey) {
  expectError("perception: {voxel_sise: 0.02}", ErrorKind::kUsage,
              "perception.voxel_sise is not a known key");
  expectError("reprot: {width: 10}", ErrorKind::kUsage, "reprot is not a known key");
  expectError("octomap: {resolution: fine}", ErrorKind::kUsage,
              "octomap.resolution must be a number (got 'fine')");
  expectError("octomap: {resolution: -1}", ErrorKind::kUsage, "octomap.resolution must be in");
  expectError("slice: {step: 0}", ErrorKind::kUsage, "slice.step");
  expectError("capture: {limits: {com_height: [1.2, 0.6]}}", ErrorKind::kUsage,
              "capture.limits.com_height has min 1.2 > max 0.6");
  expectError("capture: {method: euler}", ErrorKind::kUsage, "unknown method 'euler'");
  expectError("perception: {outlier_neighbors: 2.5}", ErrorKind::kUsage, "whole number");
  expectError("perception: [1, 2]", ErrorKind::kUsage, "perception must be a mapping");
  expectError("perception: {crop: maybe}", ErrorKind::kUsage, "perception.crop must be true");
  expectError("a: [1, 2", ErrorKind::kInput, "malformed YAML");
  expectError("- 1\n- 2\n", ErrorKind::kInput, "must be a YAML mapping");
}

}  // namespace
}  // namespace footholds::pipeline
