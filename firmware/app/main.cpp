// aarvis-fw: the flight application's entry point (see docs/firmware.md).
#include "firmware.hpp"

int main(int argc, char** argv) { return aarvis::app::run(argc, argv); }
