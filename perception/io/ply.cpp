// The PLY reader: the common binary little-endian layout read in place, every other PLY
// (ASCII, big-endian, lists) with the parser of PCL's libpcl_io_ply; the header is checked
// against the data first, as PCL allocates whatever it declares.
#include <pcl/io/ply/ply_parser.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "perception/io/common.h"

namespace footholds::perception::io {
namespace {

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
/// before it of fixed-size records (no lists), x, y, z float32. The records are read where
/// they lie in the file, as a binary PCD's are (or a few hundred KiB at a time from a file that
/// cannot be mapped). Nothing for any other file (PCL's parser reads those).
std::optional<PointCloud> readSimplePly(const std::string& path, const PlyLayout& l) {
  if (l.format != "binary_little_endian") return std::nullopt;
  std::uint64_t offset = l.data_offset;
  for (const PlyLayout::Element& e : l.elements) {
    std::size_t rec = 0;
    std::array<long, 3> at{-1, -1, -1};
    for (const PlyLayout::Property& p : e.properties) {
      if (p.list) return std::nullopt;
      const int k = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
      if (k >= 0) {
        if (at[static_cast<std::size_t>(k)] >= 0 || (p.type != "float" && p.type != "float32"))
          return std::nullopt;
        at[static_cast<std::size_t>(k)] = static_cast<long>(rec);
      }
      rec += static_cast<std::size_t>(p.size);
    }
    if (e.name != "vertex") {
      offset += static_cast<std::uint64_t>(e.count) * rec;  // checked against the file size
      continue;
    }
    if (e.count == 0 || at[0] < 0 || at[1] < 0 || at[2] < 0 || rec == 0) return std::nullopt;
    // PCL keeps a cloud's width as a 32-bit count.
    if (e.count > 0xffffffffULL) return std::nullopt;
    const auto n = static_cast<std::size_t>(e.count);
    const std::array<std::uint64_t, 3> xyz{static_cast<std::uint64_t>(at[0]),
                                           static_cast<std::uint64_t>(at[1]),
                                           static_cast<std::uint64_t>(at[2])};
    if (std::shared_ptr<const MappedFile> file = MappedFile::open(path))
      return wrap(mappedRecords(path, std::move(file), offset, rec, xyz, n,
                                static_cast<std::uint32_t>(n), 1));
    PclCloud::Ptr c = newCloud(n);
    Fd fd(path);
    if (fd.fd < 0) bad(path, std::strerror(errno));
    readRecords(path, fd.fd, offset, rec, xyz, c.get(),
                "truncated: fewer vertices than the header declares");
    return wrap(c);
  }
  return std::nullopt;  // no vertex element: PCL's parser says what is wrong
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

LoadedInput plyInput(const std::string& path, const PointCloud& cloud) {
  LoadedInput in;
  in.path = path;
  in.format = "ply";
  in.points = cloud.size();
  in.cloud = cloud;
  return in;
}

}  // namespace

/// A PLY file's vertices (x, y, z float32) with the PLY parser of PCL's libpcl_io_ply (ASCII
/// and binary of either byte order); the rest of the file is parsed and ignored.
LoadedInput loadPly(const std::string& path) {
  const PlyLayout layout = checkPlyStructure(path);
  if (const std::optional<PointCloud> simple = readSimplePly(path, layout))
    return plyInput(path, *simple);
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
  return plyInput(path, wrap(cloud));
}

}  // namespace footholds::perception::io
