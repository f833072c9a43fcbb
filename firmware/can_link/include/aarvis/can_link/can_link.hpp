#pragma once
// The firmware's CAN link: executive reports -> aarvis::icd frames on a
// hal::CanBus (DROGUE_POS, _QUALITY, _CRITERIA, _RAW, _INTEGRITY, _VEL,
// _TIME every cycle; STATUS_A/B/C and NODE_STATUS at the status rate),
// COMMAND frames -> validated commands (aarvis::icd::CommandReceiver: bad
// CRC, counter or value is counted and never acted on), and the FC's
// TIME_SYNC frames -> the offset that puts DROGUE_TIME on the FC's clock. The one component that knows the ICD's frames
// (README.md).
#include <cstdint>

#include "aarvis/executive/link.hpp"
#include "aarvis/hal/can_bus.hpp"
#include "aarvis/icd/messages.hpp"

namespace aarvis::can_link {

struct CanLinkConfig {
  std::uint32_t base_id = icd::kDefaultBaseId;
  // thrA..C for the criteria's "fired" bits (README.md, CANLINK-002): the
  // tracker's TrackResult::fired differs on hand-over and loss frames.
  double thr_a = 50.0;
  double thr_b_xy_px = 8.0;
  double thr_b_width_px = 5.0;
  double thr_c_percent = 15.0;
  std::uint8_t version[3] = {0, 1, 0};
  std::uint8_t node_id = 0;  // NODE_STATUS, 1..127 (0: not configured)
  // DROGUE_TIME says Synced while the last TIME_SYNC offset is at most this
  // old, Holdover after (docs/icd.md, "Time sync").
  std::int64_t sync_timeout_ns = 3'000'000'000;
  // The sensor has a flight recorder ([recorder] enabled): false rejects a
  // record-start COMMAND as "no recorder" (icd::CommandReceiver).
  bool has_recorder = true;
};

// The FC's clock from TIME_SYNC (two-step, DroneCAN GlobalTimeSync style):
// frame k carries the FC's transmit time of frame k - 1, whose local receive
// time was kept; two frames in sequence (counter + 1) give the offset.
struct TimeSyncCounters {
  std::uint32_t accepted = 0;  // TIME_SYNC frames that passed E2E and decode
  std::uint32_t rejected = 0;  // bad length, CRC, data ID, repeat or value
  std::uint32_t updates = 0;   // offset (re)computed
  // The offsets computed (FC clock - local monotonic), for the summary: on
  // one computer (the VM ground test) their spread is the sync residual.
  std::int64_t offset_min_ns = 0;
  std::int64_t offset_max_ns = 0;
};

class CanLink final : public executive::Link {
 public:
  CanLink(const CanLinkConfig& config, hal::CanBus& bus) noexcept;

  void publish_position(const executive::PositionReport& r) noexcept override;
  void publish_status(const executive::StatusReport& s) noexcept override;
  bool poll_command(executive::Command& out) noexcept override;
  executive::LinkCounters counters() const noexcept override;

  const icd::CommandCounters& command_counters() const noexcept { return receiver_.counters(); }
  const icd::IdMap& ids() const noexcept { return ids_; }
  const TimeSyncCounters& time_sync_counters() const noexcept { return sync_counters_; }
  // The FC's clock at local monotonic time t_ns, if an offset is known.
  bool fc_time_ns(std::int64_t t_ns, std::int64_t& fc_ns) const noexcept;
  icd::TimeSyncState sync_state(std::int64_t now_ns) const noexcept;

 private:
  // Sends; false (counted, and the interval marked CAN-degraded) if the bus refused it.
  bool send(hal::CanFrame& f, std::int64_t t_ns) noexcept;
  void on_time_sync(const hal::CanFrame& f) noexcept;

  CanLinkConfig config_;
  hal::CanBus& bus_;
  icd::IdMap ids_;
  icd::AliveCounters alive_;
  icd::CommandReceiver receiver_;
  executive::LinkCounters counters_;
  std::uint32_t rejected_at_last_status_ = 0;
  // A TX drop, or the controller seen error-passive / bus-off, since the
  // last STATUS_A that went out: STATUS_A CanDegraded (cleared once a
  // STATUS_A reporting it was sent, so the bit shows recovery).
  bool degraded_since_status_ = false;
  // TIME_SYNC: E2E per frame, the previous frame's receive time, the offset.
  icd::E2eChecker sync_checker_{icd::data_id(icd::MessageType::TimeSync), 0, 0};
  TimeSyncCounters sync_counters_;
  bool have_prev_sync_ = false;
  std::uint8_t prev_sync_counter_ = 0;
  std::int64_t prev_sync_rx_ns_ = 0;
  bool have_offset_ = false;
  std::int64_t offset_ns_ = 0;  // FC clock = local monotonic + offset
  std::int64_t offset_at_ns_ = 0;
};

// NODE_STATUS health from the executive's health bits of the interval
// (docs/icd.md, NODE_STATUS).
icd::NodeHealth node_health(std::uint16_t executive_health, bool can_degraded) noexcept;

icd::TrackState to_icd(executive::OutputState s) noexcept;

}  // namespace aarvis::can_link
