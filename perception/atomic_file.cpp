#include "perception/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/error.h"

namespace footholds::perception {

void writeViaTemporary(const std::string& path,
                       const std::function<bool(const std::string& tmp)>& write,
                       const std::string& suffix) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + suffix;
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
