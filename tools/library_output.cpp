#include "tools/library_output.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <streambuf>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FOOTHOLDS_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FOOTHOLDS_SANITIZED 1
#endif
#ifdef FOOTHOLDS_SANITIZED
#include <sanitizer/common_interface_defs.h>
#endif

namespace footholds::tools {
namespace {

int g_real = -1;      // the real stderr (a duplicate of the original descriptor 2)
int g_captured = -1;  // the memory file descriptor 2 now writes to

/// An unbuffered stream buffer writing to a file descriptor.
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd) {}

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char ch = traits_type::to_char_type(c);
    return xsputn(&ch, 1) == 1 ? c : traits_type::eof();
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::streamsize done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd_, s + done, static_cast<std::size_t>(n - done));
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) break;
      done += w;
    }
    return done;
  }

 private:
  int fd_;
};

/// On a crash: the tail of what was captured (a library's last words, a sanitizer's report)
/// to the real stderr, then the default action. Only async-signal-safe calls.
void onCrash(int sig) {
  const off_t end = ::lseek(g_captured, 0, SEEK_END);
  constexpr off_t kTail = 64 * 1024;
  char buf[4096];
  for (off_t at = end > kTail ? end - kTail : 0; at < end;) {
    const ssize_t n = ::pread(g_captured, buf, sizeof buf, at);
    if (n <= 0) break;
    if (::write(g_real, buf, static_cast<std::size_t>(n)) < 0) break;
    at += n;
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

std::ostream& captureLibraryOutput() {
  static std::ostream* real = []() -> std::ostream* {
    const char* mode = std::getenv("FOOTHOLDS_LIBRARY_OUTPUT");
    if (mode && std::strcmp(mode, "stderr") == 0) return &std::cerr;
    const int mem = ::memfd_create("footholds-library-output", MFD_CLOEXEC);
    if (mem < 0) return &std::cerr;
    std::fflush(stderr);
    const int saved = ::fcntl(2, F_DUPFD_CLOEXEC, 3);
    if (saved < 0 || ::dup2(mem, 2) < 0) {
      ::close(mem);
      if (saved >= 0) ::close(saved);
      return &std::cerr;
    }
    g_real = saved;
    g_captured = mem;
#ifdef FOOTHOLDS_SANITIZED
    __sanitizer_set_report_fd(reinterpret_cast<void*>(static_cast<std::intptr_t>(saved)));
#endif
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) {
      struct sigaction sa {};
      sa.sa_handler = onCrash;
      sa.sa_flags = SA_RESETHAND | SA_NODEFER;
      ::sigaction(sig, &sa, nullptr);
    }
    static FdBuf buf(saved);
    static std::ostream stream(&buf);
    return &stream;
  }();
  return *real;
}

LibraryLines libraryOutput(std::size_t keep) {
  LibraryLines out;
  if (g_captured < 0) return out;
  std::fflush(stderr);
  std::cerr.flush();
  std::string line;
  char buf[65536];
  off_t at = 0;
  bool open_line = false, escape = false;
  for (;;) {
    const ssize_t n = ::pread(g_captured, buf, sizeof buf, at);
    if (n <= 0) break;
    at += n;
    for (ssize_t i = 0; i < n; ++i) {
      if (buf[i] == '\n') {
        if (out.first.size() < keep && !line.empty()) out.first.push_back(line);
        out.total += open_line || !line.empty();
        line.clear();
        open_line = false;
      } else if (escape) {  // a terminal's colour sequence: ESC [ ... letter
        escape = !std::isalpha(static_cast<unsigned char>(buf[i]));
      } else if (buf[i] == '\033') {
        escape = true;
      } else if (static_cast<unsigned char>(buf[i]) >= 0x20 || buf[i] == '\t') {
        open_line = true;
        if (out.first.size() < keep && line.size() < 400) line.push_back(buf[i]);
      }
    }
  }
  if (open_line) {
    if (out.first.size() < keep && !line.empty()) out.first.push_back(line);
    ++out.total;
  }
  return out;
}

std::string libraryOutputNote() {
  const LibraryLines lib = libraryOutput(1);
  if (lib.total == 0 || lib.first.empty()) return "";
  std::string first = lib.first.front();
  std::replace(first.begin(), first.end(), '\t', ' ');
  if (first.size() > 200) first = first.substr(0, 200) + "...";
  std::string note = " (library output: " + first;
  if (lib.total > 1) note += "; and " + std::to_string(lib.total - 1) + " more lines";
  return note + ")";
}

}  // namespace footholds::tools
