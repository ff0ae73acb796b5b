// File helpers with the project's error conventions: a file that cannot be read is an input
// Error naming the file; outputs appear whole or not at all (write to a temporary, then rename).
#pragma once

#include <cstddef>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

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

/// One file of an output set: its name in the output directory and its bytes, or, when
/// `write` is set, what writes them to a stream (a large document made as it is written).
struct OutputFile {
  std::string name;
  std::string content;
  std::function<void(std::ostream&)> write{};
};

/// Writes a file through a stream (whole or not at all, as writeFileAtomically).
void writeStreamAtomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

/// Writes `files` into the directory `dir` (made if missing) as one set, the last of them its
/// marker (the file whose presence means the set is complete):
///  - the directory is locked (flock on the directory itself) while the set is written, so two
///    processes writing into one folder take turns and never mix their files; a lock held
///    longer than 60 s is an input Error;
///  - temporaries that a killed footholds process left in the directory (NAME.tmp.PID, for a
///    NAME of the set and a PID that no longer runs) are removed first;
///  - every file is written to a temporary beside it; if one cannot be written (a full disk),
///    every temporary is removed and the directory is left as it was;
///  - then the old marker is removed, the files of `set` that this set does not hold (an
///    earlier run's images, say) are removed, the files are renamed into place and the marker
///    last: at no moment does a marker stand beside another set's files.
/// @throws Error (input) naming the file or directory.
void writeOutputSet(const std::string& dir, const std::vector<OutputFile>& files,
                    const std::vector<std::string>& set);

/// Creates the output directory `dir` (and its parents) if missing. @throws Error (input)
/// when it cannot be made or is not a directory.
void makeOutputDirectory(const std::string& dir);

}  // namespace footholds::pipeline
