#include "tools/args.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "common/error.h"

namespace footholds::tools {

std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& flag,
                                 const std::string& form) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double d = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(d)) {
      throw Error(ErrorKind::kUsage, flag + " expects " + form + " (got '" + text + "')");
    }
    v.push_back(d);
  }
  if (v.size() != n || (!text.empty() && text.back() == ',')) {
    throw Error(ErrorKind::kUsage, flag + " expects " + form + " (got '" + text + "')");
  }
  return v;
}

perception::Vec3 parseVec3(const std::string& text, const std::string& flag) {
  const std::vector<double> v = parseNumbers(text, 3, flag, "X,Y,Z");
  return {v[0], v[1], v[2]};
}

std::string fmtMs(double ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f ms", ms);
  return buf;
}

}  // namespace footholds::tools
