// What the libraries print (OctoMap's warnings, rosbag's console, PCL's) kept off the CLI's
// stderr, whose contract is one line: the file descriptor 2 the libraries write to is a memory
// file; the CLI's own lines go to the real stderr; the captured lines are folded into the
// error line, and `--verbose` lists them.
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace footholds::tools {

/// Redirects file descriptor 2 to a memory file and returns the stream of the real stderr, for
/// the CLI's own lines. With FOOTHOLDS_LIBRARY_OUTPUT=stderr in the environment, or where the
/// memory file cannot be made, nothing is redirected and std::cerr is returned. A crash writes
/// the last 64 KiB of what was captured to the real stderr first. Call once, at start-up.
std::ostream& captureLibraryOutput();

struct LibraryLines {
  std::vector<std::string> first;  ///< the first lines, without their newline
  std::size_t total = 0;           ///< how many lines the libraries wrote
};

/// What the libraries have written since start-up: the first `keep` lines and the count.
LibraryLines libraryOutput(std::size_t keep);

/// " (library output: LINE; and N more lines)" for an error line, or "" when there was none.
std::string libraryOutputNote();

}  // namespace footholds::tools
