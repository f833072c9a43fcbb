// libFuzzer target: the two candump line parsers, the host-sim board's
// (hal::sim::parse_candump_line, C string, fixed iface buffer) and canmon's
// (canmon::parse_candump_line, std::string). The input is split at '\n'.
// Invariants: no crash / UB; a parsed frame has dlc <= 8 and an ID within
// 11 (standard) or 29 (extended) bits; the iface text fits its buffer;
// sim's parse -> format -> parse round-trips the frame.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "aarvis/hal/sim/candump_can.hpp"
#include "candump.hpp"

namespace {
bool frame_ok(const aarvis::hal::CanFrame& f) {
  if (f.dlc > 8) return false;
  return f.extended ? f.id <= 0x1FFFFFFFU : f.id <= 0x7FFU;
}
bool same(const aarvis::hal::CanFrame& a, const aarvis::hal::CanFrame& b) {
  return a.id == b.id && a.extended == b.extended && a.dlc == b.dlc &&
         std::memcmp(a.data, b.data, a.dlc) == 0;
}
char g_line[4096];
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::size_t start = 0;
  while (start <= size) {
    std::size_t end = start;
    while (end < size && data[end] != '\n') ++end;
    const std::size_t n = end - start;
    if (n < sizeof g_line) {
      std::memcpy(g_line, data + start, n);
      g_line[n] = '\0';
      aarvis::hal::CanFrame f;
      char iface[16];
      std::memset(iface, 0x55, sizeof iface);
      if (aarvis::hal::sim::parse_candump_line(g_line, f, iface, static_cast<int>(sizeof iface))) {
        if (!frame_ok(f)) std::abort();
        if (std::memchr(iface, '\0', sizeof iface) == nullptr) std::abort();
        char out[128];
        const int len = aarvis::hal::sim::format_candump_line(f, f.timestamp_ns, iface, out,
                                                         static_cast<int>(sizeof out));
        if (len > 0) {
          aarvis::hal::CanFrame g;
          if (!aarvis::hal::sim::parse_candump_line(out, g, nullptr, 0) || !same(f, g)) std::abort();
        }
      }
      aarvis::canmon::CandumpLine line;
      std::string error;
      const std::string text(g_line, n);
      const auto r = aarvis::canmon::parse_candump_line(text, line, error);
      if (r == aarvis::canmon::ParseResult::Frame && !frame_ok(line.frame)) std::abort();
      if (r == aarvis::canmon::ParseResult::Error && error.empty()) std::abort();
    }
    start = end + 1;
  }
  return 0;
}
