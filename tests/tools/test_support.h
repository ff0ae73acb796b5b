// What the CLI integration tests share: files, scratch folders, and running the binary.
#pragma once

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace footholds::testing {

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

/// A folder that is missing or holds nothing (a failed run must leave no output).
inline bool absentOrEmpty(const std::string& dir) {
  return !exists(dir) || std::system(("test -z \"$(ls -A '" + dir + "')\"").c_str()) == 0;
}

/// A fresh folder /tmp/<prefix>XXXXXX.
inline std::string makeTempDir(const std::string& prefix) {
  std::string tmpl = "/tmp/" + prefix + "XXXXXX";
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

inline void removeTree(const std::string& dir) { std::system(("rm -rf '" + dir + "'").c_str()); }

struct CliRun {
  int code = -1;
  std::string out, err;
};

/// Runs `footholds ARGS` (the binary under test), its output captured in files in `scratch`;
/// `env` ("NAME=VALUE "...) is put before the command.
inline CliRun runFootholds(const std::string& args, const std::string& scratch,
                           const std::string& env = "") {
  const std::string o = scratch + "/stdout", e = scratch + "/stderr";
  const int st =
      std::system((env + std::string(FOOTHOLDS_CLI) + " " + args + " >" + o + " 2>" + e).c_str());
  CliRun r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

}  // namespace footholds::testing
