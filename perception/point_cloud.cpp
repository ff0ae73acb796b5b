#include "perception/point_cloud.h"

#include <fcntl.h>
#include <lzf.h>
#include <octomap/AbstractOcTree.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/ply/ply_parser.h>
#include <strings.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>

#include "common/error.h"
#include "common/recording.h"
#include "perception/atomic_file.h"
#include "perception/detail/impl.h"

namespace footholds::perception {
namespace {

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw Error(ErrorKind::kInput, "cannot load '" + path + "': " + what);
}

/// x, y or z declared with another type, size or count than one float32 (every format).
[[noreturn]] void notFloat32(const std::string& path, const std::string& field) {
  bad(path, "field '" + field + "' is not a single 32-bit float (only float32 x, y, z are read)");
}

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

/// PCL prints its own multi-line diagnostics; we report one line per error instead.
void quietPcl() {
  static const bool once = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)once;
}

bool hasField(const pcl::PCLPointCloud2& c, const char* name) {
  for (const auto& f : c.fields)
    if (f.name == name) return true;
  return false;
}

/// A field name as it may be shown in a message: printable, short.
std::string shownName(const std::string& w) {
  std::string o;
  for (char c : w.substr(0, 24)) o.push_back(std::isprint(static_cast<unsigned char>(c)) ? c : '?');
  return o;
}

}  // namespace

namespace detail {
/// A PCLPointCloud2 with x, y, z to our cloud, rejecting structural problems PCL lets pass.
PointCloud cloudFromBlob(const std::string& path, const pcl::PCLPointCloud2& blob) {
  for (const char* f : {"x", "y", "z"})
    if (!hasField(blob, f)) bad(path, std::string("no '") + f + "' field");
  // PCL copies x, y, z as 4-byte floats whatever the file declares: a field of another type
  // or size would be read out of bounds or as garbage. Refuse it, naming it.
  for (const auto& fl : blob.fields) {
    if (fl.name != "x" && fl.name != "y" && fl.name != "z") continue;
    if (fl.datatype != pcl::PCLPointField::FLOAT32 || fl.count != 1) notFloat32(path, fl.name);
    if (static_cast<std::uint64_t>(fl.offset) + 4 > blob.point_step)
      bad(path, "field '" + fl.name + "' lies beyond the point's " +
                    std::to_string(blob.point_step) + " bytes");
    for (const auto& other : blob.fields)
      if (other.offset > fl.offset && other.offset < fl.offset + 4)
        bad(path, "field '" + fl.name + "' overlaps field '" + shownName(other.name) +
                      "' (its declared size is not 4 bytes)");
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) bad(path, "the cloud is empty (0 points)");
  using Wide = unsigned __int128;  // no overflow for any 32-bit width, height and steps
  const Wide row = static_cast<Wide>(blob.width) * blob.point_step;
  if (static_cast<Wide>(blob.data.size()) < row * blob.height)
    bad(path, "truncated: " + std::to_string(blob.data.size()) + " bytes of point data for " +
                  std::to_string(n) + " points");
  // PCL reads row r from r * row_step: the rows must lie within the data too.
  if (blob.height > 1 &&
      (blob.row_step < row ||
       static_cast<Wide>(blob.row_step) * (blob.height - 1) + row > blob.data.size()))
    bad(path, "the row step " + std::to_string(blob.row_step) + " does not fit " +
                  std::to_string(blob.height) + " rows of " + std::to_string(blob.width) +
                  " points in " + std::to_string(blob.data.size()) + " bytes");
  PclCloud::Ptr c(new PclCloud);
  pcl::fromPCLPointCloud2(blob, *c);
  return wrap(c);
}
}  // namespace detail

void adviseHugePages(const void* data, std::size_t bytes) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  if (bytes < kHuge) return;
  // The buffer's own pages only: a large allocation is its own mapping, which this splits.
  const std::size_t page = 4096;
  const auto begin = reinterpret_cast<std::uintptr_t>(data) & ~(page - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes + page - 1) & ~(page - 1);
  (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
}

PclCloud::Ptr newCloud(std::size_t n, std::uint32_t width, std::uint32_t height) {
  PclCloud::Ptr c(new PclCloud);
  c->points.reserve(n);
  adviseHugePages(c->points.data(), n * sizeof(pcl::PointXYZ));
  c->points.resize(n);
  c->width = width ? width : static_cast<std::uint32_t>(n);
  c->height = width ? height : 1;
  c->is_dense = false;
  return c;
}

namespace {

/// An anonymous buffer on huge pages where they are to be had, for a file's data.
class HugeBuffer {
 public:
  explicit HugeBuffer(std::size_t bytes) : size_(bytes) {
    if (bytes == 0) return;
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<char*>(p);
    adviseHugePages(data_, bytes);
  }
  ~HugeBuffer() {
    if (data_) ::munmap(data_, size_);
  }
  HugeBuffer(const HugeBuffer&) = delete;
  HugeBuffer& operator=(const HugeBuffer&) = delete;
  [[nodiscard]] char* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }

 private:
  char* data_ = nullptr;
  std::size_t size_;
};

/// An open file descriptor, closed on scope exit.
struct Fd {
  int fd;
  explicit Fd(const std::string& path) : fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {}
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
};

/// Reads `bytes` at `offset` into `out`; false when the file ends first.
bool preadAll(int fd, char* out, std::size_t bytes, std::uint64_t offset) {
  while (bytes > 0) {
    const ssize_t got = ::pread(fd, out, bytes, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    out += got, bytes -= static_cast<std::size_t>(got), offset += static_cast<std::uint64_t>(got);
  }
  return true;
}

/// A header word as it may be shown in a message: printable, short.
std::string shown(const std::string& w) {
  std::string o;
  for (char c : w.substr(0, 24)) o.push_back(std::isprint(static_cast<unsigned char>(c)) ? c : '?');
  return o;
}

/// A PCD header (the format of PCL's documentation, "The PCD (Point Cloud Data) file format"),
/// checked against itself and against the amount of data behind it.
struct PcdHeader {
  struct Field {
    std::string name;
    int size = 4;     ///< bytes of one value: 1, 2, 4, 8
    char type = 'F';  ///< F float, I signed, U unsigned
    std::uint64_t count = 1;
    std::uint64_t offset = 0;  ///< bytes before it in a point's record
    std::uint64_t token = 0;   ///< values before it on a point's line (ascii)
  };
  std::vector<Field> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  std::uint64_t point_size = 0;   ///< bytes of one point's record
  std::uint64_t tokens = 0;       ///< values of one point (ascii)
  std::string data;               ///< ascii, binary or binary_compressed
  std::uint64_t data_offset = 0;  ///< where the data starts in the file
  std::uint32_t compressed_size = 0;
  /// VIEWPOINT tx ty tz qw qx qy qz (default: the identity at the origin).
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};
};

PcdHeader readPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, std::strerror(errno));
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  std::vector<std::string> fields, sizes, types, counts, viewpoint;
  long long width = -1, height = 1, points = -1;
  std::string data;
  std::string line;
  std::size_t header_lines = 0;
  std::set<std::string> seen;
  while (data.empty() && std::getline(in, line)) {
    if (++header_lines > 64 || line.size() > 4096) bad(path, "not a PCD file (no DATA line)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    std::vector<std::string> vals;
    for (std::string v; ls >> v;) vals.push_back(v);
    auto number = [&](long long& out) {
      try {
        std::size_t used = 0;
        out = vals.size() == 1 ? std::stoll(vals[0], &used) : -1;
        if (vals.size() != 1 || used != vals[0].size() || out < 0) throw 0;
      } catch (...) {
        bad(path, "malformed PCD header: " + key + " must be a non-negative whole number");
      }
    };
    static const std::set<std::string> kKeys = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                                "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    // The line's number, not its text: a path that names another file (a symlink to a
    // secret) must not have its first bytes shown.
    if (!kKeys.count(key))
      bad(path,
          "not a PCD file (line " + std::to_string(header_lines) + " is not a PCD header line)");
    for (char ch : line)
      if (!std::isprint(static_cast<unsigned char>(ch)) && ch != '\t')
        bad(path, "malformed PCD header: the " + key + " line holds binary bytes");
    // PCL and this check must read the same header: a key given twice is refused.
    if (!seen.insert(key).second)
      bad(path, "malformed PCD header: " + shown(key) + " appears twice");
    if (key == "VERSION") continue;
    if (key == "VIEWPOINT") {
      viewpoint = vals;
      continue;
    }
    if (key == "FIELDS")
      fields = vals;
    else if (key == "SIZE")
      sizes = vals;
    else if (key == "TYPE")
      types = vals;
    else if (key == "COUNT")
      counts = vals;
    else if (key == "WIDTH")
      number(width);
    else if (key == "HEIGHT")
      number(height);
    else if (key == "POINTS")
      number(points);
    else if (key == "DATA")
      data = vals.empty() ? "?" : vals[0];
    else
      bad(path,
          "not a PCD file (line " + std::to_string(header_lines) + " is not a PCD header line)");
  }
  if (data.empty()) bad(path, "not a PCD file (no DATA line)");
  if (data != "ascii" && data != "binary" && data != "binary_compressed")
    bad(path, "malformed PCD header: unknown DATA '" + shown(data) + "'");
  if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
      (!counts.empty() && counts.size() != fields.size()))
    bad(path, "malformed PCD header: FIELDS, SIZE, TYPE and COUNT do not match");
  if (width < 0) bad(path, "malformed PCD header: no WIDTH");
  // PCL keeps WIDTH and HEIGHT as 32-bit counts: beyond that the product could overflow.
  if (width > 0xffffffffLL || height > 0xffffffffLL)
    bad(path, "malformed PCD header: WIDTH or HEIGHT beyond 4294967295");
  if (points < 0) points = width * height;
  if (points != width * height)
    bad(path, "malformed PCD header: POINTS " + std::to_string(points) + " is not WIDTH x HEIGHT");
  PcdHeader h;
  std::uint64_t point_size = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string& sz = sizes[i];
    // A whole decimal number ("1x" is not 1: PCL reads it as 0 and drops the field).
    long long c = 1;
    if (!counts.empty()) {
      const std::string& w = counts[i];
      c = w.empty() || w.size() > 9 || w.find_first_not_of("0123456789") != std::string::npos
              ? -1
              : std::atoll(w.c_str());
    }
    if ((sz != "1" && sz != "2" && sz != "4" && sz != "8") || c < 1 || c > 1 << 20 ||
        (types[i] != "F" && types[i] != "I" && types[i] != "U"))
      bad(path,
          "malformed PCD header: bad SIZE, TYPE or COUNT of field '" + shown(fields[i]) + "'");
    PcdHeader::Field f;
    f.name = fields[i];
    f.size = std::atoi(sz.c_str());
    f.type = types[i][0];
    f.count = static_cast<std::uint64_t>(c);
    f.offset = point_size;
    f.token = h.tokens;
    h.fields.push_back(f);
    point_size += static_cast<std::uint64_t>(f.size) * f.count;
    h.tokens += f.count;
  }
  if (!viewpoint.empty()) {
    if (viewpoint.size() != 7)
      bad(path, "malformed PCD header: VIEWPOINT must be 7 numbers (tx ty tz qw qx qy qz)");
    for (std::size_t i = 0; i < 7; ++i) {
      char* end = nullptr;
      h.viewpoint[i] = std::strtof(viewpoint[i].c_str(), &end);  // floats, as PCL keeps them
      if (end == viewpoint[i].c_str() || *end != '\0')
        bad(path,
            "malformed PCD header: VIEWPOINT value '" + shown(viewpoint[i]) + "' is not a number");
    }
  }
  const auto offset = static_cast<std::uint64_t>(in.tellg());
  // Every point takes a byte at least (a line of ASCII, a record of binary): a count beyond
  // the file is truncated, before anything is sized by it (or by a product that overflows).
  if (data != "binary_compressed" && static_cast<std::uint64_t>(points) > file_size - offset)
    bad(path, "truncated: the header declares " + std::to_string(points) + " points but only " +
                  std::to_string(file_size - offset) + " bytes of data follow");
  if (point_size > 0 && static_cast<std::uint64_t>(points) > UINT64_MAX / point_size)
    bad(path, "malformed PCD header: " + std::to_string(points) + " points of " +
                  std::to_string(point_size) + " bytes overflow");
  const std::uint64_t expected = static_cast<std::uint64_t>(points) * point_size;
  if (data == "binary" && file_size - offset < expected)
    bad(path, "truncated: the header declares " + std::to_string(points) + " points (" +
                  std::to_string(expected) + " bytes) but only " +
                  std::to_string(file_size - offset) + " bytes of data follow");
  if (data == "binary_compressed") {
    std::uint32_t sizes2[2] = {0, 0};
    if (file_size - offset < 8 || !in.read(reinterpret_cast<char*>(sizes2), 8))
      bad(path, "truncated: no compressed data");
    if (file_size - offset - 8 < sizes2[0])
      bad(path, "truncated: " + std::to_string(sizes2[0]) + " bytes of compressed data declared, " +
                    std::to_string(file_size - offset - 8) + " present");
    if (sizes2[1] != expected)
      bad(path, "corrupt: the compressed data does not hold the declared " +
                    std::to_string(points) + " points");
    h.compressed_size = sizes2[0];
  }
  h.width = static_cast<std::uint64_t>(width);
  h.height = static_cast<std::uint64_t>(height);
  h.points = static_cast<std::uint64_t>(points);
  h.point_size = point_size;
  h.data = data;
  h.data_offset = offset;
  return h;
}

/// Where a point's x, y, z are: byte offsets in a record (binary), column starts (binary
/// compressed stores the data field by field: a field's column starts at its record offset
/// times the point count), or token indices (ascii).
std::array<std::uint64_t, 3> xyzFields(const std::string& path, const PcdHeader& h) {
  std::array<std::uint64_t, 3> at{};
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const auto f = std::find_if(h.fields.begin(), h.fields.end(),
                                [&](const PcdHeader::Field& g) { return g.name == names[k]; });
    if (f == h.fields.end()) bad(path, std::string("no '") + names[k] + "' field");
    if (f->type != 'F' || f->size != 4 || f->count != 1) notFloat32(path, names[k]);
    at[k] = h.data == "ascii" ? f->token : h.data == "binary" ? f->offset : f->offset * h.points;
  }
  return at;
}

/// A decimal number, or nan / inf / infinity (any case, signed): what PCL's ASCII reader
/// reads the same way (not hexadecimal floats, not NaN payloads).
bool plainNumber(const char* t) {
  if (*t == '+' || *t == '-') ++t;
  if (!strcasecmp(t, "nan") || !strcasecmp(t, "inf") || !strcasecmp(t, "infinity")) return true;
  return t[std::strspn(t, "0123456789+-.eE")] == '\0';
}

/// A value plainNumber accepted, as strtof reads it (from_chars, which is faster, where it
/// reads the whole token). False when not all of it is a number.
bool parseFloat(const char* t, float* out) {
  const char* b = *t == '+' && t[1] != '+' && t[1] != '-' ? t + 1 : t;
  const char* e = b + std::strlen(b);
  const std::from_chars_result r = std::from_chars(b, e, *out);
  if (r.ec == std::errc() && r.ptr == e) return true;
  char* end = nullptr;  // out of range (strtof gives inf or 0), or not a number
  *out = std::strtof(t, &end);
  return end != t && *end == '\0';
}

float floatAt(const char* p) {
  float v;
  std::memcpy(&v, p, 4);  // PCD binary data is little-endian, as this host
  return v;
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

/// The point data of a PCD file whose header `h` was read and checked by readPcdHeader.
PclCloud::Ptr readPcdData(const std::string& path, const PcdHeader& h) {
  const std::array<std::uint64_t, 3> at = xyzFields(path, h);
  const std::size_t n = static_cast<std::size_t>(h.points);
  if (n == 0) bad(path, "the cloud is empty (0 points)");
  // The cloud is made once the data is known to hold it (compressed: once it decompressed).
  auto make = [&] {
    return newCloud(n, static_cast<std::uint32_t>(h.width), static_cast<std::uint32_t>(h.height));
  };
  Fd fd(path);
  if (fd.fd < 0) bad(path, std::strerror(errno));
  if (h.data == "ascii") {
    PclCloud::Ptr c = make();
    // Lines in place in a buffer read a MiB at a time (grown for a longer line); each line's
    // values are split and the x, y, z ones converted by from_chars.
    std::vector<char> buf(std::size_t{1} << 20);
    std::size_t len = 0, i = 0, line_no = 0;
    std::uint64_t pos = h.data_offset;
    bool eof = false;
    std::vector<const char*> tok;
    auto line = [&](char* q) {
      ++line_no;
      tok.clear();
      while (*q) {  // whitespace-separated values
        while (*q == ' ' || *q == '\t' || *q == '\r') *q++ = '\0';
        if (!*q) break;
        tok.push_back(q);
        while (*q && *q != ' ' && *q != '\t' && *q != '\r') ++q;
      }
      if (tok.empty()) return;  // a blank line
      if (i == n)
        bad(path, "the header declares " + std::to_string(n) +
                      " points but the file has more data lines");
      if (tok.size() != h.tokens)
        bad(path, "data line " + std::to_string(line_no) + " has " + std::to_string(tok.size()) +
                      " values, the header declares " + std::to_string(h.tokens));
      float xyz[3];
      for (int k = 0; k < 3; ++k) {
        const char* t = tok[static_cast<std::size_t>(at[k])];
        if (!plainNumber(t) || !parseFloat(t, &xyz[k]))
          bad(path,
              "data line " + std::to_string(line_no) + ": '" + shown(t) + "' is not a number");
      }
      pcl::PointXYZ& p = (*c)[i++];
      p.x = xyz[0], p.y = xyz[1], p.z = xyz[2];
    };
    while (!eof) {
      // One byte spare, for the NUL after a last line without a newline.
      if (len + 1 >= buf.size()) buf.resize(2 * buf.size());  // a line longer than the buffer
      const ssize_t got =
          ::pread(fd.fd, buf.data() + len, buf.size() - len - 1, static_cast<off_t>(pos));
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) bad(path, std::strerror(errno));
      eof = got == 0;
      len += static_cast<std::size_t>(got), pos += static_cast<std::uint64_t>(got);
      char* start = buf.data();
      char* const end = buf.data() + len;
      for (;;) {
        char* nl =
            static_cast<char*>(std::memchr(start, '\n', static_cast<std::size_t>(end - start)));
        if (!nl && !(eof && start < end)) break;
        if (!nl) nl = end;  // the last line, without a newline: the spare byte ends it
        // A NUL would end the scan early and make the line look blank.
        if (std::memchr(start, '\0', static_cast<std::size_t>(nl - start)))
          bad(path, "data line " + std::to_string(line_no + 1) + " holds binary bytes");
        *nl = '\0';
        line(start);
        start = nl + 1;
        if (start >= end) break;
      }
      if (eof) break;
      const auto rest = static_cast<std::size_t>(buf.data() + len - start);
      std::memmove(buf.data(), start, rest);
      len = rest;
    }
    if (i != n)
      bad(path, "the header declares " + std::to_string(n) + " points but the file has " +
                    std::to_string(i) + " data lines");
    return c;
  }
  const std::size_t rec = static_cast<std::size_t>(h.point_size);
  if (h.data == "binary") {
    PclCloud::Ptr c = make();
    readRecords(path, fd.fd, h.data_offset, rec, {at[0], at[1], at[2]}, c.get(),
                "truncated: the point data ends early");
    return c;
  }
  // binary_compressed: two uint32 (compressed and raw size), then LZF data (liblzf).
  HugeBuffer packed(h.compressed_size);
  if (!preadAll(fd.fd, packed.data(), packed.size(), h.data_offset + 8))
    bad(path, "truncated: the compressed data ends early");
  HugeBuffer data(static_cast<std::size_t>(h.points * h.point_size));
  const unsigned got = lzf_decompress(packed.data(), static_cast<unsigned>(packed.size()),
                                      data.data(), static_cast<unsigned>(data.size()));
  if (got != data.size())
    bad(path, "corrupt: the compressed data does not decompress to the declared " +
                  std::to_string(n) + " points");
  PclCloud::Ptr c = make();
  for (std::size_t i = 0; i < n; ++i) {
    pcl::PointXYZ& p = (*c)[i];
    p.x = floatAt(data.data() + at[0] + 4 * i);
    p.y = floatAt(data.data() + at[1] + 4 * i);
    p.z = floatAt(data.data() + at[2] + 4 * i);
  }
  return c;
}

LoadedInput loadPcd(const std::string& path) {
  const PcdHeader h = readPcdHeader(path);
  LoadedInput in;
  in.path = path;
  in.format = "pcd";
  in.points = static_cast<std::size_t>(h.points);
  in.cloud = wrap(readPcdData(path, h));
  const auto& v = h.viewpoint;  // tx ty tz qw qx qy qz -> x y z qx qy qz qw
  bool finite = true;
  for (double x : v) finite = finite && std::isfinite(x);
  if (finite && std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]) > 0.5)
    in.viewpoint = std::array<double, 7>{v[0], v[1], v[2], v[4], v[5], v[6], v[3]};
  return in;
}

/// A count that may exceed any integer type.
std::string showCount(long double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.0Lf", v);
  return b;
}

/// A PLY header as checkPlyStructure read it.
struct PlyLayout {
  std::string format;
  std::uint64_t data_offset = 0;
  struct Property {
    std::string name, type;
    int size = 0;  ///< bytes of a scalar (of the count, for a list)
    bool list = false;
  };
  struct Element {
    std::string name;
    unsigned long long count = 0;
    unsigned long long min_bytes = 0;  // per element, binary
    std::vector<Property> properties;
  };
  std::vector<Element> elements;
};

/// Checks a PLY header against the data behind it before PCL reads the file: PCL allocates
/// whatever the header declares, and hangs or crashes on absurd or truncated files.
PlyLayout checkPlyStructure(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, std::strerror(errno));
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r"))
    bad(path, "not a PLY file (no 'ply' magic line)");
  PlyLayout layout;
  std::string& format = layout.format;
  using Element = PlyLayout::Element;
  std::vector<Element>& elements = layout.elements;
  auto scalarSize = [](const std::string& t) -> int {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" ||
        t == "float32")
      return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  bool end = false;
  for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "format") {
      ls >> format;
    } else if (key == "element") {
      std::string name, count;
      ls >> name >> count;
      Element e;
      e.name = name;
      try {
        std::size_t used = 0;
        if (count.empty() || !std::isdigit(static_cast<unsigned char>(count[0]))) throw 0;
        e.count = std::stoull(count, &used);
        if (used != count.size()) throw 0;
      } catch (...) {
        bad(path, "malformed PLY header: element '" + shown(name) + "' has no valid count");
      }
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) bad(path, "malformed PLY header: property before any element");
      std::string type;
      ls >> type;
      PlyLayout::Property prop;
      prop.list = type == "list";
      if (prop.list) ls >> type;  // the count type: at least that many bytes
      const int sz = scalarSize(type);
      if (sz == 0) bad(path, "malformed PLY header: unknown property type '" + shown(type) + "'");
      elements.back().min_bytes += static_cast<unsigned long long>(sz);
      std::string item;
      if (prop.list) ls >> item;  // the item type
      ls >> prop.name;
      prop.type = type, prop.size = sz;
      elements.back().properties.push_back(prop);
    } else if (key == "end_header") {
      end = true;
      break;
    } else if (key != "comment" && key != "obj_info" && !key.empty()) {
      bad(path,
          "malformed PLY header: line " + std::to_string(n + 2) + " is not a PLY header line");
    }
  }
  if (!end) bad(path, "malformed PLY header: no end_header");
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
    bad(path, "malformed PLY header: unknown format '" + shown(format) + "'");
  const auto offset = static_cast<unsigned long long>(in.tellg());
  in.seekg(0, std::ios::end);
  const auto remaining = static_cast<unsigned long long>(in.tellg()) - offset;
  long double need = 0.0L;  // bytes (binary) or lines (ascii) at the least
  for (const Element& e : elements)
    need += static_cast<long double>(e.count) *
            (format == "ascii" ? 1.0L : static_cast<long double>(e.min_bytes));
  if (format == "ascii") {
    if (need > static_cast<long double>(remaining))
      bad(path, "truncated: the header declares more elements than the file can hold");
    in.seekg(static_cast<std::streamoff>(offset));
    unsigned long long lines = 0;
    for (std::string l; std::getline(in, l);)
      if (l.find_first_not_of(" \t\r") != std::string::npos) ++lines;
    if (static_cast<long double>(lines) < need)
      bad(path, "truncated: the header declares " + showCount(need) +
                    " elements but the file has " + std::to_string(lines) + " data lines");
  } else if (need > static_cast<long double>(remaining)) {
    bad(path, "truncated: the header declares at least " + showCount(need) + " bytes of data, " +
                  std::to_string(remaining) + " present");
  }
  layout.data_offset = offset;
  return layout;
}

/// The common PLY, read directly: binary little-endian, the vertex element and every element
/// before it of fixed-size records (no lists), x, y, z float32. The records are read a few
/// hundred KiB at a time, as a binary PCD is. nullptr for any other file (PCL's parser reads
/// those).
PclCloud::Ptr readSimplePly(const std::string& path, const PlyLayout& l) {
  if (l.format != "binary_little_endian") return nullptr;
  std::uint64_t offset = l.data_offset;
  for (const PlyLayout::Element& e : l.elements) {
    std::size_t rec = 0;
    std::array<long, 3> at{-1, -1, -1};
    for (const PlyLayout::Property& p : e.properties) {
      if (p.list) return nullptr;
      const int k = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
      if (k >= 0) {
        if (at[static_cast<std::size_t>(k)] >= 0 || (p.type != "float" && p.type != "float32"))
          return nullptr;
        at[static_cast<std::size_t>(k)] = static_cast<long>(rec);
      }
      rec += static_cast<std::size_t>(p.size);
    }
    if (e.name != "vertex") {
      offset += static_cast<std::uint64_t>(e.count) * rec;  // checked against the file size
      continue;
    }
    if (e.count == 0 || at[0] < 0 || at[1] < 0 || at[2] < 0 || rec == 0) return nullptr;
    const auto n = static_cast<std::size_t>(e.count);
    PclCloud::Ptr c = newCloud(n);
    Fd fd(path);
    if (fd.fd < 0) bad(path, std::strerror(errno));
    readRecords(path, fd.fd, offset, rec,
                {static_cast<std::uint64_t>(at[0]), static_cast<std::uint64_t>(at[1]),
                 static_cast<std::uint64_t>(at[2])},
                c.get(), "truncated: fewer vertices than the header declares");
    return c;
  }
  return nullptr;  // no vertex element: PCL's parser says what is wrong
}

/// The PLY scalar types a vertex x, y or z may be declared with; only float32 is read.
template <typename T>
void refuseOtherXyzType(pcl::io::ply::ply_parser::scalar_property_definition_callbacks_type& cbs,
                        std::string& wrong) {
  pcl::io::ply::ply_parser::at<T>(cbs) =
      [&wrong](const std::string& element, const std::string& property) -> std::function<void(T)> {
    if (element == "vertex" && (property == "x" || property == "y" || property == "z") &&
        wrong.empty())
      wrong = property;
    return {};
  };
}

LoadedInput plyInput(const std::string& path, PclCloud::Ptr cloud) {
  LoadedInput in;
  in.path = path;
  in.format = "ply";
  in.points = cloud->size();
  in.cloud = wrap(std::move(cloud));
  return in;
}

/// A PLY file's vertices (x, y, z float32) with the PLY parser of PCL's libpcl_io_ply (ASCII
/// and binary of either byte order); the rest of the file is parsed and ignored.
LoadedInput loadPly(const std::string& path) {
  const PlyLayout layout = checkPlyStructure(path);
  if (PclCloud::Ptr simple = readSimplePly(path, layout)) return plyInput(path, simple);
  namespace ply = pcl::io::ply;
  ply::ply_parser parser;
  std::string error;
  parser.error_callback([&error](std::size_t line, const std::string& m) {
    if (error.empty()) error = "line " + std::to_string(line) + ": " + m;
  });
  parser.warning_callback([](std::size_t, const std::string&) {});
  parser.info_callback([](std::size_t, const std::string&) {});
  PclCloud::Ptr cloud(new PclCloud);
  std::size_t vertex = 0;
  bool vertices = false;
  parser.element_definition_callback(
      [&](const std::string& name, std::size_t count) -> ply::ply_parser::element_callbacks_type {
        if (name != "vertex" || vertices) return {};
        vertices = true;
        cloud->resize(count);  // checkPlyStructure made sure the file can hold them
        return {nullptr, [&vertex] { ++vertex; }};
      });
  std::array<bool, 3> have{false, false, false};
  std::string wrong;
  ply::ply_parser::scalar_property_definition_callbacks_type scalars;
  refuseOtherXyzType<ply::int8>(scalars, wrong);
  refuseOtherXyzType<ply::int16>(scalars, wrong);
  refuseOtherXyzType<ply::int32>(scalars, wrong);
  refuseOtherXyzType<ply::uint8>(scalars, wrong);
  refuseOtherXyzType<ply::uint16>(scalars, wrong);
  refuseOtherXyzType<ply::uint32>(scalars, wrong);
  refuseOtherXyzType<ply::float64>(scalars, wrong);
  ply::ply_parser::at<ply::float32>(scalars) =
      [&](const std::string& element,
          const std::string& property) -> std::function<void(ply::float32)> {
    const int k = property == "x" ? 0 : property == "y" ? 1 : property == "z" ? 2 : -1;
    if (element != "vertex" || k < 0) return {};
    have[static_cast<std::size_t>(k)] = true;
    return [&, k](ply::float32 v) {
      if (vertex < cloud->size()) (*cloud)[vertex].data[k] = v;
    };
  };
  parser.scalar_property_definition_callbacks(scalars);
  const bool ok = parser.parse(path);  // runs the definition callbacks as it reads the header
  if (!wrong.empty()) notFloat32(path, wrong);
  for (std::size_t k = 0; k < 3; ++k)
    if (!have[k]) bad(path, std::string("no '") + "xyz"[k] + "' field");
  if (!ok || !error.empty())
    bad(path, "malformed or truncated PLY file" + (error.empty() ? "" : " (" + error + ")"));
  if (cloud->empty()) bad(path, "the cloud is empty (0 points)");
  if (vertex != cloud->size()) bad(path, "truncated: fewer vertices than the header declares");
  cloud->width = static_cast<std::uint32_t>(cloud->size());
  cloud->height = 1;
  cloud->is_dense = false;
  return plyInput(path, cloud);
}

/// The resolutions a map file may have [m]: OctoMap's keys span 2^16 voxels, so 1e-4 m maps
/// 6.5 m and 100 m maps 6,500 km; beyond them lie garbage headers, whose keys overflow.
constexpr double kMinMapResolution = 1e-4, kMaxMapResolution = 100.0;

/// Checks an OctoMap file before OctoMap reads it: its header (id, size, res within range),
/// and its tree, walked without recursion: every node within the file, no node deeper than the
/// 16 levels of OctoMap's keys (OctoMap's reader recurses without a bound, and a deep file
/// overflows its stack). .bt: 2 bytes a node, 2 bits a child (11: an inner child, read next);
/// .ot: a 4-byte value and a byte of child bits a node, every child read next.
void checkOctomapStructure(const std::string& path, const std::string& ext) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path, std::strerror(errno));
  std::string line;
  const std::string magic = ext == "bt" ? "# Octomap OcTree binary file" : "# Octomap OcTree file";
  if (!std::getline(in, line) || line.rfind(magic, 0) != 0)
    bad(path, std::string("not a valid OctoMap ") + (ext == "bt" ? "binary (.bt)" : "(.ot)") +
                  " file (no '" + magic + "' line)");
  std::string id;
  double res = std::numeric_limits<double>::quiet_NaN();
  bool data = false;
  for (int n = 0; n < 100 && std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "data") {
      data = true;
      break;
    }
    if (key == "id") ls >> id;
    if (key == "res" && !(ls >> res)) res = std::numeric_limits<double>::quiet_NaN();
  }
  if (!data) bad(path, "malformed OctoMap header: no 'data' line");
  if (ext == "ot" && id != "OcTree")
    bad(path, "the .ot file holds a map type other than OcTree ('" + shown(id) + "')");
  if (!(res >= kMinMapResolution && res <= kMaxMapResolution)) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", res);
    bad(path,
        std::string("malformed OctoMap header: res must be in [1e-4, 100] m (got ") + got + ")");
  }
  const auto start = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0, std::ios::end);
  const std::uint64_t end = static_cast<std::uint64_t>(in.tellg());
  in.seekg(static_cast<std::streamoff>(start));
  std::vector<char> bytes(static_cast<std::size_t>(end - start));
  if (!bytes.empty() && !in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())))
    bad(path, "cannot read its tree data");
  constexpr int kLeafDepth = 16;  // OctoMap's tree depth: nodes at depth 16 have no children
  std::size_t pos = 0;
  auto truncated = [&] { bad(path, "truncated: the tree data ends inside a node"); };
  auto deep = [&] { bad(path, "corrupt: the tree is deeper than OctoMap's 16 levels"); };
  // Depths of the nodes still to read, in the reader's order (a stack: each node's children
  // come before its later siblings).
  std::vector<int> todo{0};
  while (!todo.empty()) {
    const int depth = todo.back();
    todo.pop_back();
    if (ext == "bt") {
      if (pos + 2 > bytes.size()) truncated();
      const auto lo = static_cast<unsigned char>(bytes[pos]),
                 hi = static_cast<unsigned char>(bytes[pos + 1]);
      pos += 2;
      int inner = 0;
      for (int i = 0; i < 8; ++i)
        inner += ((i < 4 ? lo >> (2 * i) : hi >> (2 * (i - 4))) & 3u) == 3u ? 1 : 0;
      if (inner && depth + 1 >= kLeafDepth) deep();
      for (int c = 0; c < inner; ++c) todo.push_back(depth + 1);
    } else {
      if (pos + 5 > bytes.size()) truncated();
      const auto children = static_cast<unsigned char>(bytes[pos + 4]);
      pos += 5;
      if (children && depth >= kLeafDepth) deep();
      for (int i = 0; i < 8; ++i)
        if (children & (1u << i)) todo.push_back(depth + 1);
    }
    if (todo.size() > 8 * (kLeafDepth + 1)) deep();  // cannot happen in a tree of 16 levels
  }
}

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

LoadedInput loadOctomap(const std::string& path, const std::string& ext) {
  checkOctomapStructure(path, ext);
  std::unique_ptr<octomap::OcTree> tree;
  if (ext == "bt") {
    std::ifstream f(path, std::ios::binary);
    tree = std::make_unique<octomap::OcTree>(0.1);
    bool ok = false;
    {
      const SilencedStreams quiet;
      ok = f && tree->readBinary(f);
    }
    if (!ok) bad(path, "not a valid OctoMap binary (.bt) file");
  } else {
    std::ifstream f(path, std::ios::binary);
    octomap::AbstractOcTree* t = nullptr;
    {
      const SilencedStreams quiet;
      t = f ? octomap::AbstractOcTree::read(f) : nullptr;
    }
    if (!t) bad(path, "not a valid OctoMap (.ot) file");
    tree.reset(dynamic_cast<octomap::OcTree*>(t));
    if (!tree) {
      delete t;
      bad(path, "the .ot file holds a map type other than OcTree");
    }
  }
  if (tree->size() == 0) bad(path, "the map is empty");
  LoadedInput in;
  in.path = path;
  in.format = ext;
  in.map = wrap(std::move(tree));
  return in;
}

}  // namespace

PointCloud::PointCloud() : impl_(std::make_shared<Impl>()) {}

PointCloud::PointCloud(const std::vector<Point3f>& points) : impl_(std::make_shared<Impl>()) {
  impl_->cloud->reserve(points.size());
  for (const Point3f& p : points) impl_->cloud->push_back(pcl::PointXYZ(p.x, p.y, p.z));
}

PointCloud::PointCloud(const std::vector<Point3f>& points, std::size_t width, std::size_t height)
    : PointCloud(points) {
  FOOTHOLDS_REQUIRE(width * height == points.size() && width > 0,
                    "an organized cloud needs width x height points");
  impl_->cloud->width = static_cast<std::uint32_t>(width);
  impl_->cloud->height = static_cast<std::uint32_t>(height);
  impl_->cloud->is_dense = false;
}

std::size_t PointCloud::width() const { return impl_->cloud->width; }
std::size_t PointCloud::height() const { return impl_->cloud->height; }

std::size_t PointCloud::size() const { return impl_->cloud->size(); }

Point3f PointCloud::at(std::size_t i) const {
  const pcl::PointXYZ& p = (*impl_->cloud)[i];
  return {p.x, p.y, p.z};
}

std::vector<Point3f> PointCloud::points() const {
  std::vector<Point3f> out;
  out.reserve(size());
  for (const pcl::PointXYZ& p : *impl_->cloud) out.push_back({p.x, p.y, p.z});
  return out;
}

std::size_t PointCloud::copy(std::size_t from, std::size_t n, Point3f* out) const {
  const PclCloud& c = *impl_->cloud;
  if (from >= c.size()) return 0;
  n = std::min(n, c.size() - from);
  for (std::size_t i = 0; i < n; ++i) {
    const pcl::PointXYZ& p = c[from + i];
    out[i] = {p.x, p.y, p.z};
  }
  return n;
}

double OccupancyMap::resolution() const { return impl_->tree->getResolution(); }
std::size_t OccupancyMap::leafCount() const { return impl_->tree->getNumLeafNodes(); }

std::vector<Point3f> OccupancyMap::occupiedCenters(std::size_t limit) const {
  std::vector<Point3f> out;
  const octomap::OcTree& t = *impl_->tree;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end && out.size() < limit; ++it)
    if (t.isNodeOccupied(*it))
      out.push_back({static_cast<float>(it.getX()), static_cast<float>(it.getY()),
                     static_cast<float>(it.getZ())});
  return out;
}

bool OccupancyMap::occupied(double x, double y, double z) const {
  const octomap::OcTreeNode* n = impl_->tree->search(x, y, z);
  return n && impl_->tree->isNodeOccupied(n);
}

void OccupancyMap::saveBinary(const std::string& path) const {
  // A .ot path gets the full OctoMap format (what `footholds run x.ot` reads back), anything
  // else the binary .bt format. OctoMap reports progress on stdout: silenced.
  const bool full = extension(path) == "ot";
  writeViaTemporary(path, [&](const std::string& tmp) {
    const SilencedStreams quiet;
    bool ok = false;
    if (full) {
      std::ofstream f(tmp, std::ios::binary);
      ok = f && impl_->tree->write(f) && static_cast<bool>(f.flush());
    } else {
      // Debian's liboctomap prints debug lines on stderr (fprintf) as it writes: the .bt header
      // (OctoMap's documented binary format), then OctoMap's writeBinaryData called by its
      // qualified name, so that it is this library's own instance, compiled quiet with
      // OCTOMAP_NODEBUGOUT (perception/CMakeLists.txt), not the virtual one in liboctomap.
      const octomap::OcTree& t = *impl_->tree;
      std::ofstream f(tmp, std::ios::binary);
      f << "# Octomap OcTree binary file\n#\nid " << t.getTreeType() << "\nsize " << t.size()
        << "\nres " << t.getResolution() << "\ndata\n";
      ok = f && t.octomap::OccupancyOcTreeBase<octomap::OcTreeNode>::writeBinaryData(f) &&
           static_cast<bool>(f.flush());
    }
    return ok;
  });
}

// bagSupport, listRos1Messages and loadBag: bag.cpp (ROS 1 bag support) or no_bag.cpp;
// loadRos2 and listRos2Messages: ros2_bag.cpp.

LoadedInput loadInput(const std::string& path, const BagQuery* bag) {
  quietPcl();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) bad(path, std::strerror(errno));
  if (S_ISDIR(st.st_mode) && !isRos2Recording(path))
    bad(path, "it is a directory (not a rosbag2 folder: no metadata.yaml)");
  if (::access(path.c_str(), R_OK) != 0) bad(path, std::strerror(errno));
  if (st.st_size == 0 && !S_ISDIR(st.st_mode)) bad(path, "the file is empty (0 bytes)");
  const std::string ext = extension(path);
  if (ext == "pcd") return loadPcd(path);
  if (ext == "ply") return loadPly(path);
  if (ext == "bt" || ext == "ot") return loadOctomap(path, ext);
  if (ext == "bag") {
    if (!bag || bag->topic.empty())
      throw Error(ErrorKind::kUsage, "reading the ROS bag '" + path + "' needs --topic");
    return loadBag(path, *bag);
  }
  if (isRos2Recording(path)) {
    if (!bag || bag->topic.empty())
      throw Error(ErrorKind::kUsage, "reading the ROS 2 recording '" + path + "' needs --topic");
    return detail::loadRos2(path, *bag);
  }
  bad(path, "unsupported format '." + ext +
                "' (expected .pcd, .ply, .bag, .mcap, .db3, a rosbag2 folder, .bt or .ot)");
}

std::vector<BagMessage> listBagMessages(const std::string& path, const std::string& topic) {
  if (extension(path) != "bag" && isRos2Recording(path))
    return detail::listRos2Messages(path, topic);
  return detail::listRos1Messages(path, topic);
}

}  // namespace footholds::perception
