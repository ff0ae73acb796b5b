// A file's bytes where they lie, and the clouds read from them in place (perception/io/common.h).
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "perception/io/common.h"

namespace footholds::perception::io {

std::string shown(const std::string& w) {
  std::string o;
  for (char c : w.substr(0, 24)) o.push_back(std::isprint(static_cast<unsigned char>(c)) ? c : '?');
  return o;
}

HugeBuffer::HugeBuffer(std::size_t bytes) : size_(bytes) {
  if (bytes == 0) return;
  // A huge page backs only a 2 MiB-aligned stretch of the mapping: a large buffer starts on
  // such a boundary (the mapping a huge page longer, its unused ends given back).
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const bool huge = bytes >= kHuge;
  const std::size_t len = huge ? bytes + kHuge : bytes;
  void* p = ::mmap(nullptr, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  auto* base = static_cast<char*>(p);
  data_ = base;
  mapped_ = len;
  if (huge) {
    const auto at = reinterpret_cast<std::uintptr_t>(base);
    const std::uintptr_t aligned = (at + kHuge - 1) & ~(kHuge - 1);
    data_ = reinterpret_cast<char*>(aligned);
    if (aligned > at) ::munmap(base, aligned - at);
    const std::size_t page = 4096, used = (bytes + page - 1) & ~(page - 1);
    const std::uintptr_t end = at + len;
    if (end > aligned + used) ::munmap(data_ + used, end - (aligned + used));
    mapped_ = used;
    adviseHugePages(data_, bytes);
  }
}

HugeBuffer::~HugeBuffer() {
  if (data_) ::munmap(data_, mapped_);
}

Fd::Fd(const std::string& path) : fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {}

Fd::~Fd() {
  if (fd >= 0) ::close(fd);
}

bool preadAll(int fd, char* out, std::size_t bytes, std::uint64_t offset) {
  while (bytes > 0) {
    const ssize_t got = ::pread(fd, out, bytes, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    out += got, bytes -= static_cast<std::size_t>(got), offset += static_cast<std::uint64_t>(got);
  }
  return true;
}

/// Fills `c` from fixed-size records of `rec` bytes at `offset` of the file, x, y, z float32
/// (little-endian) at byte offsets `at` in each: whole records, a few hundred KiB at a time,
/// into one small buffer (no copy of the file). `truncated`: the error if the file ends first.
void readRecords(const std::string& path, int fd, std::uint64_t offset, std::size_t rec,
                 const std::array<std::uint64_t, 3>& at, PclCloud* c, const char* truncated) {
  const std::size_t n = c->size();
  const std::size_t per = std::max<std::size_t>(1, (std::size_t{256} << 10) / rec);
  std::vector<char> buf(per * rec);
  for (std::size_t i = 0; i < n;) {
    const std::size_t k = std::min(per, n - i);
    if (!preadAll(fd, buf.data(), k * rec, offset + static_cast<std::uint64_t>(i) * rec))
      bad(path, truncated);
    for (std::size_t j = 0; j < k; ++j, ++i) {
      const char* r = buf.data() + j * rec;
      pcl::PointXYZ& p = (*c)[i];
      p.x = floatAt(r + at[0]), p.y = floatAt(r + at[1]), p.z = floatAt(r + at[2]);
    }
  }
}

std::shared_ptr<const MappedFile> MappedFile::open(const std::string& path) {
  // FOOTHOLDS_NO_MMAP=1: read every file as one that cannot be mapped (docs/INTERFACES.md).
  static const bool off = [] {
    const char* v = std::getenv("FOOTHOLDS_NO_MMAP");
    return v && std::string(v) == "1";
  }();
  if (off) return nullptr;
  const Fd fd(path);
  struct stat st {};
  if (fd.fd < 0 || ::fstat(fd.fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size <= 0)
    return nullptr;
  const auto size = static_cast<std::size_t>(st.st_size);
  void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd.fd, 0);
  if (p == MAP_FAILED) return nullptr;
  // Read front to back: the kernel reads ahead and maps pages around each fault.
  (void)::madvise(p, size, MADV_SEQUENTIAL);
  return std::shared_ptr<const MappedFile>(new MappedFile(static_cast<const char*>(p), size));
}

MappedFile::~MappedFile() { ::munmap(const_cast<char*>(data_), size_); }

namespace {

class Records final : public PointSource {
 public:
  Records(std::shared_ptr<const MappedFile> file, const char* base, std::size_t rec,
          const std::array<std::uint64_t, 3>& at, std::size_t n, std::uint32_t width,
          std::uint32_t height)
      : PointSource(n, width, height), file_(std::move(file)), base_(base), rec_(rec), at_(at) {}
  void read(std::size_t from, std::size_t n, pcl::PointXYZ* out) const override {
    const char* r = base_ + from * rec_;
    for (std::size_t i = 0; i < n; ++i, r += rec_) {
      out[i].x = floatAt(r + at_[0]);
      out[i].y = floatAt(r + at_[1]);
      out[i].z = floatAt(r + at_[2]);
      out[i].data[3] = 1.f;  // as PCL's point constructor sets it
    }
  }

 private:
  std::shared_ptr<const MappedFile> file_;
  const char* base_;
  std::size_t rec_;
  std::array<std::uint64_t, 3> at_;
};

class Columns final : public PointSource {
 public:
  Columns(std::shared_ptr<const HugeBuffer> data, const std::array<std::uint64_t, 3>& at,
          std::size_t n, std::uint32_t width, std::uint32_t height)
      : PointSource(n, width, height), data_(std::move(data)), at_(at) {}
  void read(std::size_t from, std::size_t n, pcl::PointXYZ* out) const override {
    const char* d = data_->data();
    for (std::size_t i = 0; i < n; ++i) {
      out[i].x = floatAt(d + at_[0] + 4 * (from + i));
      out[i].y = floatAt(d + at_[1] + 4 * (from + i));
      out[i].z = floatAt(d + at_[2] + 4 * (from + i));
      out[i].data[3] = 1.f;
    }
  }

 private:
  std::shared_ptr<const HugeBuffer> data_;
  std::array<std::uint64_t, 3> at_;
};

}  // namespace

std::shared_ptr<const PointSource> mappedRecords(const std::string& path,
                                                 std::shared_ptr<const MappedFile> file,
                                                 std::uint64_t offset, std::size_t rec,
                                                 const std::array<std::uint64_t, 3>& at,
                                                 std::size_t n, std::uint32_t width,
                                                 std::uint32_t height) {
  // The header was checked against the file's size when it was read; the mapping is checked
  // again (the file may have changed in between): no record lies beyond it.
  if (rec < 12 || offset > file->size() || n > (file->size() - offset) / rec || at[0] + 4 > rec ||
      at[1] + 4 > rec || at[2] + 4 > rec)
    bad(path, "truncated: the point data ends early");
  const char* base = file->data() + offset;
  return std::make_shared<Records>(std::move(file), base, rec, at, n, width, height);
}

std::shared_ptr<const PointSource> columns(std::shared_ptr<const HugeBuffer> data,
                                           const std::array<std::uint64_t, 3>& at, std::size_t n,
                                           std::uint32_t width, std::uint32_t height) {
  FOOTHOLDS_REQUIRE(at[0] + 4 * n <= data->size() && at[1] + 4 * n <= data->size() &&
                        at[2] + 4 * n <= data->size(),
                    "columns within the decompressed data");
  return std::make_shared<Columns>(std::move(data), at, n, width, height);
}

}  // namespace footholds::perception::io
