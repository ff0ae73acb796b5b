// What each command loads (docs/ARCHITECTURE.md, "Start-up"): the commands that read no cloud
// load no PCL, VTK, Qt, OpenCV, OctoMap or ROS library, and not the cloud module; the cloud
// commands load a cloud module, and `run` on a cloud file loads no VTK, Qt or ROS library; a
// missing module is one clear error line. Measured with the
// dynamic loader's own record of every object it maps (LD_DEBUG=files).
#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <string>

#include "test_support.h"

namespace {

using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::slurp;

const std::string kStairs = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";
const std::string kStairsArgs =
    " --com 1.6,0.85,1.5 --vel 1.2,0,0 --sensor-origin -0.029,-0.006,0.988";

class Startup : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = makeTempDir("footholds_startup_"); }
  void TearDown() override { removeTree(dir_); }

  /// Runs `binary args`; returns the names of the shared objects the loader mapped (its
  /// LD_DEBUG=files record, one file per process) and sets `code`.
  std::set<std::string> loaded(const std::string& binary, const std::string& args, int* code) {
    const std::string log = dir_ + "/ld";
    const int st = std::system(("LD_DEBUG=files LD_DEBUG_OUTPUT=" + log + " " + binary + " " +
                                args + " >" + dir_ + "/out 2>" + dir_ + "/err")
                                   .c_str());
    *code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    std::set<std::string> libs;
    DIR* d = ::opendir(dir_.c_str());
    const std::regex file(R"(file=(\S+) \[)");
    for (dirent* e = d ? ::readdir(d) : nullptr; e; e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.rfind("ld.", 0) != 0) continue;
      const std::string text = slurp(dir_ + "/" + name);
      for (std::sregex_iterator it(text.begin(), text.end(), file), end; it != end; ++it) {
        std::string lib = (*it)[1];
        libs.insert(lib.substr(lib.rfind('/') + 1));
      }
      std::remove((dir_ + "/" + name).c_str());
    }
    if (d) ::closedir(d);
    return libs;
  }

  static std::string heavy(const std::set<std::string>& libs) {
    const std::regex pattern("^lib(pcl_|vtk|Qt|opencv_|octomap|octomath|rosbag|roscpp).*");
    std::string found;
    for (const std::string& l : libs)
      if (std::regex_match(l, pattern) || l == "footholds-cloud.so") found += l + " ";
    return found;
  }

  std::string dir_;
};

TEST_F(Startup, CommandsWithoutACloudLoadNoCloudLibrary) {
  std::ofstream(dir_ + "/p.json") << R"({"runs": [[[0, 0], [0.5, 0.001], [1, 0]]]})";
  const std::string sample =
      std::string(FOOTHOLDS_SOURCE_DIR) + "/datasets/capture/fig9_uneven.json";
  for (const std::string& args :
       {std::string("--version"), std::string("--help"), std::string("run --help"),
        "capture " + sample + " --out " + dir_ + "/c.json -q",
        "terrain " + dir_ + "/p.json --out " + dir_ + "/t.json -q",
        std::string("config --defaults")}) {
    int code = -1;
    const std::set<std::string> libs = loaded(FOOTHOLDS_CLI, args, &code);
    EXPECT_EQ(code, 0) << args << ": " << slurp(dir_ + "/err");
    EXPECT_GT(libs.size(), 2u) << args << ": the loader's record is missing";
    EXPECT_TRUE(libs.count("libstdc++.so.6")) << args;
    EXPECT_EQ(heavy(libs), "") << args;
  }
}

TEST_F(Startup, RunLoadsTheCloudModuleButNoVtkQtOrRos) {
  for (const std::string& extra : {std::string(" --no-images"), std::string()}) {
    int code = -1;
    const std::set<std::string> libs = loaded(
        FOOTHOLDS_CLI, "run " + kStairs + kStairsArgs + extra + " -q --out " + dir_ + "/r", &code);
    EXPECT_EQ(code, 0) << slurp(dir_ + "/err");
    EXPECT_TRUE(libs.count("footholds-cloud.so")) << extra;
    const std::string h = heavy(libs);
    EXPECT_NE(h.find("libpcl_common"), std::string::npos) << h;  // the module's own
    const std::regex forbidden("^lib(vtk|Qt|rosbag|roscpp|python|pcl_io\\.).*");
    for (const std::string& l : libs) EXPECT_FALSE(std::regex_match(l, forbidden)) << l << extra;
    // OpenCV (some 15 ms to load) only for the images, from their own module.
    const bool images = extra.empty();
    EXPECT_EQ(libs.count("footholds-report.so"), images ? 1u : 0u) << extra;
    EXPECT_EQ(h.find("libopencv_"), images ? h.find("libopencv_") : std::string::npos) << h;
    if (images) EXPECT_NE(h.find("libopencv_imgproc"), std::string::npos) << h;
    if (images) {
      EXPECT_TRUE(std::ifstream(dir_ + "/r/report.png").good());
      EXPECT_TRUE(std::ifstream(dir_ + "/r/topdown.png").good());
    }
  }
}

TEST_F(Startup, AMissingCloudModuleIsOneClearError) {
  // The binary alone, without the module beside it or in ../lib*/footholds.
  const std::string copy = dir_ + "/bin/footholds";
  ASSERT_EQ(
      std::system(
          ("mkdir -p " + dir_ + "/bin && cp " + std::string(FOOTHOLDS_CLI) + " " + copy).c_str()),
      0);
  int code = -1;
  loaded(copy, "run " + kStairs + kStairsArgs + " --out " + dir_ + "/r", &code);
  const std::string err = slurp(dir_ + "/err");
  EXPECT_EQ(code, 1) << err;
  EXPECT_EQ(err.rfind("footholds: error: the cloud module footholds-cloud.so is missing", 0), 0u)
      << err;
  EXPECT_EQ(err.find('\n'), err.size() - 1) << err;
  EXPECT_TRUE(footholds::testing::absentOrEmpty(dir_ + "/r"));
  // The other commands still work.
  loaded(copy, "--version", &code);
  EXPECT_EQ(code, 0);
}

}  // namespace
