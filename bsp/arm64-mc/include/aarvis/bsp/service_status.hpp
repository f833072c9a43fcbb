#pragma once
// The service's status line (systemd STATUS=, what `systemctl status aarvis`
// shows): the track state, the filtered position, fresh frames, overruns and
// camera faults over the last second, and the CAN controller state. One line
// per second of the executive's deadline grid, so it costs one sendto() a
// second whatever the loop rate; built in a fixed buffer with one bounded
// snprintf (no heap, no exceptions: it runs on the flight thread, after the
// cycle's kick).
#include <cstddef>
#include <cstdint>

#include "aarvis/executive/executive.hpp"
#include "aarvis/hal/can_bus.hpp"

namespace aarvis::bsp {

class ServiceStatus {
 public:
  static constexpr std::int64_t kPeriodNs = 1'000'000'000;
  static constexpr std::size_t kCapacity = 160;  // under SystemdHealth::kMaxStatusText

  // Once per completed cycle. Returns the line when one is due (the first
  // second of the grid has passed since the last one), else null. The text
  // stays valid until the next call. recorder_dropped >= 0: the flight
  // recorder is on and dropped that many records since the start (a ring
  // full: the disk is too slow), shown as rec-dropped=N. recorder_state
  // (recorder::to_string: recording, stopped, disabled), if given, is shown
  // as rec=STATE: whether a record-start / record-stop COMMAND took effect.
  const char* after_cycle(const executive::CycleRecord& record, hal::CanControllerState can,
                          std::int64_t recorder_dropped = -1,
                          const char* recorder_state = nullptr) noexcept;
  // Lines formatted so far.
  std::uint32_t lines() const noexcept { return lines_; }

 private:
  bool started_ = false;
  std::int64_t next_ns_ = 0;
  std::uint32_t cycles_ = 0;
  std::uint32_t fresh_ = 0;
  std::uint32_t overruns_ = 0;
  std::uint32_t camera_faults_ = 0;
  std::uint32_t lines_ = 0;
  char text_[kCapacity] = {};
};

}  // namespace aarvis::bsp
