#include <iostream>

#include "tools/cli.h"

int main(int argc, char** argv) {
  return footholds::tools::runCli(argc, argv, std::cout, std::cerr);
}
