// aarvis-canmon: ground-test CAN monitor for the aarvis ICD (docs/icd.md,
// docs/ground-test.md). See canmon_main() for the options.
#include <iostream>

#include "monitor.hpp"

int main(int argc, char** argv) {
  return aarvis::canmon::canmon_main(argc, argv, std::cin, std::cout, std::cerr);
}
