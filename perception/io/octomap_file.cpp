// The OctoMap file reader (.bt binary, .ot full): the header and the tree are checked, without
// recursion, before OctoMap's own reader (which recurses without a bound) reads them.
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "perception/io/common.h"

namespace footholds::perception::io {
namespace {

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

}  // namespace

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

}  // namespace footholds::perception::io
