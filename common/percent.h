// Percent-encoding (RFC 3986) of a name for a URI: every byte but the unreserved ones
// (letters, digits, - . _ ~) and those listed in `keep` becomes %XX, so that '#', '?', '%' and
// ':' in a file or folder name stay part of it. Header-only, C++ standard library only.
#pragma once

#include <cctype>
#include <string>

namespace footholds {

inline std::string percentEncode(const std::string& s, const char* keep = "") {
  static const char* kHex = "0123456789ABCDEF";
  const std::string kept(keep);
  std::string o;
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' ||
        kept.find(ch) != std::string::npos) {
      o += ch;
    } else {
      o += '%';
      o += kHex[c >> 4];
      o += kHex[c & 15];
    }
  }
  return o;
}

}  // namespace footholds
