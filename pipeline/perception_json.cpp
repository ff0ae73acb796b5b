// The JSON of a perception result (the profile document, a run's input block). Its own file:
// it is the pipeline's only JSON code that touches a cloud, and the cloud-free commands link
// the rest without it (tools/CMakeLists.txt).
#include <nlohmann/json.hpp>

#include "pipeline/json_util.h"
#include "pipeline/profile_io.h"

namespace footholds::pipeline {

using nlohmann::json;

json inputJson(const perception::PerceptionResult& r, const std::string& cloud) {
  json j = {{"cloud", cloud}, {"format", r.format}, {"points", r.points}};
  if (r.filtered) {
    j["points_used"] = r.filtered->size();
    j["filter"] = {{"zero_points", r.counts.zero_points},
                   {"finite", r.counts.finite},
                   {"flying_pixels", r.counts.flying_pixels},
                   {"haze_points", r.counts.haze_points},
                   {"unseen_top_points", r.counts.unseen_top_points},
                   {"cropped", r.counts.cropped},
                   {"voxelized", r.counts.voxelized},
                   {"inliers", r.counts.inliers}};
    // Whether the surface rules used the sensor origin (not when solid tops facing away
    // from it held too many of the points: no single scan from it).
    j["surfaces"] = {
        {"origin_used", r.sensor_origin.has_value() && r.counts.origin_rejected_share == 0.0},
        {"unseen_share", r.counts.origin_rejected_share}};
    const perception::FrameInfo& f = r.frame;
    j["frame"] = {{"source", f.source},
                  {"rotation", f.rotation},
                  {"translation", f.translation},
                  {"ground_tilt_deg", f.ground_tilt_deg ? json(*f.ground_tilt_deg) : json()}};
    j["strip"] = {{"half_width", r.half_width}, {"points", r.strip_points}};
    // The gaps between runs bridged as inferred ground, and why the others were kept.
    j["bridge"] = {{"bridged", r.bridge.bridged},
                   {"holes", r.bridge.holes},
                   {"unbounded", r.bridge.unbounded},
                   {"steps", r.bridge.steps}};
  } else {
    j["points_used"] = 0;
  }
  if (r.bag_message) {
    j["bag"] = {{"message", *r.bag_message},
                {"time", r.bag_time.value_or(0.0)},
                {"frame_id", r.frame_id},
                {"stamp", r.stamp ? json(*r.stamp) : json()}};
  }
  if (r.sensor_origin)
    j["sensor_origin"] = {r.sensor_origin->x, r.sensor_origin->y, r.sensor_origin->z};
  j["ray_casting"] = r.ray_casting;
  j["map_leaves"] = r.map_leaves;
  return j;
}

std::string profileJson(const perception::PushPlane& plane, const perception::PerceptionResult& r,
                        const std::string& cloud) {
  json doc;
  doc["schema"] = "footholds.profile/1";
  doc["push_plane"] = pushPlaneJson(plane);
  json runs = json::array();
  for (const auto& run : r.profile.runs) {
    json jr = json::array();
    for (const capture::Point2& p : run) jr.push_back({p.x, p.z});
    runs.push_back(std::move(jr));
  }
  doc["runs"] = std::move(runs);
  if (!r.profile.steps.empty()) {
    json steps = json::array();
    for (const auto& list : r.profile.steps) {
      json js = json::array();
      for (const terrain2d::ProfileStep& st : list)
        js.push_back({{"s", st.s},
                      {"z_before", st.z_before},
                      {"z_after", st.z_after},
                      {"uncertainty", st.uncertainty}});
      steps.push_back(std::move(js));
    }
    doc["steps"] = std::move(steps);
    doc["end_uncertainty"] = r.profile.end_uncertainty;
  }
  if (!r.profile.inferred.empty()) {
    json inferred = json::array();
    for (const auto& list : r.profile.inferred) {
      json ji = json::array();
      for (const terrain2d::InferredSpan& sp : list)
        ji.push_back({{"s0", sp.s0}, {"s1", sp.s1}, {"height", sp.height}});
      inferred.push_back(std::move(ji));
    }
    doc["inferred"] = std::move(inferred);
  }
  if (!r.warnings.empty()) doc["warnings"] = r.warnings;
  doc["input"] = inputJson(r, cloud);
  doc["timings_ms"] = {{"load", r.timings.load_ms},
                       {"frame", r.timings.frame_ms},
                       {"filter", r.timings.filter_ms},
                       {"octomap", r.timings.octomap_ms},
                       {"slice", r.timings.slice_ms}};
  return dumpJson(doc, 2) + "\n";
}

json inputJson(const perception::PerceptionResult& r, const std::string& cloud,
               const std::optional<perception::BagQuery>& bag,
               const std::optional<perception::Vec3>& sensor_origin) {
  json j = inputJson(r, cloud);
  if (bag) j["bag"]["topic"] = bag->topic;
  if (sensor_origin) j["sensor_origin"] = {sensor_origin->x, sensor_origin->y, sensor_origin->z};
  return j;
}

}  // namespace footholds::pipeline
