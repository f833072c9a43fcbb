#pragma once
// aarvis-fw's command line. One parser for every board; what a board does
// with an option (or refuses) is the board's (BoardPort::check_options).
#include "aarvis/io/error_text.hpp"

namespace aarvis::app {

struct Options {
  const char* board = nullptr;     // --board: must name this executable's board if given
  const char* scenario = nullptr;  // host-sim: directory, or a scenario name for aarvis-sim
  const char* config = nullptr;    // default: bsp/<board>/config.toml of the source tree
  const char* can_log = "aarvis-fw.candump.log";
  const char* can_in = nullptr;  // COMMAND frames (candump -l format), file or FIFO
  const char* faults = nullptr;  // host-sim: fault script (docs/faults.md)
  bool lockstep = false;
  bool lockstep_counts_compute = true;  // false: pure virtual time (bit-reproducible tests)
  bool quiet = false;                   // no live line
  bool realtime_priority = true;        // real-time clock: SCHED_FIFO + mlockall if permitted
  double duration_s = 0.0;              // 0: until the scenario ends
  // Not a command-line option: aarvis-replay --recording plays a recording
  // with its configuration, whose [recorder] must not record the replay.
  bool recorder_off = false;
};

// Parses argv. Returns 0 to go on, 1 for a usage error (message in error),
// 2 if it printed --help/--version and the program should exit 0.
int parse_options(int argc, char** argv, Options& out, io::ErrorText& error) noexcept;

}  // namespace aarvis::app
