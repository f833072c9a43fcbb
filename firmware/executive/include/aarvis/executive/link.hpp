#pragma once
// What the executive publishes and receives, independent of the CAN
// encoding: the firmware's CAN link (firmware/app) turns these into the ICD's
// frames on a hal::CanBus, and decodes COMMAND frames.
#include <cstdint>

#include <Eigen/Core>

#include "aarvis/executive/cycle_work.hpp"

namespace aarvis::executive {

// State in DROGUE_POS.
enum class OutputState : std::uint8_t {
  Standby,    // commanded to standby: no vision work, no position
  Detecting,  // no track yet (start, reset, leaving standby): L = 1, searching
  Tracking,   // a measurement this cycle; the filtered estimate is fresh
  Coasting,   // no measurement this cycle; the estimate is a prediction (valid, flagged)
  Lost,       // a track coasted past coast_time: no valid position until the next measurement
};

const char* to_string(OutputState s) noexcept;

// One DROGUE_POS / DROGUE_QUALITY pair. "raw" is the pose stage's
// measurement of this cycle's frame, at its exposure time; "filtered" is the
// Kalman estimate predicted to send_ns.
struct PositionReport {
  std::uint32_t cycle = 0;  // cycle counter (pairs POS and QUALITY)
  OutputState state = OutputState::Detecting;
  std::int64_t send_ns = 0;
  std::int64_t exposure_ns = 0;  // of the frame measured (or last measured)
  std::int64_t latency_ns = 0;   // send_ns - exposure_ns of this cycle's frame (0 if none)
  bool latency_valid = false;    // this cycle processed a fresh frame: latency_ns is defined
  // raw_valid: published as valid (fused, the track confirmed, its PL within
  // the alert limit); raw_fused: fused into the filter (it passed the gate).
  bool raw_valid = false;
  bool raw_fused = false;
  VisionState raw_state = VisionState::Detecting;  // detector or tracker measured it
  Eigen::Vector3d raw_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d raw_sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d raw_pl_m = Eigen::Vector3d::Zero();  // protection level, when measured
  bool filtered_valid = false;  // an estimate whose PL is within the alert limit
  Eigen::Vector3d filtered_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d filtered_sigma_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d filtered_pl_m = Eigen::Vector3d::Zero();  // when an estimate exists
  // ICD v2: the filter's velocity (probe frame) and its 1-sigma, when an
  // estimate exists, and how many times a filter was started since power-up
  // (a change means the estimate restarted).
  bool filter_running = false;
  Eigen::Vector3d filtered_v_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d filtered_v_sigma_mps = Eigen::Vector3d::Zero();
  std::uint32_t filter_starts = 0;
  // integrity::Fault bits of this cycle: the pipeline's and the executive's.
  std::uint16_t integrity = 0;
  TrackCriteria criteria;
  bool overrun_flag = false;  // the previous cycle overran (see docs/firmware.md)
  bool stale_flag = false;    // this cycle's frame was stale
};

// Health bits of STATUS.
enum HealthBit : std::uint16_t {
  kHealthCameraFault = 1U << 0,  // a camera fault since the last STATUS: status not Ok,
                                 // a frame of the wrong format, an unusable or frozen
                                 // image, or one the work found moved
  kHealthStaleFrames = 1U << 1,  // a stale or repeated frame since the last STATUS
  // A cycle ended after the next deadline (so >= 1 period was skipped)
  // since the last STATUS: STATUS_A CycleOverrun.
  kHealthCycleOverrun = 1U << 2,
  kHealthCanFault = 1U << 3,  // CAN error-passive / bus-off / TX drops
  kHealthStandby = 1U << 4,   // commanded standby
  kHealthCoasting = 1U << 5,
  // A late wake-up or a stage budget overrun since the last STATUS, whether
  // or not the cycle still ended in time: STATUS_A TimingSlip.
  kHealthTimingSlip = 1U << 6,
};

struct StatusReport {
  std::uint32_t sequence = 0;
  std::uint16_t health = 0;  // HealthBit set
  std::uint32_t cycles = 0;
  std::uint32_t cycle_overruns = 0;
  std::uint32_t skipped_periods = 0;
  std::uint32_t late_wakeups = 0;
  std::uint32_t budget_overruns = 0;  // all stages
  // Every timing slip, the STATUS_A TimingSlips counter and the run summary's
  // "timing slips": it advances exactly when kHealthCycleOverrun (a cycle
  // overrun skips >= 1 period) or kHealthTimingSlip is latched.
  std::uint32_t timing_slips() const noexcept {
    return late_wakeups + budget_overruns + skipped_periods;
  }
  std::uint32_t stale_frames = 0;
  std::uint32_t missing_frames = 0;
  std::uint32_t dropped_frames = 0;  // never processed: sequence gaps + wrong format + unusable + frozen
  std::uint32_t can_errors = 0;      // TX drops + error frames
  std::uint32_t commands_rejected = 0;
  std::int64_t max_cycle_ns = 0;  // max cycle time since the previous STATUS
  std::int64_t uptime_ns = 0;
};

// RecordStart / RecordStop are for the flight recorder, not the executive:
// it hands them on in CycleRecord::record_command (firmware/app acts on them).
enum class Command : std::uint8_t { Standby, Track, Reset, RecordStart, RecordStop };

struct LinkCounters {
  std::uint32_t sent = 0;
  std::uint32_t send_failures = 0;
  std::uint32_t commands_accepted = 0;
  std::uint32_t commands_rejected = 0;  // bad CRC, counter or value: never acted on
};

class Link {
 public:
  Link() = default;
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;
  Link(Link&&) = delete;
  Link& operator=(Link&&) = delete;
  virtual ~Link() = default;

  virtual void publish_position(const PositionReport& report) noexcept = 0;
  virtual void publish_status(const StatusReport& status) noexcept = 0;
  // Returns true and sets `out` for one valid command waiting; never blocks.
  virtual bool poll_command(Command& out) noexcept = 0;
  virtual LinkCounters counters() const noexcept = 0;
};

}  // namespace aarvis::executive
