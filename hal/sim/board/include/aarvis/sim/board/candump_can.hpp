#pragma once
// The host-sim board's CAN bus: every sent frame becomes a `candump -l` line,
//   (seconds.micros) vcan0 ID#DATA
// (ID: 3 hex digits for 11-bit IDs, 8 for extended ones; DATA: hex, upper
// case). Times are the board clock relative to open(), so a lock-step run
// writes the same log every time. Received frames (COMMAND from the flight
// controller) come from a file or a FIFO in the same format; a frame is
// delivered once the board clock has reached its timestamp. A regular input
// file is checked whole at open() (a malformed line or time going backwards
// is an init error naming file:line); from a FIFO, malformed lines are
// skipped and counted as error frames.
#include <cstdint>
#include <cstdio>

#include "aarvis/hal/can_bus.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::sim {

// Parses one candump -l line. Returns false if malformed. On success fills
// `frame` (timestamp_ns = the line's time) and copies the interface name
// into iface (up to iface_cap - 1 characters) if iface is not null.
bool parse_candump_line(const char* line, hal::CanFrame& frame, char* iface = nullptr,
                        int iface_cap = 0) noexcept;
// Formats a frame as a candump -l line (with '\n'); returns its length, or
// -1 if it does not fit.
int format_candump_line(const hal::CanFrame& frame, std::int64_t time_ns, const char* iface,
                        char* out, int cap) noexcept;

class CandumpCanBus final : public hal::CanBus {
 public:
  explicit CandumpCanBus(hal::Clock& clock) noexcept : clock_(clock) {}
  ~CandumpCanBus() override;
  CandumpCanBus(const CandumpCanBus&) = delete;
  CandumpCanBus& operator=(const CandumpCanBus&) = delete;
  CandumpCanBus(CandumpCanBus&&) = delete;
  CandumpCanBus& operator=(CandumpCanBus&&) = delete;

  // Init. log_path or input_path may be null (no log / no input).
  bool open(const char* interface_name, const char* log_path, const char* input_path,
            io::ErrorText& error) noexcept;
  void close() noexcept;

  hal::CanTxResult send(const hal::CanFrame& frame) noexcept override;
  bool receive(hal::CanFrame& out) noexcept override;
  hal::CanStatus status() const noexcept override { return status_; }

  // Fault injection: the next n sends report a full TX queue.
  void inject_tx_queue_full(std::uint32_t n) noexcept { queue_full_left_ = n; }
  void flush() noexcept;

 private:
  bool next_input_line(char* line, int cap) noexcept;
  static bool check_input_file(const char* path, io::ErrorText& error) noexcept;

  hal::Clock& clock_;
  char iface_[16] = "vcan0";
  std::FILE* log_ = nullptr;
  int in_fd_ = -1;
  std::int64_t t0_ = 0;
  hal::CanStatus status_;
  std::uint32_t queue_full_left_ = 0;
  bool have_pending_ = false;
  hal::CanFrame pending_;
  char in_buf_[4096] = {};
  int in_len_ = 0;
  static constexpr std::size_t kLogBuffer = 1 << 16;
  char log_buf_[kLogBuffer] = {};
};

}  // namespace aarvis::sim
