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
//
// Log writing: send() formats the line into a fixed ring of kLogSlots lines
// and returns; a writer thread (normal scheduling, not the loop's SCHED_FIFO)
// drains the ring into the file every 20 ms and flushes it. A disk that stalls
// then delays the log, not the 60 Hz loop (a 15 ms fwrite stall in publish
// was the one overrun of the idle real-time run, docs/results/firmware.md).
// A full ring (the writer more than ~11 s behind): in lock-step the sender
// waits for room (nothing is lost, up to 5 s); in real time it reports
// QueueFull, as a real controller's full TX queue does, and counts the frame
// as dropped. A failed write is counted as a dropped frame too.
#include <pthread.h>

#include <atomic>
#include <cstdint>
#include <cstdio>

#include "aarvis/hal/can_bus.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::hal::sim {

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
  // wait_when_full: lock-step (wait for the writer) or real time (QueueFull).
  bool open(const char* interface_name, const char* log_path, const char* input_path,
            io::ErrorText& error, bool wait_when_full = true) noexcept;
  void close() noexcept;

  hal::CanTxResult send(const hal::CanFrame& frame) noexcept override;
  bool receive(hal::CanFrame& out) noexcept override;
  hal::CanStatus status() const noexcept override { return status_; }

  // Fault injection: the next n sends report a full TX queue.
  void inject_tx_queue_full(std::uint32_t n) noexcept { queue_full_left_ = n; }
  // Waits (up to 5 s) until the writer has written every line sent so far,
  // then flushes the file.
  void flush() noexcept;
  // Lines the ring had no room for (real time only).
  std::uint32_t log_overflows() const noexcept { return log_overflows_; }

  static constexpr std::uint32_t kLogSlots = 2048;  // ~11 s of 180 frames/s

 private:
  struct LogSlot {
    std::uint8_t len = 0;
    char text[79] = {};  // the longest line (15-character interface, extended ID) is 63
  };

  bool next_input_line(char* line, int cap) noexcept;
  static bool check_input_file(const char* path, io::ErrorText& error) noexcept;
  static void* writer_entry(void* self) noexcept;
  void writer_main() noexcept;
  bool drain() noexcept;  // writer thread: ring -> file; true if it wrote a line
  bool wait_for_room(std::uint32_t head) noexcept;
  bool wait_until_drained() noexcept;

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

  // Single producer (send), single consumer (the writer thread); free-running
  // counters, slot = counter % kLogSlots.
  LogSlot ring_[kLogSlots];
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
  std::atomic<bool> writer_stop_{false};
  std::atomic<std::uint32_t> write_failures_{0};
  std::uint32_t write_failures_seen_ = 0;
  std::uint32_t log_overflows_ = 0;
  bool wait_when_full_ = true;
  bool writer_running_ = false;
  pthread_t writer_{};
};

}  // namespace aarvis::hal::sim
