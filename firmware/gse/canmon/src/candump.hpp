#pragma once
// Parser of candump text lines, both formats can-utils writes:
//   log (candump -l, and the host-sim board): (1700000000.123456) vcan0 301#0102030405060708
//   default (candump, optionally -t a/d/z):    [(1700000000.123456)]  vcan0  301   [8]  01 02 ...
// 3 hex digits are a standard (11-bit) ID, 8 an extended one. Remote frames
// (`301#R`, `[0]  remote request`) parse with dlc 0 and remote = true.
#include <cstdint>
#include <string>

#include "aarvis/hal/can_bus.hpp"

namespace aarvis::canmon {

struct CandumpLine {
  bool has_time = false;     // the line carried a (seconds.fraction) timestamp
  std::int64_t time_ns = 0;  // that timestamp, in ns
  std::string iface;         // e.g. vcan0
  hal::CanFrame frame;       // timestamp_ns = time_ns when has_time
  bool remote = false;
};

enum class ParseResult { Frame, Blank, Error };

// Parses one line (without the newline). Blank: only whitespace, or a comment
// (first non-blank character '#'), the rule --can-in uses too. On Error,
// `error` says what is wrong.
ParseResult parse_candump_line(const std::string& line, CandumpLine& out, std::string& error);

// The line without a leading UTF-8 byte-order mark (editors write one at the
// start of a file); true in `had` if there was one.
std::string strip_utf8_bom(const std::string& line, bool& had);

// Formats a frame as a candump -l log line: "(s.uuuuuu) iface ID#DATA".
std::string format_log_line(const hal::CanFrame& frame, const std::string& iface);

}  // namespace aarvis::canmon
