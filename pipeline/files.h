// File helpers with the project's error conventions: a file that cannot be read is an input
// Error naming the file; outputs appear whole or not at all (write to a temporary, then rename).
#pragma once

#include <string>

namespace footholds::pipeline {

/// The whole content of a regular file. @throws Error (input) naming the file: missing,
/// a directory, unreadable.
std::string readFile(const std::string& path);

/// Writes `content` to `path` atomically: a temporary file in the same directory, flushed,
/// then renamed over `path`. On failure nothing is left behind. @throws Error (input).
void writeFileAtomically(const std::string& path, const std::string& content);

/// Creates the output directory `dir` (and its parents) if missing. @throws Error (input)
/// when it cannot be made or is not a directory.
void makeOutputDirectory(const std::string& dir);

}  // namespace footholds::pipeline
