#pragma once
// Live SocketCAN input for aarvis-canmon. Compiles wherever <linux/can.h>
// exists; where AF_CAN sockets fail at run time (no can module, no such
// interface, a container) it returns an error naming the interface and why.
#include <iosfwd>
#include <string>

#include "aarvis/hal/can_bus.hpp"

namespace aarvis::canmon {

class Monitor;

// Reads frames from `iface` until SIGINT/SIGTERM, feeding `mon`; with `view`,
// redraws the summary on `out` 4 times a second. Returns 0, or 1 with `error`.
int run_live(const std::string& iface, Monitor& mon, std::ostream* line, std::ostream* csv,
             bool view, std::ostream& out, std::string& error);

// Sends one frame on `iface`. Returns false with `error` on failure.
bool live_send(const std::string& iface, const hal::CanFrame& frame, std::string& error);

}  // namespace aarvis::canmon
