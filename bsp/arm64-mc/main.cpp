// aarvis-fw on the arm64-mc board (docs/target.md): the flight application
// on the mission computer's V4L2 camera, SocketCAN and POSIX clock.
#include <memory>

#include "aarvis/app/firmware.hpp"
#include "aarvis/bsp/arm64_mc_board.hpp"

int main(int argc, char** argv) {
  // Init-time storage for the whole process.
  const auto board = std::make_unique<aarvis::bsp::Arm64McBoard>();  // flight-ok: init
  return aarvis::app::run(argc, argv, *board);
}
