// Helpers shared by the command line (cli.cpp) and its cloud module (cloud.cpp).
#pragma once

#include <string>
#include <vector>

#include "common/recording.h"
#include "perception/push_plane.h"

namespace footholds::tools {

/// One line: newlines in library messages would break the "one error line" contract.
std::string oneLine(std::string s);

/// Parses "A,B,..." into exactly n finite numbers. @throws Error (usage) naming the flag.
std::vector<double> parseNumbers(const std::string& text, std::size_t n, const std::string& flag,
                                 const std::string& form);

perception::Vec3 parseVec3(const std::string& text, const std::string& flag);

/// Whether a path names a ROS bag: ends in .bag, in any case (as the loader reads extensions).
bool isBag(const std::string& path);

/// "12 ms"
std::string fmtMs(double ms);

}  // namespace footholds::tools
