#include "pipeline/json_util.h"

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"

namespace footholds::pipeline {

using nlohmann::json;

json parseJsonDocument(const std::string& text, const std::string& source) {
  // A key given twice in one object: nlohmann keeps the last; refuse it instead (one object's
  // keys per level of nesting).
  std::vector<std::set<std::string>> keys;
  std::string twice;
  const json::parser_callback_t cb = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) keys.emplace_back();
    if (event == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == json::parse_event_t::key && !keys.empty() &&
        !keys.back().insert(parsed.get<std::string>()).second && twice.empty())
      twice = parsed.get<std::string>();
    return true;
  };
  try {
    json j = json::parse(text, cb);
    if (!twice.empty())
      throw Error(ErrorKind::kInput, source + ": malformed JSON: the key \"" + twice.substr(0, 60) +
                                         "\" is given twice in one object");
    return j;
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 2: ..."
    std::string what = e.what();
    const auto pos = what.find("] ");
    if (pos != std::string::npos) what = what.substr(pos + 2);
    throw Error(ErrorKind::kInput, source + ": malformed JSON: " + what);
  }
}

std::string dumpJson(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

void writeStreamedJson(std::ostream& out, const json& doc, std::size_t n,
                       const std::function<json(std::size_t)>& item, int indent) {
  FOOTHOLDS_CHECK(indent == 2 || indent == -1);
  const std::string text = dumpJson(doc, indent);
  const std::string mark = json(kStreamedArray).dump();  // the quoted, escaped placeholder
  const std::size_t at = text.find(mark);
  FOOTHOLDS_CHECK(at != std::string::npos && text.find(mark, at + 1) == std::string::npos);
  out.write(text.data(), static_cast<std::streamsize>(at));
  if (n == 0) {
    out << "[]";
  } else if (indent < 0) {
    out << '[';
    for (std::size_t i = 0; i < n; ++i) out << (i ? "," : "") << dumpJson(item(i));
    out << ']';
  } else {
    const std::size_t line = text.rfind('\n', at) + 1;  // 0 when on the first line
    const std::size_t depth = text.find_first_not_of(' ', line) - line;
    const std::string pad(depth + 2, ' ');
    out << "[\n";
    for (std::size_t i = 0; i < n; ++i) {
      const std::string one = dumpJson(item(i), 2);
      out << pad;
      for (std::size_t from = 0; from < one.size();) {  // each line of the item, indented
        const std::size_t end = std::min(one.find('\n', from), one.size() - 1) + 1;
        out.write(one.data() + from, static_cast<std::streamsize>(end - from));
        if (end < one.size()) out << pad;
        from = end;
      }
      out << (i + 1 < n ? ",\n" : "\n");
    }
    out << std::string(depth, ' ') << ']';
  }
  out.write(text.data() + at + mark.size(),
            static_cast<std::streamsize>(text.size() - at - mark.size()));
}

json pushPlaneJson(const perception::PushPlane& p) {
  return {{"com", {p.com().x, p.com().y, p.com().z}},
          {"velocity", {p.velocity().x, p.velocity().y, p.velocity().z}},
          {"direction", {p.dx(), p.dy(), 0.0}}};
}

json imageJson(const Image& im, const char* file, const char* frame) {
  json j = {{"file", file},          {"width", im.width},       {"height", im.height},
            {"frame", frame},        {"px_per_m", im.px_per_m}, {"origin_px", {im.u0, im.v0}},
            {"bytes", im.png.size()}};
  if (!im.title.empty()) j["title"] = im.title;
  return j;
}

json polylinesJson(const capture::Terrain& terrain) {
  json t = json::array();
  for (const capture::Polyline& line : terrain) {
    json l = json::array();
    for (const capture::Point2& p : line) l.push_back({p.x, p.z});
    t.push_back(std::move(l));
  }
  return t;
}

json inferredJson(const terrain2d::InferredTerrain& inferred) {
  json out = json::array();
  for (std::size_t p = 0; p < inferred.spans.size(); ++p)
    for (const terrain2d::InferredSpan& sp : inferred.spans[p])
      out.push_back({{"polyline", p}, {"s0", sp.s0}, {"s1", sp.s1}, {"height", sp.height}});
  return out;
}

json terrainStatsJson(double tolerance, const terrain2d::SimplifyStats& s) {
  return {{"tolerance", tolerance},
          {"steps", s.steps},
          {"samples", s.samples},
          {"vertices", s.vertices},
          {"max_deviation", s.max_deviation},
          {"risers_snapped", s.risers_snapped}};
}

}  // namespace footholds::pipeline
