#include "pipeline/files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "common/error.h"
#include "perception/atomic_file.h"

namespace footholds::pipeline {

std::string readFile(const std::string& path, std::size_t limit) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw Error(ErrorKind::kInput, "cannot read '" + path + "': " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) {
    throw Error(ErrorKind::kInput, "cannot read '" + path + "': it is a directory");
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw Error(ErrorKind::kInput, "cannot read '" + path + "': " + std::strerror(errno));
  std::string out;
  if (S_ISREG(st.st_mode) && static_cast<std::size_t>(st.st_size) <= limit)
    out.reserve(static_cast<std::size_t>(st.st_size));
  char buf[1 << 16];
  bool error = false;
  for (;;) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f);
    if (out.size() + n > limit) {
      std::fclose(f);
      char b[96];
      std::snprintf(b, sizeof b, "longer than %zu MiB", limit >> 20);
      throw Error(ErrorKind::kInput,
                  "cannot read '" + path + "': " + b + " (is it a device or an endless stream?)");
    }
    out.append(buf, n);
    if (n < sizeof buf) {
      error = std::ferror(f) != 0;
      break;
    }
  }
  std::fclose(f);
  if (error) throw Error(ErrorKind::kInput, "cannot read '" + path + "': read error");
  return out;
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  perception::writeViaTemporary(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    return static_cast<bool>(out);
  });
}

void makeOutputDirectory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    throw Error(ErrorKind::kInput, "cannot use '" + dir + "' as the output directory" +
                                       (ec ? ": " + ec.message() : ""));
  }
}

}  // namespace footholds::pipeline
