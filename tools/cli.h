// The footholds command line (docs/INTERFACES.md): parses flags, runs a command, and
// maps every error to one stderr line `footholds: error: ...` and the documented exit code.
#pragma once

#include <iosfwd>

namespace footholds::tools {

/// Runs the CLI with the given arguments; returns the process exit code. Never throws.
int runCli(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace footholds::tools
