#pragma once
// Live SocketCAN input for aarvis-canmon. Compiles wherever <linux/can.h>
// exists; where AF_CAN sockets fail at run time (no can module, no such
// interface, a container) it returns an error naming the interface and why.
#include <iosfwd>
#include <string>

#include "aarvis/hal/can_bus.hpp"
#include "aarvis/icd/messages.hpp"

namespace aarvis::canmon {

class Monitor;

// Reads frames from `iface` until SIGINT/SIGTERM, feeding `mon`; with `view`,
// redraws the summary on `out` 4 times a second. Returns 0, or 1 with `error`.
int run_live(const std::string& iface, Monitor& mon, std::ostream* line, std::ostream* csv,
             bool view, std::ostream& out, std::string& error);

// Sends one frame on `iface`. Returns false with `error` on failure.
bool live_send(const std::string& iface, const hal::CanFrame& frame, std::string& error);

// Ground-test commanding on a live bus: sends COMMAND `command` on `iface`
// and reads the firmware's verdict from STATUS_B (commands accepted /
// rejected counters, 5 Hz): the STATUS_B before sending is the reference.
// `counter` < 0 picks the alive counter: the last one sent on this interface
// (kept in ${TMPDIR:-/tmp}/aarvis-canmon.<iface>.counter) + 1, so successive
// commands are never repeats the firmware must reject. Writes what happened
// on `out`. Returns 0 accepted, 4 rejected or not confirmed within
// `confirm_ms`, 1 with `error` if it could not send.
int live_command(const std::string& iface, icd::Command command, int counter, const icd::IdMap& ids,
                 int confirm_ms, std::ostream& out, std::string& error);

}  // namespace aarvis::canmon
