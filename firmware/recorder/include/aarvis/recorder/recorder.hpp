#pragma once
// The flight recorder (README.md). Per cycle it keeps the frame the pipeline
// processed (Full: raw Y8; Roi: the ROI crop and the frame decimated by N)
// and the cycle's record: state, criteria, measurement, filtered output,
// timings, the CAN frames sent, and every input the executive read (clock,
// camera, CAN), so aarvis-replay can play the cycle again bit for bit.
//
// The loop never waits for it: taps on the board's devices (tap()) fill one
// slot of a fixed ring per cycle (bounded memcpy) between begin_cycle() and
// end_cycle(); a writer thread (SCHED_OTHER) drains the ring into segment
// files. A full ring drops that cycle's record, counted (dropped()). Memory
// is allocated in open() only; the writer allocates nothing per record.
//
// Recording starts at the first cycle (record_at_start) or on start(), and
// ends on stop(): the record-start / record-stop COMMANDs, which the
// firmware's loop hands on between exec.step() and end_cycle(). A stop keeps
// that cycle as the segment's last record and the writer then closes the
// segment (fdatasync); the next start opens a new segment of the same run,
// its first record flagged kFlagRecordStart. A disabled recorder has no
// ring: start() refuses (nothing is allocated at run time).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <pthread.h>

#include "aarvis/executive/executive.hpp"
#include "aarvis/hal/board.hpp"
#include "aarvis/io/error_text.hpp"
#include "aarvis/recorder/format.hpp"
#include "aarvis/tracker/tracker.hpp"

namespace aarvis::recorder {

inline constexpr int kDirCapacity = 512;

struct RecorderConfig {
  bool enabled = false;
  char dir[kDirCapacity] = {};
  Mode mode = Mode::Full;
  int decimation = 4;       // Roi: keep every Nth pixel of every Nth row (1..16)
  int segment_mb = 64;      // a segment file holds at most this many MiB
  int total_mb = 1024;      // the folder's segments together; the oldest go first
  int ring_slots = 32;      // cycles the ring holds (2..1024)
  bool record_at_start = true;  // false: open() allocates, records nothing until start()
};

// Disabled: no ring ([recorder] enabled = false, or the replay's own run).
enum class RecorderState : std::uint8_t { Disabled, Stopped, Recording };
const char* to_string(RecorderState s) noexcept;  // "disabled", "stopped", "recording"

// What the header of every segment says about the run.
struct RunInfo {
  const char* build_id = "";
  std::uint64_t config_hash = 0;
  const char* board = "";
  const char* config_path = "";
  const char* scenario_dir = "";
  int width = 0;
  int height = 0;
};

struct RecorderCounters {
  std::uint32_t offered = 0;    // cycles the loop handed over while recording
  std::uint32_t dropped = 0;    // of them, dropped for a full ring
  std::uint32_t written = 0;    // records on disk
  std::uint32_t write_errors = 0;  // records lost to a write error (the disk)
  std::uint32_t segments = 0;      // segments opened by this run
  std::uint32_t segments_deleted = 0;  // oldest segments removed for total_mb
  std::uint32_t run = 0;
  std::uint32_t starts = 0;  // start() that began recording (not a repeated one)
  std::uint32_t stops = 0;   // stop() that ended it
  int last_errno = 0;
};

class Recorder {
 public:
  Recorder() noexcept;
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  Recorder(Recorder&&) = delete;
  Recorder& operator=(Recorder&&) = delete;

  // Init: checks and creates the folder, picks the run number, allocates the
  // ring and starts the writer. A disabled config opens nothing and returns
  // true. False, with the folder named, if it cannot record.
  bool open(const RecorderConfig& config, const RunInfo& info, io::ErrorText& error) noexcept;
  bool active() const noexcept { return slots_ != nullptr; }
  // The board's devices, each wrapped in a tap (active() only; else b).
  hal::Board tap(const hal::Board& b) noexcept;
  // Roi mode: the ROI to crop, read when the frame is released (after the
  // pipeline ran on it). May be null: the frame's centre quarter.
  void set_roi_source(const tracker::RoiF* roi) noexcept { roi_ = roi; }

  // The flight thread, around exec.step(): never blocks.
  void begin_cycle() noexcept;
  void end_cycle(const executive::CycleRecord& r, std::int64_t start_ns) noexcept;

  // The flight thread, between exec.step() and end_cycle() (a COMMAND
  // accepted in that cycle); never blocks. start(): records from the next
  // cycle; false if there is no ring (Disabled); while recording, no effect.
  // stop(): this cycle is the last record, then the segment is closed;
  // while stopped, no effect.
  bool start() noexcept;
  void stop() noexcept;
  RecorderState state() const noexcept;

  // Drains the ring, stops the writer and syncs the last segment.
  void close() noexcept;
  RecorderCounters counters() const noexcept;
  std::uint32_t dropped() const noexcept { return dropped_; }
  // Bytes of one slot (entry + the mode's pixels): the ring is slots x this.
  std::size_t slot_bytes() const noexcept { return slot_bytes_; }

  // Bench and test hook: the writer sleeps this long before each record it
  // writes (a slow disk). 0: none.
  void inject_writer_stall_ns(std::int64_t ns) noexcept { stall_ns_.store(ns); }
  // Test hook: a paused writer writes nothing (a disk that does not answer).
  void pause_writer(bool paused) noexcept { paused_.store(paused); }

 private:
  class ClockTap;
  class CameraTap;
  class CanTap;
  friend class ClockTap;
  friend class CameraTap;
  friend class CanTap;

  static void* writer_entry(void* self) noexcept;
  void writer_main() noexcept;
  void write_slot(std::uint8_t* slot) noexcept;
  bool open_segment() noexcept;
  void close_segment() noexcept;
  void enforce_total() noexcept;
  bool write_record(std::uint32_t type, void* a, std::size_t na, void* b,
                    std::size_t nb) noexcept;
  void copy_pixels(const hal::Frame& f) noexcept;
  void publish(const executive::CycleRecord& r, std::int64_t start_ns) noexcept;
  CycleEntry* current() noexcept { return filling_ ? reinterpret_cast<CycleEntry*>(cur_) : nullptr; }

  RecorderConfig config_;
  SegmentHeader header_{};
  std::uint8_t* slots_ = nullptr;  // ring_slots x slot_bytes_, from open()
  std::size_t slot_bytes_ = 0;
  std::size_t pixel_capacity_ = 0;
  int nslots_ = 0;
  std::atomic<std::uint64_t> head_{0};  // slots published by the loop
  std::atomic<std::uint64_t> tail_{0};  // slots written by the writer
  std::uint8_t* cur_ = nullptr;
  bool filling_ = false;
  bool recording_ = false;
  bool start_flag_ = false;    // the next record kept is the first after a start
  bool stop_pending_ = false;  // stop() in this cycle: applied by end_cycle()
  std::uint64_t cycle_ = 0;    // the loop's cycles since open (CycleEntry::recorded)
  std::uint32_t starts_ = 0;
  std::uint32_t stops_ = 0;
  // Slots published when the last stop took effect: the writer closes the
  // segment once it has written exactly that many (the flight thread stores).
  std::atomic<std::uint64_t> close_at_{0};
  std::uint32_t offered_ = 0;
  std::uint32_t dropped_ = 0;
  const tracker::RoiF* roi_ = nullptr;
  ClockTap* clock_tap_ = nullptr;
  CameraTap* camera_tap_ = nullptr;
  CanTap* can_tap_ = nullptr;

  // Writer side.
  pthread_t writer_{};
  bool writer_running_ = false;
  std::atomic<bool> stop_{false};
  std::atomic<std::int64_t> stall_ns_{0};
  std::atomic<bool> paused_{false};
  int fd_ = -1;
  std::uint64_t segment_bytes_ = 0;
  std::uint32_t segment_no_ = 0;
  std::uint32_t backoff_ = 0;  // records to skip after a write error
  std::atomic<std::uint32_t> written_{0};
  std::atomic<std::uint32_t> write_errors_{0};
  std::atomic<std::uint32_t> segments_{0};
  std::atomic<std::uint32_t> deleted_{0};
  std::atomic<int> errno_{0};
  // The folder's segments, oldest first (a fixed table: total_mb / segment_mb + 2).
  struct SegmentFile {
    std::uint32_t run;
    std::uint32_t segment;
    std::uint64_t bytes;
  };
  SegmentFile* files_ = nullptr;
  int files_cap_ = 0;
  int files_n_ = 0;
};

}  // namespace aarvis::recorder
