// atlas.html (pipeline/atlas_page.h) of a small atlas on a synthetic scene: one file with its
// data inline (the embedded JSON parses, and its footholds are atlas.json's to 1e-6), nothing
// fetched from anywhere, hostile names (a cloud path, a recording's frame id) escaped so that
// they can neither close the data's script element nor run; written and removed with the
// atlas's set.
#include "pipeline/atlas_page.h"

#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/atlas.h"

namespace footholds::pipeline {
namespace {

using nlohmann::json;

/// Points on a 2 cm grid within 2.5 m of the origin: a 0.15 m block ahead along +x and a
/// ditch across +y, the rest flat.
perception::LoadedInput scene() {
  std::vector<perception::Point3f> pts;
  for (int i = -125; i < 125; ++i)
    for (int j = -125; j < 125; ++j) {
      const double x = (i + 0.5) * 0.02, y = (j + 0.5) * 0.02;
      if (x * x + y * y > 6.25) continue;
      const double z = x > 0.61 && y > -0.31 && x < 1.79 ? 0.15 : y > 0.81 && y < 1.13 ? -0.2 : 0.0;
      pts.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
    }
  perception::LoadedInput in;
  in.format = "pcd";
  in.points = pts.size();
  in.cloud = perception::PointCloud(pts);
  return in;
}

// A name that would end the data's script element, open another and run it, with the
// characters JavaScript once took for line ends (U+2028, U+2029) and an HTML comment opener.
const std::string kHostile =
    "run</script><script>window.__injected=1</script><img src=x onerror=alert(1)>"
    "\xE2\x80\xA8\xE2\x80\xA9<!--<script>&amp;.pcd";

AtlasRequest request() {
  AtlasRequest r;
  r.cloud = kHostile;
  r.com = {0.0, 0.0, 1.0};
  r.directions = evenDirections(6);  // 6 directions x 3 speeds: not square
  r.speeds = {0.6, 1.0, 1.4};
  r.config.perception.filter.crop_radius = 2.2;
  return r;
}

class AtlasPage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    atlas_ = new Atlas(buildAtlas(scene(), 0.0, request(), true));
    // As a recording's message would have it: a frame id of the recording's choosing.
    atlas_->perception.bag_message = 0;
    atlas_->perception.frame_id = "cam</SCRIPT ><script>alert(2)</script>\xE2\x80\xA8";
  }
  static void TearDownTestSuite() { delete atlas_; }
  static Atlas* atlas_;
};
Atlas* AtlasPage::atlas_ = nullptr;

/// The text of the data element: from its start tag to the next "</script".
std::string dataText(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"atlas-data\">";
  const std::size_t a = page.find(open);
  EXPECT_NE(a, std::string::npos);
  const std::size_t b = page.find("</script", a);
  EXPECT_NE(b, std::string::npos);
  return page.substr(a + open.size(), b - a - open.size());
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST_F(AtlasPage, TheDataParsesAndItsFootholdsAreAtlasJsons) {
  const Atlas& a = *atlas_;
  const AtlasRequest req = request();
  const std::string page = atlasPage(req, a);
  const json data = json::parse(dataText(page));
  const json doc = json::parse(atlasJson(req, a));
  EXPECT_EQ(data["schema"], kAtlasPageSchema);
  EXPECT_EQ(doc["report"]["page"]["file"], "atlas.html");
  EXPECT_EQ(data["speeds"], doc["speeds"]);
  ASSERT_EQ(data["directions"].size(), 6u);
  ASSERT_EQ(data["pushes"].size(), doc["pushes"].size());
  ASSERT_EQ(data["pushes"].size(), 18u);
  std::vector<std::string> fields = data["candidate_fields"];
  auto field = [&](const char* name) {
    return static_cast<std::size_t>(std::find(fields.begin(), fields.end(), name) - fields.begin());
  };
  std::size_t feasible = 0, infeasible = 0;
  for (std::size_t k = 0; k < doc["pushes"].size(); ++k) {
    const json& p = doc["pushes"][k];
    const json& q = data["pushes"][k];
    EXPECT_EQ(q["direction"], p["direction_index"]);
    EXPECT_EQ(q["speed"], k % 3);
    EXPECT_EQ(q["feasible"], p["summary"]["feasible"]);
    ASSERT_EQ(q["candidates"].size(), p["candidates"].size()) << "push " << k;
    for (std::size_t i = 0; i < p["candidates"].size(); ++i) {
      const json& c = p["candidates"][i];
      const json& d = q["candidates"][i];
      for (int axis = 0; axis < 3; ++axis)
        EXPECT_NEAR(d[field("x") + static_cast<std::size_t>(axis)].get<double>(),
                    c["world"][static_cast<std::size_t>(axis)].get<double>(), 1e-6);
      EXPECT_NEAR(d[field("s")].get<double>(), c["x"].get<double>(), 1e-6);
      EXPECT_NEAR(d[field("zp")].get<double>(), c["z"].get<double>(), 1e-6);
      EXPECT_NEAR(d[field("com_height")].get<double>(), c["com_height"].get<double>(), 1e-6);
      const bool ok = d[field("violations")].get<unsigned>() == 0;
      EXPECT_EQ(ok, c["feasible"].get<bool>());
      (ok ? feasible : infeasible) += 1;
    }
  }
  EXPECT_GT(feasible, 20u);
  EXPECT_GT(infeasible, 20u);
  // The push lines' terrain, and the top view's height map (a PNG inline).
  EXPECT_EQ(data["directions"][1]["direction"], doc["directions"][1]["direction"]);
  ASSERT_TRUE(data["height_map"].is_object());
  EXPECT_EQ(data["height_map"]["image"].get<std::string>().rfind("data:image/png;base64,", 0), 0u);
  EXPECT_EQ(data["colours"]["feasible"], "#ff0000");
  EXPECT_EQ(data["colours"]["infeasible"], "#0000ff");
}

TEST_F(AtlasPage, NothingIsFetchedAndHostileNamesAreEscaped) {
  const std::string page = atlasPage(request(), *atlas_);
  const std::string low = lower(page);
  EXPECT_EQ(low.find("<script src"), std::string::npos);
  EXPECT_EQ(low.find("http://"), std::string::npos);
  EXPECT_EQ(low.find("https://"), std::string::npos);
  EXPECT_EQ(low.find("<link"), std::string::npos);
  EXPECT_EQ(low.find("@import"), std::string::npos);
  EXPECT_EQ(low.find("url(http"), std::string::npos);
  // Two script elements, the data's and the page's: no name opened or closed another.
  EXPECT_EQ(count(low, "<script"), 2u);
  EXPECT_EQ(count(low, "</script"), 2u);
  EXPECT_EQ(count(low, "<img"), 0u);
  EXPECT_EQ(count(low, "<!--"), 0u);
  // No line or paragraph separator anywhere as itself.
  EXPECT_EQ(page.find("\xE2\x80\xA8"), std::string::npos);
  EXPECT_EQ(page.find("\xE2\x80\xA9"), std::string::npos);
  // The data holds no markup character at all, and the names come back whole.
  const std::string text = dataText(page);
  EXPECT_EQ(text.find_first_of("<>&"), std::string::npos);
  const json data = json::parse(text);
  EXPECT_EQ(data["input"]["cloud"], kHostile);
  EXPECT_EQ(data["input"]["bag"]["frame_id"], atlas_->perception.frame_id);
  // The script puts the data's text into the document through textContent only.
  EXPECT_EQ(page.find("innerHTML"), std::string::npos);
  EXPECT_EQ(page.find("outerHTML"), std::string::npos);
  EXPECT_EQ(page.find("insertAdjacentHTML"), std::string::npos);
  EXPECT_EQ(page.find("document.write"), std::string::npos);
  EXPECT_EQ(page.find("eval("), std::string::npos);
}

TEST(AtlasPageJson, ScriptSafeJsonIsTheSameValue) {
  const json j = {{"a", "</script><!-- & -->\xE2\x80\xA8\xE2\x80\xA9 \xE2\x80\xAA ok"},
                  {"n", {1.5, -2, 3e-7}}};
  const std::string safe = scriptSafeJson(j.dump());
  EXPECT_EQ(safe.find_first_of("<>&"), std::string::npos);
  EXPECT_NE(safe.find("\\u2028\\u2029"), std::string::npos);
  EXPECT_NE(safe.find("\xE2\x80\xAA"), std::string::npos);  // U+202A is no line end: as it is
  EXPECT_EQ(json::parse(safe), j);
}

TEST_F(AtlasPage, WrittenWithTheSetAndRemovedByOneWithoutImages) {
  char tmpl[] = "/tmp/footholds_atlas_page_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
  AtlasRequest req = request();
  req.cloud = "scene.pcd";
  writeAtlasOutputs(dir, req, *atlas_);
  struct stat st {};
  ASSERT_EQ(::stat((dir + "/atlas.html").c_str(), &st), 0);
  std::ifstream in(dir + "/atlas.html", std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), atlasPage(req, *atlas_));  // streamed, the same bytes
  // An atlas without images into the same folder: no page stands beside its atlas.json.
  Atlas plain = *atlas_;
  plain.atlas_image = {};
  plain.polar_image = {};
  writeAtlasOutputs(dir, req, plain);
  EXPECT_NE(::stat((dir + "/atlas.html").c_str(), &st), 0);
  EXPECT_NE(::stat((dir + "/atlas.png").c_str(), &st), 0);
  EXPECT_EQ(::stat((dir + "/atlas.json").c_str(), &st), 0);
  std::ifstream j(dir + "/atlas.json");
  const json doc = json::parse(j);
  EXPECT_EQ(doc["report"], json({{"images", false}}));
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST_F(AtlasPage, ThePolarViewTitlesItsPushSet) {
  const Image& p = atlas_->polar_image;
  EXPECT_EQ(p.title, "pushes captured, by direction and speed: " + std::to_string([&] {
                       int n = 0;
                       for (const AtlasPush& q : atlas_->pushes) n += q.feasible > 0;
                       return n;
                     }()) +
                         " of 18");
  EXPECT_GT(p.px_per_m, 0.0);
  const json doc = json::parse(atlasJson(request(), *atlas_));
  EXPECT_EQ(doc["report"]["polar_view"]["title"], p.title);
}

}  // namespace
}  // namespace footholds::pipeline
