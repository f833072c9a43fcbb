#pragma once
// What a board hands the flight application: one clock, one camera, one CAN
// bus and the health output, each a reference to an object the board owns
// for the life of the process. The topology wires these into the executive;
// nothing above the board knows which implementation is behind them.
#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/can_bus.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/hal/health.hpp"

namespace aarvis::hal {

struct Board {
  Clock& clock;
  Camera& camera;
  CanBus& can;
  Health& health;
};

}  // namespace aarvis::hal
