#include "pipeline/profile_io.h"

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "pipeline/json_util.h"

namespace footholds::pipeline {

using nlohmann::json;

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
  auto number = [&](const json& v, const std::string& name) {
    if (!v.is_number()) throw Error(ErrorKind::kInput, name + " must be a number");
    return v.get<double>();
  };
  if (doc.contains("steps") && !doc["steps"].is_null()) {
    const json& steps = doc["steps"];
    if (!steps.is_array() || steps.size() != p.runs.size())
      throw Error(ErrorKind::kInput, source + ": steps must be one list per run");
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const std::string name = source + ": steps[" + std::to_string(i) + "]";
      if (!steps[i].is_array()) throw Error(ErrorKind::kInput, name + " must be a list");
      std::vector<terrain2d::ProfileStep> list;
      for (std::size_t j = 0; j < steps[i].size(); ++j) {
        const json& st = steps[i][j];
        const std::string sn = name + "[" + std::to_string(j) + "]";
        if (!st.is_object() || !st.contains("s") || !st.contains("z_before") ||
            !st.contains("z_after"))
          throw Error(ErrorKind::kInput, sn + " must be {s, z_before, z_after, uncertainty}");
        terrain2d::ProfileStep ps;
        ps.s = number(st["s"], sn + ".s");
        ps.z_before = number(st["z_before"], sn + ".z_before");
        ps.z_after = number(st["z_after"], sn + ".z_after");
        if (st.contains("uncertainty"))
          ps.uncertainty = number(st["uncertainty"], sn + ".uncertainty");
        list.push_back(ps);
      }
      p.steps.push_back(std::move(list));
    }
  }
  if (doc.contains("end_uncertainty") && !doc["end_uncertainty"].is_null()) {
    const json& eu = doc["end_uncertainty"];
    if (!eu.is_array() || eu.size() != p.runs.size())
      throw Error(ErrorKind::kInput, source + ": end_uncertainty must be one pair per run");
    for (std::size_t i = 0; i < eu.size(); ++i) {
      const std::string name = source + ": end_uncertainty[" + std::to_string(i) + "]";
      if (!eu[i].is_array() || eu[i].size() != 2)
        throw Error(ErrorKind::kInput, name + " must be [start, end]");
      p.end_uncertainty.push_back({number(eu[i][0], name + "[0]"), number(eu[i][1], name + "[1]")});
    }
  }
  if (doc.contains("inferred") && !doc["inferred"].is_null()) {
    const json& inf = doc["inferred"];
    if (!inf.is_array() || inf.size() != p.runs.size())
      throw Error(ErrorKind::kInput, source + ": inferred must be one list per run");
    for (std::size_t i = 0; i < inf.size(); ++i) {
      const std::string name = source + ": inferred[" + std::to_string(i) + "]";
      if (!inf[i].is_array()) throw Error(ErrorKind::kInput, name + " must be a list");
      std::vector<terrain2d::InferredSpan> list;
      for (std::size_t j = 0; j < inf[i].size(); ++j) {
        const json& sp = inf[i][j];
        const std::string sn = name + "[" + std::to_string(j) + "]";
        if (!sp.is_object() || !sp.contains("s0") || !sp.contains("s1") || !sp.contains("height"))
          throw Error(ErrorKind::kInput, sn + " must be {s0, s1, height}");
        list.push_back({number(sp["s0"], sn + ".s0"), number(sp["s1"], sn + ".s1"),
                        number(sp["height"], sn + ".height")});
      }
      p.inferred.push_back(std::move(list));
    }
  }
  return p;
}

}  // namespace footholds::pipeline
