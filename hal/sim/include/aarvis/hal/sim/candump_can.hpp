#pragma once
// The host-sim board's CAN bus: every sent frame becomes a `candump -l` line,
//   (seconds.micros) vcan0 ID#DATA
// (ID: 3 hex digits for 11-bit IDs, 8 for extended ones; DATA: hex, upper
// case). Times are the board clock relative to open(), so a lock-step run
// writes the same log every time. Received frames (COMMAND from the flight
// controller) come from a regular file or a FIFO in the same format (anything
// else, a directory say, is an init error); a frame is delivered once the
// board clock has reached its timestamp, the log's own timeline, and is
// stamped with that instant on the board clock (open() + the line's time: the
// receive time TIME_SYNC pairs are taken against). Blank lines,
// lines whose first non-blank character is '#', a UTF-8 byte-order mark at the
// start and a final line without a newline are accepted. A frame on another
// interface than the bus's own (can.interface) is not for this firmware: a
// regular input file is checked whole at open() (a malformed line, another
// interface or time going backwards is an init error naming file:line); from
// a FIFO, such lines are skipped and counted as error frames.
//
// Log writing: send() formats the line into a fixed ring of kLogSlots lines
// and returns; a writer thread (normal scheduling, not the loop's SCHED_FIFO)
// drains the ring every 20 ms into its own buffer and write()s it. A disk that
// stalls then delays the log, not the 60 Hz loop (a 15 ms fwrite stall in
// publish was the one overrun of the idle real-time run,
// docs/results/firmware.md). A full ring (the writer more than ~11 s behind):
// in lock-step the sender waits for room (nothing is lost, up to 5 s); in real
// time it reports QueueFull, as a real controller's full TX queue does, and
// counts the frame as dropped. A failed write (disk full, file size limit)
// loses lines: the file is cut back to its last complete line, nothing more
// is written, and every line from there on is counted in
// log_counters().lines_lost (and as a dropped frame). finish_log() writes the
// rest, syncs and closes the file and says whether the log is complete.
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

// Blank (spaces, tabs, CR only) or a comment (first non-blank character '#'):
// the candump readers skip these lines (aarvis-canmon uses the same rule).
bool candump_line_is_blank_or_comment(const char* line) noexcept;
// The line without a leading UTF-8 byte-order mark (EF BB BF), which editors
// put at the start of a file.
const char* skip_utf8_bom(const char* line) noexcept;

// What became of the CAN log's lines. Complete: every line queued is in the
// file and the file was synced and closed without error.
struct CanLogCounters {
  std::uint64_t lines_queued = 0;   // frames sent and handed to the log writer
  std::uint64_t lines_written = 0;  // complete lines the file holds
  std::uint64_t lines_lost = 0;     // queued but not in the file (a write failed)
  std::uint32_t ring_overflows = 0;  // real time: sends refused (QueueFull), never queued
  int error_number = 0;  // errno of the first failed write, sync or close; 0 if none
  bool complete() const noexcept { return lines_lost == 0 && error_number == 0; }
};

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
  // Waits (up to 5 s) until the writer has written every line sent so far.
  void flush() noexcept;
  // After the last send: flush(), stop the writer, fsync and close the log.
  // Returns log_counters().complete(). No allocation (the loop's last call).
  bool finish_log() noexcept;
  // Lines the ring had no room for (real time only).
  std::uint32_t log_overflows() const noexcept { return log_overflows_; }
  // The log's line counts so far (exact once finish_log() has returned).
  CanLogCounters log_counters() const noexcept;
  // The log's path as given to open() ("" without a log).
  const char* log_path() const noexcept { return log_path_; }

  static constexpr std::uint32_t kLogSlots = 2048;  // ~11 s of 180 frames/s

 private:
  struct LogSlot {
    std::uint8_t len = 0;
    char text[79] = {};  // the longest line (15-character interface, extended ID) is 63
  };

  bool open_log(const char* path, io::ErrorText& error) noexcept;
  bool open_input(const char* path, io::ErrorText& error) noexcept;
  bool next_input_line(char* line, int cap) noexcept;
  bool check_input_file(const char* path, io::ErrorText& error) noexcept;
  static void* writer_entry(void* self) noexcept;
  void writer_main() noexcept;
  void drain() noexcept;      // writer thread: ring -> buffer -> file
  void write_out() noexcept;  // writer thread: the buffer -> file (or counted lost)
  bool wait_for_room(std::uint32_t head) noexcept;
  bool wait_until_drained() noexcept;

  hal::Clock& clock_;
  char iface_[16] = "vcan0";  // IFNAMSIZ: at most 15 characters
  char log_path_[256] = {};
  int log_fd_ = -1;
  bool log_is_regular_ = false;
  int in_fd_ = -1;
  bool in_first_line_ = true;  // a byte-order mark may precede the first line
  std::int64_t t0_ = 0;
  hal::CanStatus status_;
  std::uint32_t queue_full_left_ = 0;
  bool have_pending_ = false;
  hal::CanFrame pending_;
  char in_buf_[4096] = {};
  int in_len_ = 0;
  static constexpr std::size_t kLogBuffer = 1 << 16;
  // The writer thread's: lines drained from the ring, not yet written.
  char log_buf_[kLogBuffer] = {};
  std::size_t log_buf_len_ = 0;
  std::uint64_t log_buf_lines_ = 0;
  std::uint64_t file_bytes_ = 0;  // complete lines written so far, in bytes
  bool write_failed_ = false;     // after a failed write nothing more is written

  // Single producer (send), single consumer (the writer thread); free-running
  // counters, slot = counter % kLogSlots.
  LogSlot ring_[kLogSlots];
  std::atomic<std::uint32_t> head_{0};
  std::atomic<std::uint32_t> tail_{0};
  std::atomic<bool> writer_stop_{false};
  std::atomic<std::uint32_t> done_{0};  // lines written or counted lost (<= tail_)
  std::atomic<std::uint32_t> write_failures_{0};  // lines lost, for tx_dropped
  std::atomic<std::uint64_t> lines_written_{0};
  std::atomic<std::uint64_t> lines_lost_{0};
  std::atomic<int> log_errno_{0};
  std::uint64_t lines_queued_ = 0;
  std::uint32_t write_failures_seen_ = 0;
  std::uint32_t log_overflows_ = 0;
  bool wait_when_full_ = true;
  bool writer_running_ = false;
  pthread_t writer_{};
};

}  // namespace aarvis::hal::sim
