// aarvis-fw on the host-sim board (docs/firmware.md): the flight application
// on the simulator's camera, a candump-log CAN bus and a lock-step or
// real-time clock.
#include <memory>

#include "aarvis/app/firmware.hpp"
#include "aarvis/bsp/host_sim_board.hpp"

int main(int argc, char** argv) {
  // The board and the firmware are init-time storage for the whole process.
  const auto board = std::make_unique<aarvis::bsp::HostSimBoard>();  // flight-ok: init
  return aarvis::app::run(argc, argv, *board);
}
