// The bad-input corpus (tests/bad_inputs/cases.tsv) through the CLI: every case gets its
// documented exit code and one clear line naming the problem, and leaves no output behind.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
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

}  // namespace
