// `footholds atlas`'s page and polar view through the binary, on the bundled real stairs:
// atlas.html beside atlas.json (and gone after an atlas without images), polar.png's sectors
// where its documented projection puts each push, and the batch index's link to an atlas page.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "test_support.h"

namespace {

using namespace footholds::testing;  // NOLINT: the test helpers
using nlohmann::json;

const std::string kStairs = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";
const std::string kPose = " --com 1.6,0.85,1.5 --sensor-origin -0.029,-0.006,0.988";

class AtlasPageCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds_atlas_page_"); }
  void TearDown() override { removeTree(dir_); }
  CliRun cli(const std::string& args) { return runFootholds(args, dir_); }
  std::string dir_;
};

TEST_F(AtlasPageCli, ThePageStandsBesideItsAtlasAndThePolarViewShowsEveryPush) {
  const std::string out = dir_ + "/atlas";
  const auto r =
      cli("atlas " + kStairs + kPose + " --directions 8 --speeds 0.6:1.8:0.4 -q --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const json a = json::parse(slurp(out + "/atlas.json"));
  EXPECT_EQ(a["report"]["page"]["file"], "atlas.html");
  EXPECT_EQ(a["report"]["page"]["data"], "footholds.atlas_page/1");
  const std::string page = slurp(out + "/atlas.html");
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("id=\"atlas-data\""), std::string::npos);

  // polar.png: each push's sector around u = u0 + k v cos(angle), v = v0 - k v sin(angle),
  // red when a foothold captures it, pale blue when none does.
  const json& pv = a["report"]["polar_view"];
  const cv::Mat polar = cv::imread(out + "/polar.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(polar.empty());
  EXPECT_EQ(polar.cols, pv["width"].get<int>());
  const double k = pv["px_per_m"], u0 = pv["origin_px"][0], v0 = pv["origin_px"][1];
  int captured = 0, missed = 0;
  for (const json& p : a["pushes"]) {
    const double v = p["speed"], dx = p["direction"][0], dy = p["direction"][1];
    const int u = static_cast<int>(std::lround(u0 + k * v * dx));
    const int w = static_cast<int>(std::lround(v0 - k * v * dy));
    ASSERT_TRUE(u >= 0 && w >= 0 && u < polar.cols && w < polar.rows);
    const cv::Vec3b px = polar.at<cv::Vec3b>(w, u);
    if (p["summary"]["feasible"].get<int>() > 0) {
      EXPECT_EQ(px, cv::Vec3b(0, 0, 255)) << "push " << p["direction_index"] << ", " << v;
      ++captured;
    } else {
      EXPECT_EQ(px, cv::Vec3b(255, 222, 200)) << "push " << p["direction_index"] << ", " << v;
      ++missed;
    }
  }
  EXPECT_GT(captured, 5);
  EXPECT_GT(missed, 1);
  EXPECT_EQ(pv["title"].get<std::string>(),
            "pushes captured, by direction and speed: " + std::to_string(captured) + " of 32");

  // An atlas without images into the same folder leaves no page of the earlier one.
  const auto n =
      cli("atlas " + kStairs + kPose + " --directions 8 --speeds 1 --no-images -q --out " + out);
  ASSERT_EQ(n.code, 0) << n.err;
  EXPECT_FALSE(exists(out + "/atlas.html"));
  EXPECT_FALSE(exists(out + "/polar.png"));
  EXPECT_EQ(json::parse(slurp(out + "/atlas.json"))["report"], json({{"images", false}}));
}

TEST_F(AtlasPageCli, TheBatchIndexLinksARunsAtlasPage) {
  const std::string m = dir_ + "/m.csv";
  std::ofstream(m) << "name,cloud,com_x,com_y,com_z,vel_x,vel_y,vel_z\n"
                   << "stairs," << kStairs << ",1.6,0.85,1.5,1.2,0,0\n"
                   << "plain," << kStairs << ",1.6,0.85,1.5,1.0,0,0\n";
  ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/b -q").code, 0);
  std::string index = slurp(dir_ + "/b/index.html");
  EXPECT_NE(index.find("href=\"./stairs/report.png\""), std::string::npos);
  EXPECT_EQ(index.find("atlas.html"), std::string::npos);
  // An atlas written into one run's folder: the index made again links its page and pictures.
  ASSERT_EQ(cli("atlas " + kStairs + kPose + " --directions 4 --speeds 1.2 -q --out " + dir_ +
                "/b/stairs")
                .code,
            0);
  ASSERT_EQ(cli("batch " + m + " --out " + dir_ + "/b --resume -q").code, 0);
  index = slurp(dir_ + "/b/index.html");
  EXPECT_NE(index.find("<a href=\"./stairs/atlas.html\">atlas page</a>"), std::string::npos)
      << index;
  EXPECT_NE(index.find("href=\"./stairs/polar.png\""), std::string::npos);
  EXPECT_EQ(index.find("./plain/atlas.html"), std::string::npos);
}

}  // namespace
