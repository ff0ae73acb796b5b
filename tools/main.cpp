#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "tools/cli.h"

int main(int argc, char** argv) {
  const int code = footholds::tools::runCli(argc, argv, std::cout, std::cerr);
  // Every output is written and closed by now: exit without running the libraries' static
  // destructors or freeing what the last command kept (milliseconds on a large map).
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}
