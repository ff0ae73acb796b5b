#include "pipeline/profile_io.h"

#include <nlohmann/json.hpp>

#include "capture/error.h"
#include "pipeline/json_util.h"

namespace footholds::pipeline {

using nlohmann::json;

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
  doc["input"] = inputJson(r, cloud);
  doc["timings_ms"] = {{"load", r.timings.load_ms},
                       {"filter", r.timings.filter_ms},
                       {"octomap", r.timings.octomap_ms},
                       {"slice", r.timings.slice_ms}};
  return doc.dump(2) + "\n";
}

terrain2d::HeightProfile parseProfileJson(const std::string& text, const std::string& source) {
  const json doc = parseJsonDocument(text, source);
  if (!doc.is_object() || !doc.contains("runs"))
    throw Error(ErrorKind::kInput, source + ": not a footholds.profile/1 document (no 'runs')");
  if (doc.contains("schema") && doc["schema"] != "footholds.profile/1")
    throw Error(ErrorKind::kInput, source + ": schema is " + doc["schema"].dump() +
                                       ", expected \"footholds.profile/1\"");
  const json& runs = doc["runs"];
  if (!runs.is_array()) throw Error(ErrorKind::kInput, source + ": runs must be a list");
  terrain2d::HeightProfile p;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string name = source + ": runs[" + std::to_string(i) + "]";
    if (!runs[i].is_array()) throw Error(ErrorKind::kInput, name + " must be a list of [s, z]");
    std::vector<capture::Point2> run;
    for (std::size_t j = 0; j < runs[i].size(); ++j) {
      const json& v = runs[i][j];
      // NaN is not JSON: nlohmann writes it as null, so null samples are NaN samples.
      if (!v.is_array() || v.size() != 2 || !(v[0].is_number() || v[0].is_null()) ||
          !(v[1].is_number() || v[1].is_null()))
        throw Error(ErrorKind::kInput, name + "[" + std::to_string(j) + "] must be [s, z]");
      const double s = v[0].is_null() ? NAN : v[0].get<double>();
      const double z = v[1].is_null() ? NAN : v[1].get<double>();
      run.push_back({s, z});
    }
    p.runs.push_back(std::move(run));
  }
  return p;
}

}  // namespace footholds::pipeline
