// File helpers with the project's error conventions: a file that cannot be read is an input
// Error naming the file; outputs appear whole or not at all (write to a temporary, then rename).
#pragma once

#include <cstddef>
#include <string>

namespace footholds::pipeline {

/// The most a text input (configuration, manifest, problem, profile) may hold: 256 MiB.
inline constexpr std::size_t kTextInputLimit = std::size_t{256} << 20;

/// The whole content of a file (or a pipe). @throws Error (input) naming the file: missing,
/// a directory, unreadable, or longer than `limit` bytes (a device such as /dev/zero, or an
/// endless stream, is refused at that point, not read forever).
std::string readFile(const std::string& path, std::size_t limit = kTextInputLimit);

/// Writes `content` to `path` atomically: a temporary file in the same directory, flushed,
/// then renamed over `path`. On failure nothing is left behind. @throws Error (input).
void writeFileAtomically(const std::string& path, const std::string& content);

/// Creates the output directory `dir` (and its parents) if missing. @throws Error (input)
/// when it cannot be made or is not a directory.
void makeOutputDirectory(const std::string& dir);

}  // namespace footholds::pipeline
