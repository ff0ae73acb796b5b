// A run's outputs are one set, through the binary: two runs into one folder never mix their
// files, a killed run never leaves its images beside another run's map, and a full disk (a
// small tmpfs made here) fails the run with one error line and leaves the folder as it was.
#include <dirent.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "test_support.h"

namespace {

using footholds::testing::absentOrEmpty;
using footholds::testing::exists;
using footholds::testing::makeTempDir;
using footholds::testing::removeTree;
using footholds::testing::runFootholds;
using footholds::testing::slurp;
using nlohmann::json;

const std::string kCloud = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";
const std::string kPush = " --com 1.6,0.85,1.5 --sensor-origin -0.029,-0.006,0.988";

/// The width and height in a PNG's header (0, 0 when it is not one).
std::pair<int, int> pngSize(const std::string& png) {
  if (png.size() < 24 || png.compare(1, 3, "PNG") != 0) return {0, 0};
  auto be = [&](std::size_t at) {
    int v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = v * 256 + static_cast<unsigned char>(png[at + i]);
    return v;
  };
  return {be(16), be(20)};
}

/// "" when the folder's footholds.json and its images are one run's, else what is wrong.
std::string mismatch(const std::string& dir) {
  const json m = json::parse(slurp(dir + "/footholds.json"));
  if (!m["report"]["images"].get<bool>())
    return exists(dir + "/report.png") || exists(dir + "/topdown.png")
               ? "images beside a map made without them"
               : "";
  for (const char* view : {"side_view", "top_view"}) {
    const json& v = m["report"][view];
    const std::string png = slurp(dir + "/" + v["file"].get<std::string>());
    if (png.size() != v["bytes"].get<std::size_t>())
      return v["file"].get<std::string>() + " has " + std::to_string(png.size()) +
             " bytes, the map says " + std::to_string(v["bytes"].get<std::size_t>());
    if (pngSize(png) != std::make_pair(v["width"].get<int>(), v["height"].get<int>()))
      return v["file"].get<std::string>() + " is not the size the map says";
  }
  return "";
}

std::vector<std::string> temporaries(const std::string& dir) {
  std::vector<std::string> out;
  DIR* d = ::opendir(dir.c_str());
  while (const dirent* e = d ? ::readdir(d) : nullptr)
    if (std::string(e->d_name).find(".tmp.") != std::string::npos) out.push_back(e->d_name);
  if (d) ::closedir(d);
  return out;
}

/// Starts `footholds ARGS` (its own process, output discarded); returns its PID.
pid_t start(const std::string& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c",
            ("exec " + std::string(FOOTHOLDS_CLI) + " " + args + " >/dev/null 2>&1").c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

int finish(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

class Outputs : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = makeTempDir("footholds_outputs_");
    std::ofstream(dir_ + "/small.yaml") << "report: {width: 640, height: 480}\n";
  }
  void TearDown() override { removeTree(dir_); }
  /// Run A: default images, push 1.2 m/s; run B: 640 x 480 images, push 0.9 m/s.
  std::string runA(const std::string& out) const {
    return "run " + kCloud + kPush + " --vel 1.2,0,0 -q --out " + out;
  }
  std::string runB(const std::string& out) const {
    return "run " + kCloud + kPush + " --vel 0.9,0,0 -q --config " + dir_ + "/small.yaml --out " +
           out;
  }
  std::string dir_;
};

/// Runs `footholds ARGS` as a process that first plants, for its own PID, a link named
/// DIR/NAME.tmp.PID to `victim` for each of `names` (what an attacker with the folder could do
/// just before `exec footholds`); returns its exit code.
int runWithPlantedLinks(const std::string& args, const std::string& dir,
                        const std::vector<std::string>& names, const std::string& victim) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    for (const std::string& n : names)
      if (::symlink(victim.c_str(),
                    (dir + "/" + n + ".tmp." + std::to_string(::getpid())).c_str()) != 0)
        ::_exit(126);
    ::execl("/bin/sh", "sh", "-c",
            ("exec " + std::string(FOOTHOLDS_CLI) + " " + args + " >/dev/null 2>&1").c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return finish(pid);
}

bool isLink(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

TEST_F(Outputs, APlantedLinkAtATemporarysNameIsNeverWrittenThrough) {
  const std::string victim = dir_ + "/victim.txt";
  std::ofstream(victim) << "precious\n";
  // A run: its map and images.
  const std::string out = dir_ + "/o";
  ASSERT_EQ(::mkdir(out.c_str(), 0755), 0);
  EXPECT_EQ(
      runWithPlantedLinks(runA(out), out, {"footholds.json", "report.png", "topdown.png"}, victim),
      0);
  EXPECT_EQ(slurp(victim), "precious\n");
  for (const char* f : {"footholds.json", "report.png", "topdown.png"}) {
    EXPECT_FALSE(isLink(out + "/" + f)) << f;
    EXPECT_TRUE(exists(out + "/" + f)) << f;
  }
  EXPECT_EQ(mismatch(out), "");
  EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
  // capture --out, and --save-octomap.
  const std::string sample =
      std::string(FOOTHOLDS_SOURCE_DIR) + "/datasets/capture/fig9_uneven.json";
  EXPECT_EQ(runWithPlantedLinks("capture " + sample + " --out " + dir_ + "/c.json", dir_,
                                {"c.json"}, victim),
            0);
  EXPECT_EQ(slurp(victim), "precious\n");
  EXPECT_FALSE(isLink(dir_ + "/c.json"));
  EXPECT_EQ(
      runWithPlantedLinks(runA(dir_ + "/o2") + " --no-images --save-octomap " + dir_ + "/m.bt",
                          dir_, {"m.bt"}, victim),
      0);
  EXPECT_EQ(slurp(victim), "precious\n");
  EXPECT_FALSE(isLink(dir_ + "/m.bt"));
}

TEST_F(Outputs, TwoConcurrentRunsIntoOneFolderLeaveOneRunsFiles) {
  const std::string out = dir_ + "/out";
  for (int round = 0; round < 4; ++round) {
    const pid_t a = start(runA(out)), b = start(runB(out));
    ASSERT_EQ(finish(a), 0);
    ASSERT_EQ(finish(b), 0);
    EXPECT_EQ(mismatch(out), "") << "round " << round;
    EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
  }
  // A run without images into the folder takes the earlier images away with it.
  ASSERT_EQ(runFootholds(runA(out) + " --no-images", dir_).code, 0);
  EXPECT_FALSE(exists(out + "/report.png"));
  EXPECT_EQ(mismatch(out), "");
}

TEST_F(Outputs, AKilledRunNeverLeavesItsImagesBesideAnotherMap) {
  const std::string out = dir_ + "/out";
  // Run B's time, warm (a cold first run takes longer than the kills below would reach).
  ASSERT_EQ(runFootholds(runB(dir_ + "/warm"), dir_).code, 0);
  auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(runFootholds(runB(dir_ + "/warm"), dir_).code, 0);
  const auto whole = std::chrono::steady_clock::now() - t0;
  ASSERT_EQ(runFootholds(runA(out), dir_).code, 0);
  const std::string first = slurp(out + "/footholds.json");
  // Kill run B at 16 moments across its run time (from a tenth of it: some surely before its
  // outputs, whatever the load), the last ones while it writes them.
  int kept = 0;
  for (int i = 0; i < 16; ++i) {
    const pid_t b = start(runB(out));
    std::this_thread::sleep_for(whole * (0.1 + 1.3 * i / 16.0));
    ::kill(b, SIGKILL);
    finish(b);
    if (!exists(out + "/footholds.json")) continue;  // killed between two renames: incomplete
    EXPECT_EQ(mismatch(out), "") << "after a kill at " << i;
    kept += slurp(out + "/footholds.json") == first;
  }
  EXPECT_GT(kept, 0) << "no kill came before the outputs: the test did not test";
  // The next run cleans what the killed ones left.
  ASSERT_EQ(runFootholds(runA(out), dir_).code, 0);
  EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
  EXPECT_EQ(mismatch(out), "");
}

TEST_F(Outputs, ANameThatIsNotUtf8IsWrittenWithReplacementCharacters) {
  // A file name in another encoding (byte 0xFF): the maps are valid JSON, the byte written as
  // U+FFFD, instead of an internal error that left the images' temporaries behind.
  const std::string cloud = dir_ +
                            "/st\xff"
                            "airs.pcd";
  ASSERT_EQ(std::system(("cp '" + kCloud + "' '" + cloud + "'").c_str()), 0);
  const std::string out = dir_ + "/out";
  const auto r =
      runFootholds("run '" + cloud + "'" + kPush + " --vel 1.2,0,0 -q --out " + out, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json m = json::parse(slurp(out + "/footholds.json"));
  EXPECT_EQ(m["input"]["cloud"], dir_ +
                                     "/st\xef\xbf\xbd"
                                     "airs.pcd");
  EXPECT_EQ(mismatch(out), "");
  EXPECT_TRUE(temporaries(out).empty());
  const auto s = runFootholds(
      "slice '" + cloud + "'" + kPush + " --vel 1.2,0,0 -q --out " + dir_ + "/profile.json", dir_);
  ASSERT_EQ(s.code, 0) << s.err;
  EXPECT_EQ(json::parse(slurp(dir_ + "/profile.json"))["input"]["cloud"], m["input"]["cloud"]);
}

class FullDisk : public Outputs {
 protected:
  void SetUp() override {
    Outputs::SetUp();
    disk_ = dir_ + "/disk";
    ::mkdir(disk_.c_str(), 0755);
    if (::mount("footholds-test", disk_.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=2m") != 0)
      GTEST_SKIP() << "cannot mount a 2 MiB tmpfs here (" << std::strerror(errno)
                   << "; needs root and CAP_SYS_ADMIN): the full-disk case is not tested";
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
    Outputs::TearDown();
  }
  /// Fills the disk until `left` bytes are free.
  void fillLeaving(std::size_t left) {
    struct statvfs s {};
    ASSERT_EQ(::statvfs(disk_.c_str(), &s), 0);
    const std::size_t free = static_cast<std::size_t>(s.f_bavail) * s.f_frsize;
    if (free <= left) return;
    std::ofstream(disk_ + "/filler", std::ios::binary | std::ios::app)
        << std::string(free - left, 'f');
  }
  std::string disk_;
  bool mounted_ = false;
};

TEST_F(FullDisk, ARunThatDoesNotFitLeavesTheFolderAsItWas) {
  // The images' sizes, from the same run elsewhere.
  ASSERT_EQ(runFootholds(runA(dir_ + "/ref"), dir_).code, 0);
  const std::size_t side = slurp(dir_ + "/ref/report.png").size();
  ASSERT_GT(slurp(dir_ + "/ref/topdown.png").size(), 32768u);
  const std::string out = disk_ + "/out";
  ASSERT_EQ(runFootholds(runA(out) + " --no-images", dir_).code, 0);
  const std::string before = slurp(out + "/footholds.json");
  // Room for report.png (whole pages) and a little more: topdown.png does not fit.
  fillLeaving((side / 4096 + 2) * 4096);
  const auto r = runFootholds(runA(out), dir_);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_EQ(r.err.rfind("footholds: error: cannot write '" + out + "/", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_EQ(slurp(out + "/footholds.json"), before);
  EXPECT_FALSE(exists(out + "/report.png"));
  EXPECT_FALSE(exists(out + "/topdown.png"));
  EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
  // Into a new folder on the full disk: nothing at all, and the same for a saved map.
  const auto fresh = runFootholds(runA(disk_ + "/fresh"), dir_);
  EXPECT_EQ(fresh.code, 3) << fresh.err;
  EXPECT_TRUE(absentOrEmpty(disk_ + "/fresh"));
  fillLeaving(4096);
  const auto saved =
      runFootholds(runA(disk_ + "/saved") + " --save-octomap " + disk_ + "/m.bt", dir_);
  EXPECT_EQ(saved.code, 3) << saved.err;
  EXPECT_NE(saved.err.find("m.bt"), std::string::npos) << saved.err;
  EXPECT_FALSE(exists(disk_ + "/m.bt"));
  EXPECT_TRUE(absentOrEmpty(disk_ + "/saved"));
  EXPECT_TRUE(temporaries(disk_).empty()) << temporaries(disk_).front();
}

}  // namespace
