#include "perception/options.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "common/error.h"

namespace footholds::perception {
namespace {

std::string show(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void inRange(double v, double lo, double hi, const char* key) {
  FOOTHOLDS_REQUIRE(
      std::isfinite(v) && v >= lo && v <= hi,
      std::string(key) + " must be in [" + show(lo) + ", " + show(hi) + "] (got " + show(v) + ")");
}

void positive(double v, double hi, const char* key) {
  FOOTHOLDS_REQUIRE(std::isfinite(v) && v > 0.0 && v <= hi,
                    std::string(key) + " must be in (0, " + show(hi) + "] (got " + show(v) + ")");
}

}  // namespace

void FilterOptions::validate() const {
  positive(crop_radius, 1000.0, "perception.crop_radius");
  inRange(crop_behind, 0.0, 1000.0, "perception.crop_behind");
  inRange(crop_margin, 0.0, 100.0, "perception.crop_margin");
  positive(crop_depth, 1000.0, "perception.crop_depth");
  inRange(voxel_size, 0.0, 10.0, "perception.voxel_size");
  FOOTHOLDS_REQUIRE(
      voxel_size == 0.0 || voxel_size >= 1e-4,
      "perception.voxel_size must be 0 (off) or at least 0.0001 (got " + show(voxel_size) + ")");
  FOOTHOLDS_REQUIRE(outlier_neighbors >= 0 && outlier_neighbors <= 1000,
                    "perception.outlier_neighbors must be in [0, 1000] (got " +
                        std::to_string(outlier_neighbors) + ")");
  positive(outlier_stddev, 100.0, "perception.outlier_stddev");
  inRange(veil_angle, 0.0, 45.0, "perception.veil_angle");
  FOOTHOLDS_REQUIRE(
      min_support >= 0 && min_support <= 4,
      "perception.min_support must be in [0, 4] (got " + std::to_string(min_support) + ")");
  FOOTHOLDS_REQUIRE(min_points_per_voxel >= 1 && min_points_per_voxel <= 10000,
                    "perception.min_points_per_voxel must be in [1, 10000] (got " +
                        std::to_string(min_points_per_voxel) + ")");
  surfaces.validate();
}

void OctomapOptions::validate() const {
  FOOTHOLDS_REQUIRE(std::isfinite(resolution) && resolution >= 0.005 && resolution <= 2.0,
                    "octomap.resolution must be in [0.005, 2] (got " + show(resolution) + ")");
  inRange(max_range, -1.0, 1e4, "octomap.max_range");
  FOOTHOLDS_REQUIRE(prob_hit > 0.5 && prob_hit < 1.0,
                    "octomap.prob_hit must be in (0.5, 1) (got " + show(prob_hit) + ")");
  FOOTHOLDS_REQUIRE(prob_miss > 0.0 && prob_miss < 0.5,
                    "octomap.prob_miss must be in (0, 0.5) (got " + show(prob_miss) + ")");
  FOOTHOLDS_REQUIRE(
      clamping_min > 0.0 && clamping_min < 0.5 && clamping_max > 0.5 && clamping_max < 1.0,
      "octomap.clamping_min must be in (0, 0.5) and clamping_max in (0.5, 1)");
}

void SliceOptions::validate() const {
  positive(half_width, 10.0, "slice.half_width");
  FOOTHOLDS_REQUIRE(std::isfinite(step) && step >= 1e-3 && step <= 10.0,
                    "slice.step must be in [0.001, 10] (got " + show(step) + ")");
  inRange(max_gap, 0.0, 100.0, "slice.max_gap");
  inRange(edge_min_height, 0.005, 10.0, "slice.edge_min_height");
  inRange(max_half_width, 0.0, 10.0, "slice.max_half_width");
  inRange(bridge_height, 0.0, 1.0, "slice.bridge_height");
  inRange(bridge_max_length, 0.0, 100.0, "slice.bridge_max_length");
  FOOTHOLDS_REQUIRE(
      min_points >= 0 && min_points <= 100000000,
      "slice.min_points must be in [0, 1e8] (got " + std::to_string(min_points) + ")");
}

void FrameOptions::validate() const {
  FOOTHOLDS_REQUIRE(int(pose.has_value()) + int(up.has_value()) + int(level) <= 1,
                    "frame: give at most one of pose (--pose), up (--up) and level (--level)");
  if (pose) {
    double q2 = 0.0;
    for (int i = 0; i < 7; ++i) {
      FOOTHOLDS_REQUIRE(std::isfinite((*pose)[i]) && std::fabs((*pose)[i]) <= 1e6,
                        "frame.pose values must be finite and within +-1e6");
      if (i >= 3) q2 += (*pose)[i] * (*pose)[i];
    }
    FOOTHOLDS_REQUIRE(std::fabs(std::sqrt(q2) - 1.0) <= 1e-3,
                      "frame.pose: the quaternion QX,QY,QZ,QW must have unit length (got " +
                          show(std::sqrt(q2)) + ")");
  }
  if (up) {
    double n2 = 0.0;
    for (double v : *up) {
      FOOTHOLDS_REQUIRE(std::isfinite(v) && std::fabs(v) <= 1e6, "frame.up must be finite");
      n2 += v * v;
    }
    FOOTHOLDS_REQUIRE(n2 > 1e-12, "frame.up must not be the zero vector");
  }
}

void PerceptionOptions::validate() const {
  frame.validate();
  filter.validate();
  octomap.validate();
  slice.validate();
  // The corridor must fit the occupancy map (16-bit keys: +-32767 voxels) even with the CoM
  // at the map's centre; where the CoM stands is checked by the run.
  const double limit = OctomapOptions::mapHalfExtent(octomap.resolution);
  const double m = filter.crop_margin;
  for (const auto& [v, key] :
       {std::pair<double, const char*>{filter.crop_radius + m, "perception.crop_radius"},
        {filter.crop_behind + m, "perception.crop_behind"},
        {filter.crop_depth + m, "perception.crop_depth"},
        {std::max(slice.half_width, slice.max_half_width) + m, "slice.max_half_width"}})
    FOOTHOLDS_REQUIRE(v <= limit, std::string(key) + " (with perception.crop_margin) reaches " +
                                      show(v) + " m, beyond the " + show(limit) +
                                      " m an occupancy map holds at octomap.resolution " +
                                      show(octomap.resolution) + " m");
}

}  // namespace footholds::perception
