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

namespace {

const std::string kCorpus = std::string(FOOTHOLDS_SOURCE_DIR) + "/tests/bad_inputs";
const std::string kStairs = std::string(FOOTHOLDS_REAL_DATA) + "/ori_entrance_stairs_06.pcd";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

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
  const int st = std::system(
      (std::string(FOOTHOLDS_CLI) + " " + args + " >" + dir + "/o 2>" + dir + "/e").c_str());
  err = slurp(dir + "/e");
  out = slurp(dir + "/o");
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

bool absentOrEmpty(const std::string& d) {
  struct stat st {};
  if (::stat(d.c_str(), &st) != 0) return true;
  return std::system(("test -z \"$(ls -A '" + d + "')\"").c_str()) == 0;
}

TEST(BadInputs, EveryCaseGetsItsCodeAndOneLine) {
  char tmpl[] = "/tmp/footholds_bad_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl;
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
    std::system(("rm -rf '" + out + "'").c_str());
  }
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST(BadInputs, UnreadableFile) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file: permissions cannot be tested";
  char tmpl[] = "/tmp/footholds_perm_XXXXXX";
  ASSERT_NE(::mkdtemp(tmpl), nullptr);
  const std::string dir = tmpl, f = dir + "/locked.pcd";
  std::ofstream(f) << slurp(kCorpus + "/wrong_header_count.pcd");
  ::chmod(f.c_str(), 0);
  std::string err, out;
  EXPECT_EQ(run("run " + f + " --com 0,0,1 --vel 1,0,0 --out " + dir + "/o2", dir, err, out), 3);
  EXPECT_NE(err.find("Permission denied"), std::string::npos) << err;
  std::system(("rm -rf '" + dir + "'").c_str());
}

}  // namespace
