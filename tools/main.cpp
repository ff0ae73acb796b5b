#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "tools/cli.h"
#include "tools/library_output.h"

int main(int argc, char** argv) {
  // The libraries' own output is kept off stderr, whose contract is one line per command.
  std::ostream& err = footholds::tools::captureLibraryOutput();
  const int code = footholds::tools::runCli(argc, argv, std::cout, err);
  // Every output is written and closed by now: exit without running the libraries' static
  // destructors or freeing what the last command kept (milliseconds on a large map).
  std::cout.flush();
  err.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}
