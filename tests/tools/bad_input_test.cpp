// The bad-input corpus (tests/bad_inputs/cases.tsv) through the CLI: every case gets its
// documented exit code and one clear line naming the problem, and leaves no output behind.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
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

const std::string kCorpus = std::string(FOOTHOLDS_SOURCE_DIR) + "/tests/bad_inputs";
const std::string kStairs = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";

std::string replaceAll(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t p = 0; (p = s.find(from, p)) != std::string::npos; p += to.size())
    s.replace(p, from.size(), to);
  return s;
}

struct Case {
  std::string command, file, fragment;
  int code = 0;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  std::istringstream in(slurp(kCorpus + "/cases.tsv"));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream ls(line);
    Case c;
    std::string code;
    std::getline(ls, c.command, '\t');
    std::getline(ls, c.file, '\t');
    std::getline(ls, code, '\t');
    std::getline(ls, c.fragment, '\t');
    c.code = std::stoi(code);
    out.push_back(c);
  }
  return out;
}

/// Runs a command line; returns the exit code, stderr and stdout.
int run(const std::string& args, const std::string& dir, std::string& err, std::string& out) {
  const footholds::testing::CliRun r = runFootholds(args, dir);
  err = r.err;
  out = r.out;
  return r.code;
}

TEST(BadInputs, EveryCaseGetsItsCodeAndOneLine) {
  const std::string dir = makeTempDir("footholds_bad_");
  const std::vector<Case> all = cases();
  ASSERT_GE(all.size(), 20u);
  for (const Case& c : all) {
    const std::string out = dir + "/out";
    std::string cmd = replaceAll(c.command, "{file}", kCorpus + "/" + c.file);
    cmd = replaceAll(replaceAll(cmd, "{out}", out), "{stairs}", kStairs);
    std::string err, stdout_text;
    const int code = run(cmd, dir, err, stdout_text);
    EXPECT_EQ(code, c.code) << c.file << ": " << err;
    EXPECT_EQ(err.rfind("footholds: error: ", 0), 0u) << c.file << ": " << err;
    EXPECT_EQ(err.find('\n'), err.size() - 1) << c.file << ": more than one line: " << err;
    EXPECT_NE(err.find(c.fragment), std::string::npos) << c.file << ": " << err;
    EXPECT_TRUE(stdout_text.empty()) << c.file;
    EXPECT_TRUE(absentOrEmpty(out)) << c.file << " left output behind";
    removeTree(out);
  }
  removeTree(dir);
}

TEST(BadInputs, UnreadableFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file: permissions cannot be tested";
  const std::string dir = makeTempDir("footholds_perm_"), f = dir + "/locked.pcd";
  std::ofstream(f) << slurp(kCorpus + "/wrong_header_count.pcd");
  ::chmod(f.c_str(), 0);
  std::string err, out;
  EXPECT_EQ(run("run " + f + " --com 0,0,1 --vel 1,0,0 --out " + dir + "/o2", dir, err, out), 3);
  EXPECT_NE(err.find("Permission denied"), std::string::npos) << err;
  removeTree(dir);
}

TEST(BadInputs, EndlessTextInputsAreRefusedNotReadForever) {
  // /dev/zero as a configuration, a manifest, a capture problem or a profile: one error line,
  // exit 3, within seconds (once it read 256 MiB), nothing written.
  const std::string dir = makeTempDir("footholds_endless_");
  const std::string out = dir + "/out";
  for (const std::string& cmd :
       {"run " + kStairs + " --com 1.6,0.85,1.5 --vel 1,0,0 --config /dev/zero --out " + out,
        "batch /dev/zero --out " + out, "capture /dev/zero --output " + out + "/r.json",
        "terrain /dev/zero --out " + out + "/t.json"}) {
    std::string err, stdout_text;
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(run(cmd, dir, err, stdout_text), 3) << cmd << ": " << err;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0)
        << cmd;
    EXPECT_EQ(err,
              "footholds: error: cannot read '/dev/zero': longer than 256 MiB (is it a "
              "device or an endless stream?)\n")
        << cmd;
    EXPECT_TRUE(absentOrEmpty(out)) << cmd;
  }
  // A pipe that ends is read as a file is (a shell's process substitution).
  const std::string fifo = dir + "/config.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { std::ofstream(fifo) << "report: {images: false}\n"; });
  std::string err, stdout_text;
  EXPECT_EQ(run("run " + kStairs + " --com 1.6,0.85,1.5 --vel 1.2,0,0 --config " + fifo +
                    " -q --out " + out,
                dir, err, stdout_text),
            0)
      << err;
  writer.join();
  EXPECT_TRUE(footholds::testing::exists(out + "/footholds.json"));
  EXPECT_FALSE(footholds::testing::exists(out + "/report.png"));
  removeTree(dir);
}

TEST(BadInputs, AMapOfHugePrunedLeavesSlicesInTime) {
  // 61 bytes: the root's 8 children occupied leaves of 655 m a side. The slice once visited
  // each leaf's (2^15)^3 voxels; now only those in the strip. The CoM is inside the solid
  // cube: the CoM-below-terrain error, exit 2 (it was once a terrain of 2 vertices).
  const std::string dir = makeTempDir("footholds_leaves_");
  std::string err, stdout_text;
  const auto t0 = std::chrono::steady_clock::now();
  const int code =
      run("run " + kCorpus + "/huge_leaves.bt --com 0.2,0,1 --vel 1,0,0 -q --out " + dir + "/out",
          dir, err, stdout_text);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("--com is below the terrain"), std::string::npos) << err;
  EXPECT_FALSE(exists(dir + "/out/footholds.json")) << err;
  removeTree(dir);
}

TEST(BadInputs, AMapThatCannotBeSavedLeavesNoOtherOutput) {
  // --save-octomap into a folder that does not exist: one error line, exit 3, and neither the
  // map nor footholds.json, report.png or topdown.png (they were once written first).
  const std::string dir = makeTempDir("footholds_save_");
  for (const std::string& cmd :
       {"run " + kStairs + " --com 1.6,0.85,1.5 --vel 1.2,0,0 --out " + dir + "/out",
        "slice " + kStairs + " --com 1.6,0.85,1.5 --vel 1.2,0,0 --out " + dir + "/out/p.json",
        "atlas " + kStairs + " --com 1.6,0.85,1.5 --speeds 1:1.5:0.5 --directions 4 --out " + dir +
            "/out"}) {
    std::string err, stdout_text;
    EXPECT_EQ(run(cmd + " --save-octomap " + dir + "/missing/m.bt", dir, err, stdout_text), 3)
        << cmd << ": " << err;
    EXPECT_EQ(err, "footholds: error: cannot write '" + dir +
                       "/missing/m.bt': No such file or directory\n")
        << cmd;
    EXPECT_TRUE(absentOrEmpty(dir + "/out")) << cmd;
  }
  removeTree(dir);
}

}  // namespace
