// The baseline of tools/startup_benchmark.py: a C++ program that does nothing (it still
// loads libstdc++, as every C++ program does).
#include <iostream>

int main() {
  std::cout.flush();
  return 0;
}
