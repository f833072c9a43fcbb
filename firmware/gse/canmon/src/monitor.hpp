#pragma once
// The CAN monitor's core: decodes every ICD frame with aarvis::icd (the
// firmware's own code), checks E2E per message, keeps rates and jitter per
// message, the latest values, and writes per-frame lines / CSV rows and the
// summary. Every frame also goes through the flight controller's receiver
// library (aarvis_rx, firmware/icd/receiver): its status per frame (CSV
// column rx) and its counts and consumer struct in the summary, so the
// ground tool shows what an FC built on the library sees (docs/icd.md maps
// its statuses onto this monitor's counts). Input-agnostic: the caller feeds frames (from a log, stdin or a socket).
#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>

#include "aarvis/icd/messages.hpp"
#include "aarvis/icd/aarvis_rx.h"

namespace aarvis::canmon {

struct MonitorOptions {
  icd::IdMap ids{};
  std::int64_t fast_period_ns = 16666667;  // the 60 Hz frames
  std::int64_t status_period_ns = 0;       // 0: status loss from the counter only
  std::int64_t timeout_ns = 0;             // stale after this (0: off)
};

struct MessageStats {
  std::uint64_t frames = 0;  // every frame on this message's ID
  std::uint64_t decode_errors = 0;
  std::int64_t first_ns = 0;
  std::int64_t last_ns = 0;
  // Welford over the intervals between frames of this message
  std::uint64_t intervals = 0;
  double mean_s = 0.0;
  double m2 = 0.0;
  double min_s = 0.0;
  double max_s = 0.0;
  double rate_hz() const;
  double jitter_s() const;  // standard deviation of the interval
};

class Monitor {
 public:
  explicit Monitor(const MonitorOptions& options = MonitorOptions{});

  // Processes one frame (timestamp_ns = receive time). If `line` is set, writes
  // a one-line description; if `csv` is set, a CSV row.
  void on_frame(const hal::CanFrame& frame, std::ostream* line, std::ostream* csv);

  static void write_csv_header(std::ostream& csv);
  void write_summary(std::ostream& out) const;

  const icd::E2eCounters& e2e(icd::MessageType type) const;
  const MessageStats& stats(icd::MessageType type) const;
  const icd::CommandCounters& commands() const { return commands_.counters(); }
  std::uint64_t other_frames() const { return other_frames_; }
  std::uint64_t e2e_errors() const;  // lost + repeated + corrupt + wrong data ID + wrong length
  // Frames stamped earlier than the frame before them (a log out of order, a
  // clock stepped back): their interval is left out of the statistics.
  std::uint64_t time_reversals() const { return time_reversals_; }
  // The receiver library's state (counts per message, latest values).
  const aarvis_rx_t& rx() const { return rx_; }

 private:
  void write_rx_summary(std::ostream& out) const;

  MonitorOptions options_;
  std::array<icd::E2eChecker, icd::kMessageCount> checkers_{};
  std::array<MessageStats, icd::kMessageCount> stats_{};
  icd::CommandReceiver commands_;
  aarvis_rx_t rx_{};
  std::int64_t rx_last_us_ = 0;  // receive time of the last frame (the FC's "now")
  std::uint64_t other_frames_ = 0;
  std::uint64_t total_frames_ = 0;
  std::uint64_t time_reversals_ = 0;
  // latest decoded values
  bool have_pos_ = false, have_quality_ = false, have_criteria_ = false, have_raw_ = false;
  bool have_integrity_ = false;
  icd::DrogueIntegrity integrity_{};
  bool have_a_ = false, have_b_ = false, have_c_ = false, have_command_ = false;
  icd::DroguePos pos_{};
  icd::DrogueQuality quality_{};
  icd::DrogueCriteria criteria_{};
  icd::DrogueRaw raw_{};
  icd::StatusA status_a_{};
  icd::StatusB status_b_{};
  icd::StatusC status_c_{};
  icd::Command command_{};
  std::int64_t last_ns_ = 0;
};

// The command-line program (main() calls this; tests call it with streams).
// Returns the exit code: 0 ok, 1 usage / I/O error, 2 malformed input,
// 3 E2E errors or time going backwards found and --fail-on-e2e given.
int canmon_main(int argc, const char* const* argv, std::istream& in, std::ostream& out,
                std::ostream& err);

}  // namespace aarvis::canmon
