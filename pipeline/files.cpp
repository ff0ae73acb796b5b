#include "pipeline/files.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ext/stdio_filebuf.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <thread>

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

namespace {

[[noreturn]] void cannotWrite(const std::string& path, int err) {
  throw Error(ErrorKind::kInput, "cannot write '" + path + "': " + std::strerror(err));
}

/// Writes a file through a buffered stream; returns 0 or the errno of the failure (a full disk
/// may show only when the buffer is flushed).
int writeStream(const std::string& path, const std::function<void(std::ostream&)>& write) {
  // Created new, never opened through what lay at the name (a planted link or file).
  errno = 0;
  const int fd = perception::createNewFile(path);
  if (fd < 0) return errno ? errno : EIO;
  __gnu_cxx::stdio_filebuf<char> file(fd, std::ios::out | std::ios::binary, std::size_t{1} << 20);
  std::ostream out(&file);
  write(out);
  out.flush();
  if (!out) return errno ? errno : EIO;
  return file.close() ? 0 : (errno ? errno : EIO);
}

/// The PID in a temporary's name NAME.tmp.PID for one of `names`, or 0 when it is not one.
long temporaryPid(const std::string& name, const std::vector<std::string>& names) {
  const auto at = name.rfind(".tmp.");
  if (at == std::string::npos || at == 0 ||
      std::find(names.begin(), names.end(), name.substr(0, at)) == names.end())
    return 0;
  long pid = 0;
  std::size_t i = at + 5, digits = 0;
  for (; i < name.size() && name[i] >= '0' && name[i] <= '9' && digits < 10; ++i, ++digits)
    pid = pid * 10 + (name[i] - '0');
  return digits > 0 && i == name.size() ? pid : 0;
}

/// Removes the temporaries of `names` left by processes that no longer run (a footholds
/// process killed while writing into `dir`); no other file is touched.
void removeStaleTemporaries(const std::string& dir, const std::vector<std::string>& names) {
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    const long pid = temporaryPid(name, names);
    if (pid > 0 && pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)
      stale.push_back(name);
  }
  ::closedir(d);
  for (const std::string& name : stale) ::unlink((dir + "/" + name).c_str());
}

/// An exclusive lock on the directory itself, released when this goes out of scope.
class DirectoryLock {
 public:
  explicit DirectoryLock(const std::string& dir) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) cannotWrite(dir, errno);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno != EWOULDBLOCK && errno != EINTR) {
        ::close(fd_);
        cannotWrite(dir, errno);
      }
      if (std::chrono::steady_clock::now() > until) {
        ::close(fd_);
        throw Error(ErrorKind::kInput,
                    "cannot write into '" + dir + "': another process has kept it locked for 60 s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ~DirectoryLock() { ::close(fd_); }  // closing releases the lock
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

void writeOutputSet(const std::string& dir, const std::vector<OutputFile>& files,
                    const std::vector<std::string>& set) {
  makeOutputDirectory(dir);
  const DirectoryLock lock(dir);
  std::vector<std::string> names = set;
  for (const OutputFile& f : files) names.push_back(f.name);
  removeStaleTemporaries(dir, names);
  const std::string suffix = ".tmp." + std::to_string(::getpid());
  std::vector<std::string> written;
  auto undo = [&] {
    for (const std::string& t : written) ::unlink(t.c_str());
  };
  for (const OutputFile& f : files) {
    const std::string tmp = dir + "/" + f.name + suffix;
    written.push_back(tmp);
    int err = 0;
    try {  // a document that fails as it is made leaves nothing either
      err = writeStream(
          tmp, f.write ? f.write : [&](std::ostream& out) { out << f.content; });
    } catch (...) {
      undo();
      throw;
    }
    if (err) {
      undo();
      cannotWrite(dir + "/" + f.name, err);
    }
  }
  if (files.empty()) return;
  const std::string marker = dir + "/" + files.back().name;
  if (::unlink(marker.c_str()) != 0 && errno != ENOENT) {
    const int err = errno;
    undo();
    cannotWrite(marker, err);
  }
  for (const std::string& name : set) {
    const bool ours = std::any_of(files.begin(), files.end(),
                                  [&](const OutputFile& f) { return f.name == name; });
    if (!ours) ::unlink((dir + "/" + name).c_str());
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string path = dir + "/" + files[i].name;
    if (std::rename(written[i].c_str(), path.c_str()) != 0) {
      const int err = errno;
      undo();
      cannotWrite(path, err);
    }
  }
}

void writeStreamAtomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  perception::writeViaTemporary(path, [&](const std::string& tmp) {
    const int err = writeStream(tmp, write);
    errno = err;
    return err == 0;
  });
}

void writeFileAtomically(const std::string& path, const std::string& content) {
  writeStreamAtomically(path, [&](std::ostream& out) { out << content; });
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
