// The PCD reader (the format of PCL's documentation, "The PCD (Point Cloud Data) file
// format"): ascii, binary and binary_compressed, x, y, z float32. Binary data is read where it
// lies in the file (mapped), compressed data where it was decompressed.
#include <lzf.h>
#include <strings.h>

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
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "perception/io/common.h"

namespace footholds::perception::io {
namespace {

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

/// Whether the token [t, e) (no NUL in it) is a decimal number, or nan / inf / infinity (any
/// case, signed): what PCL's ASCII reader reads the same way (not hexadecimal floats, not NaN
/// payloads).
bool plainNumber(const char* t, const char* e) {
  if (t < e && (*t == '+' || *t == '-')) ++t;
  const auto n = static_cast<std::size_t>(e - t);
  auto is = [&](const char* w, std::size_t len) { return n == len && !strncasecmp(t, w, len); };
  if (is("nan", 3) || is("inf", 3) || is("infinity", 8)) return true;
  static const auto numeric = [] {
    std::array<bool, 256> a{};
    for (const char* c = "0123456789+-.eE"; *c; ++c) a[static_cast<unsigned char>(*c)] = true;
    return a;
  }();
  for (const char* q = t; q < e; ++q)
    if (!numeric[static_cast<unsigned char>(*q)]) return false;
  return true;
}

/// A token plainNumber accepted, as strtof reads it: from_chars (faster) where it reads the
/// whole token, else strtof on a copy of it (out of range: inf or 0; or not a number). False
/// when not all of it is a number.
bool parseFloat(const char* t, const char* e, float* out) {
  const char* b = e - t >= 2 && *t == '+' && t[1] != '+' && t[1] != '-' ? t + 1
                  : e - t == 1 && *t == '+'                             ? t + 1
                                                                        : t;
  const std::from_chars_result r = std::from_chars(b, e, *out);
  if (r.ec == std::errc() && r.ptr == e) return true;
  const std::string copy(t, e);
  char* end = nullptr;
  *out = std::strtof(copy.c_str(), &end);
  return end != copy.c_str() && *end == '\0';
}

/// The ASCII point data of [data, end) (from the header's end, where it lies in the mapped
/// file or as read into memory) into `c`, token by token.
void parseAscii(const std::string& path, const PcdHeader& h, const std::array<std::uint64_t, 3>& at,
                const char* data, const char* end, PclCloud& c) {
  const std::size_t n = c.size();
  std::size_t i = 0, line_no = 0;
  std::vector<std::pair<const char*, const char*>> tok;
  auto sep = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\r'; };
  // One pass over each line's bytes: its end, its values, and no NUL in it.
  for (const char* q = data; q < end;) {
    tok.clear();
    const char* t = q;
    while (t < end && *t != '\n') {
      while (t < end && sep(*t)) ++t;
      if (t == end || *t == '\n') break;
      const char* te = t;
      while (te < end && *te != '\n' && !sep(*te)) {
        if (*te == '\0')
          bad(path, "data line " + std::to_string(line_no + 1) + " holds binary bytes");
        ++te;
      }
      tok.emplace_back(t, te);
      t = te;
    }
    ++line_no;
    q = t < end ? t + 1 : end;
    if (tok.empty()) continue;  // a blank line
    if (i == n)
      bad(path,
          "the header declares " + std::to_string(n) + " points but the file has more data lines");
    if (tok.size() != h.tokens)
      bad(path, "data line " + std::to_string(line_no) + " has " + std::to_string(tok.size()) +
                    " values, the header declares " + std::to_string(h.tokens));
    float xyz[3];
    for (int k = 0; k < 3; ++k) {
      const auto& [v, ve] = tok[static_cast<std::size_t>(at[static_cast<std::size_t>(k)])];
      if (!plainNumber(v, ve) || !parseFloat(v, ve, &xyz[k]))
        bad(path, "data line " + std::to_string(line_no) + ": '" + shown(std::string(v, ve)) +
                      "' is not a number");
    }
    pcl::PointXYZ& p = c[i++];
    p.x = xyz[0], p.y = xyz[1], p.z = xyz[2];
  }
  if (i != n)
    bad(path, "the header declares " + std::to_string(n) + " points but the file has " +
                  std::to_string(i) + " data lines");
}

/// The point data of a PCD file whose header `h` was read and checked by readPcdHeader.
PointCloud readPcdData(const std::string& path, const PcdHeader& h) {
  const std::array<std::uint64_t, 3> at = xyzFields(path, h);
  const std::size_t n = static_cast<std::size_t>(h.points);
  if (n == 0) bad(path, "the cloud is empty (0 points)");
  // The cloud is made once the data is known to hold it (compressed: once it decompressed).
  auto make = [&] {
    return newCloud(n, static_cast<std::uint32_t>(h.width), static_cast<std::uint32_t>(h.height));
  };
  // The file mapped once; a descriptor opened only for a file that cannot be mapped.
  const std::shared_ptr<const MappedFile> file = MappedFile::open(path);
  std::optional<Fd> opened;
  auto fd = [&]() -> int {
    if (!opened) {
      opened.emplace(path);
      if (opened->fd < 0) bad(path, std::strerror(errno));
    }
    return opened->fd;
  };
  if (h.data == "ascii") {
    PclCloud::Ptr c = make();
    // Parsed where the bytes lie in the mapped file.
    if (file && h.data_offset <= file->size()) {
      parseAscii(path, h, at, file->data() + h.data_offset, file->data() + file->size(), *c);
      return wrap(c);
    }
    // A file that cannot be mapped: its data read into memory (to the end of the file), then
    // parsed the same way.
    std::string data;
    for (std::uint64_t pos = h.data_offset;;) {
      const std::size_t at_end = data.size();
      data.resize(at_end + (std::size_t{1} << 20));
      const ssize_t got =
          ::pread(fd(), data.data() + at_end, data.size() - at_end, static_cast<off_t>(pos));
      if (got < 0 && errno == EINTR) {
        data.resize(at_end);
        continue;
      }
      if (got < 0) bad(path, std::strerror(errno));
      data.resize(at_end + static_cast<std::size_t>(got));
      if (got == 0) break;
      pos += static_cast<std::uint64_t>(got);
    }
    parseAscii(path, h, at, data.data(), data.data() + data.size(), *c);
    return wrap(c);
  }
  const std::size_t rec = static_cast<std::size_t>(h.point_size);
  const auto width = static_cast<std::uint32_t>(h.width);
  const auto height = static_cast<std::uint32_t>(h.height);
  if (h.data == "binary") {
    // In place: the records are read where they lie in the page cache, a chunk at a time,
    // by whoever reads the cloud; the whole cloud is built only for a caller that asks.
    if (file) return wrap(mappedRecords(path, file, h.data_offset, rec, at, n, width, height));
    PclCloud::Ptr c = make();
    readRecords(path, fd(), h.data_offset, rec, {at[0], at[1], at[2]}, c.get(),
                "truncated: the point data ends early");
    return wrap(c);
  }
  // binary_compressed: two uint32 (compressed and raw size), then LZF data (liblzf),
  // decompressed from where it lies in the file (or from a copy, when it cannot be mapped).
  std::optional<HugeBuffer> copy;
  const char* packed = nullptr;
  const std::uint64_t start = h.data_offset + 8;
  if (file && start <= file->size() && h.compressed_size <= file->size() - start) {
    packed = file->data() + start;
  } else {
    copy.emplace(h.compressed_size);
    if (!preadAll(fd(), copy->data(), copy->size(), start))
      bad(path, "truncated: the compressed data ends early");
    packed = copy->data();
  }
  auto data = std::make_shared<HugeBuffer>(static_cast<std::size_t>(h.points * h.point_size));
  const unsigned got =
      lzf_decompress(packed, h.compressed_size, data->data(), static_cast<unsigned>(data->size()));
  if (got != data->size())
    bad(path, "corrupt: the compressed data does not decompress to the declared " +
                  std::to_string(n) + " points");
  // The decompressed columns are read where they lie, unless the other fields make them
  // larger than the cloud itself.
  if (h.point_size <= sizeof(pcl::PointXYZ)) return wrap(columns(data, at, n, width, height));
  PclCloud::Ptr c = make();
  for (std::size_t i = 0; i < n; ++i) {
    pcl::PointXYZ& p = (*c)[i];
    p.x = floatAt(data->data() + at[0] + 4 * i);
    p.y = floatAt(data->data() + at[1] + 4 * i);
    p.z = floatAt(data->data() + at[2] + 4 * i);
  }
  return wrap(c);
}

}  // namespace

LoadedInput loadPcd(const std::string& path) {
  const PcdHeader h = readPcdHeader(path);
  LoadedInput in;
  in.path = path;
  in.format = "pcd";
  in.points = static_cast<std::size_t>(h.points);
  in.cloud = readPcdData(path, h);
  const auto& v = h.viewpoint;  // tx ty tz qw qx qy qz -> x y z qx qy qz qw
  bool finite = true;
  for (double x : v) finite = finite && std::isfinite(x);
  if (finite && std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]) > 0.5)
    in.viewpoint = std::array<double, 7>{v[0], v[1], v[2], v[4], v[5], v[6], v[3]};
  return in;
}

}  // namespace footholds::perception::io
