// Internal: what the file readers of perception/io/ share (a file's bytes where they lie, its
// errors, the points read in place). Include only from perception's .cpp files.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>

#include "perception/detail/impl.h"

namespace footholds::perception::io {

/// The input error "cannot load 'PATH': WHAT".
[[noreturn]] inline void bad(const std::string& path, const std::string& what) {
  detail::badInput(path, what);
}

/// x, y or z declared with another type, size or count than one float32 (every format).
[[noreturn]] inline void notFloat32(const std::string& path, const std::string& field) {
  bad(path, "field '" + field + "' is not a single 32-bit float (only float32 x, y, z are read)");
}

/// A header word or field name as it may be shown in a message: printable, short.
std::string shown(const std::string& w);

/// A little-endian float32 at `p` (PCD and PLY binary data are little-endian, as this host).
inline float floatAt(const char* p) {
  float v;
  std::memcpy(&v, p, 4);
  return v;
}

/// An anonymous buffer on huge pages where they are to be had, for a file's data.
class HugeBuffer {
 public:
  explicit HugeBuffer(std::size_t bytes);
  ~HugeBuffer();
  HugeBuffer(const HugeBuffer&) = delete;
  HugeBuffer& operator=(const HugeBuffer&) = delete;
  [[nodiscard]] char* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  char* data_ = nullptr;
  std::size_t size_;
  std::size_t mapped_ = 0;
};

/// An open file descriptor, closed on scope exit.
struct Fd {
  int fd;
  explicit Fd(const std::string& path);
  ~Fd();
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
};

/// Reads `bytes` at `offset` into `out`; false when the file ends first.
bool preadAll(int fd, char* out, std::size_t bytes, std::uint64_t offset);

/// Fills `c` from fixed-size records of `rec` bytes at `offset` of the file, x, y, z float32
/// (little-endian) at byte offsets `at` in each: whole records, a few hundred KiB at a time,
/// into one small buffer (a file that cannot be mapped). `truncated`: the error if the file
/// ends first.
void readRecords(const std::string& path, int fd, std::uint64_t offset, std::size_t rec,
                 const std::array<std::uint64_t, 3>& at, PclCloud* c, const char* truncated);

/// A regular file mapped read-only: its bytes where they lie in the page cache (nothing read
/// into fresh memory). The mapping lasts as long as the last cloud read from it.
class MappedFile {
 public:
  /// Null when the file cannot be mapped (not a regular file: a pipe, a device; or mmap
  /// refused): the readers then read it as a stream.
  static std::shared_ptr<const MappedFile> open(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  [[nodiscard]] const char* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  MappedFile(const char* data, std::size_t size) : data_(data), size_(size) {}
  const char* data_;
  std::size_t size_;
};

/// Points stored as fixed-size records of `rec` bytes from byte `offset` of a mapped file,
/// x, y, z float32 at byte offsets `at` of each (binary PCD, the common binary PLY).
/// @throws Error (input) when the file is too short for them.
std::shared_ptr<const PointSource> mappedRecords(const std::string& path,
                                                 std::shared_ptr<const MappedFile> file,
                                                 std::uint64_t offset, std::size_t rec,
                                                 const std::array<std::uint64_t, 3>& at,
                                                 std::size_t n, std::uint32_t width,
                                                 std::uint32_t height);

/// Points stored field by field in a buffer (binary_compressed PCD once decompressed): x, y, z
/// float32 columns from byte offsets `at`.
std::shared_ptr<const PointSource> columns(std::shared_ptr<const HugeBuffer> data,
                                           const std::array<std::uint64_t, 3>& at, std::size_t n,
                                           std::uint32_t width, std::uint32_t height);

/// Silences std::cout and std::cerr while alive (OctoMap's progress and its messages on a
/// failed read, whose return value is what we report); one at a time, as batch workers load
/// maps in parallel, and restored on every way out, exceptions included.
class SilencedStreams {
 public:
  SilencedStreams()
      : lock_(mutex()), out_(std::cout.rdbuf(nullptr)), err_(std::cerr.rdbuf(nullptr)) {}
  ~SilencedStreams() {
    std::cout.rdbuf(out_);
    std::cerr.rdbuf(err_);
  }
  SilencedStreams(const SilencedStreams&) = delete;
  SilencedStreams& operator=(const SilencedStreams&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::streambuf* out_;
  std::streambuf* err_;
};

/// The readers, one a format (perception/io/pcd.cpp, ply.cpp, octomap_file.cpp). @throws
/// Error (input) naming the file and what is wrong.
LoadedInput loadPcd(const std::string& path);
LoadedInput loadPly(const std::string& path);
LoadedInput loadOctomap(const std::string& path, const std::string& ext);

}  // namespace footholds::perception::io
