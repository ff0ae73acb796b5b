#include "perception/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/error.h"

namespace footholds::perception {

namespace {

/// The last temporaries this process created (a ring; each path NUL-terminated), for
/// removeOwnTemporaries. A renamed one is simply no longer there.
constexpr int kTracked = 64;
constexpr std::size_t kPathMax = 4096;
char g_temporaries[kTracked][kPathMax];
std::atomic<int> g_next{0};

}  // namespace

int createNewFile(const std::string& path) {
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) return -1;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd >= 0 && path.size() + 2 <= kPathMax) {  // the mark, the path, its NUL
    char* slot = g_temporaries[g_next.fetch_add(1) % kTracked];
    slot[0] = '\0';
    std::memcpy(slot + 1, path.c_str(), path.size() + 1);
    slot[0] = '/';  // written last: a signal never sees half a path
  }
  return fd;
}

void removeOwnTemporaries() noexcept {
  for (auto& slot : g_temporaries)
    if (slot[0] == '/') ::unlink(slot + 1);
}

void writeViaTemporary(const std::string& path,
                       const std::function<bool(const std::string& tmp)>& write,
                       const std::string& suffix) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + suffix;
  const int fd = createNewFile(tmp);
  if (fd < 0) {
    const std::string why = std::strerror(errno);
    throw Error(ErrorKind::kInput, "cannot write '" + path + "': " + why);
  }
  ::close(fd);
  bool ok = false;
  try {
    ok = write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  const std::string why = ok ? "" : std::strerror(errno);
  if (!ok) {
    std::remove(tmp.c_str());
    throw Error(ErrorKind::kInput, "cannot write '" + path + "'" + (why.empty() ? "" : ": " + why));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    throw Error(ErrorKind::kInput, "cannot write '" + path + "': " + reason);
  }
}

}  // namespace footholds::perception
