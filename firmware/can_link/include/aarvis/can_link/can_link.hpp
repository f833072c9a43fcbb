#pragma once
// The firmware's CAN link: executive reports -> aarvis::icd frames on a
// hal::CanBus (DROGUE_POS, DROGUE_QUALITY, DROGUE_CRITERIA, DROGUE_RAW every
// cycle; STATUS_A/B/C at the status rate), and COMMAND frames -> validated
// commands (aarvis::icd::CommandReceiver: bad CRC, counter or value is
// counted and never acted on). The one component that knows the ICD's frames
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

 private:
  // Sends; false (counted, and the interval marked CAN-degraded) if the bus refused it.
  bool send(hal::CanFrame& f, std::int64_t t_ns) noexcept;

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
};

icd::TrackState to_icd(executive::OutputState s) noexcept;

}  // namespace aarvis::can_link
