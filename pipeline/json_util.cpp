#include "pipeline/json_util.h"

#include "common/error.h"

namespace footholds::pipeline {

using nlohmann::json;

json parseJsonDocument(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw Error(ErrorKind::kInput, source + ": malformed JSON: " + what);
  }
}

json pushPlaneJson(const perception::PushPlane& p) {
  return {{"com", {p.com().x, p.com().y, p.com().z}},
          {"velocity", {p.velocity().x, p.velocity().y, p.velocity().z}},
          {"direction", {p.dx(), p.dy(), 0.0}}};
}

json inputJson(const perception::PerceptionResult& r, const std::string& cloud) {
  json j = {{"cloud", cloud}, {"format", r.format}, {"points", r.points}};
  if (r.filtered) {
    j["points_used"] = r.filtered->size();
    j["filter"] = {{"zero_points", r.counts.zero_points},
                   {"finite", r.counts.finite},
                   {"flying_pixels", r.counts.flying_pixels},
                   {"cropped", r.counts.cropped},
                   {"voxelized", r.counts.voxelized},
                   {"inliers", r.counts.inliers}};
    const perception::FrameInfo& f = r.frame;
    j["frame"] = {{"source", f.source},
                  {"rotation", f.rotation},
                  {"translation", f.translation},
                  {"ground_tilt_deg", f.ground_tilt_deg ? json(*f.ground_tilt_deg) : json()}};
    j["strip"] = {{"half_width", r.half_width}, {"points", r.strip_points}};
  } else {
    j["points_used"] = 0;
  }
  if (r.bag_message) {
    j["bag"] = {{"message", *r.bag_message}, {"time", r.bag_time.value_or(0.0)},
                {"frame_id", r.frame_id}, {"stamp", r.stamp ? json(*r.stamp) : json()}};
  }
  if (r.sensor_origin)
    j["sensor_origin"] = {r.sensor_origin->x, r.sensor_origin->y, r.sensor_origin->z};
  j["ray_casting"] = r.ray_casting;
  j["map_leaves"] = r.map_leaves;
  return j;
}

}  // namespace footholds::pipeline
