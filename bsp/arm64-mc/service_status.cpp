#include "aarvis/bsp/service_status.hpp"

#include <cstdio>

#include "aarvis/hal/strings.hpp"

namespace aarvis::bsp {

const char* ServiceStatus::after_cycle(const executive::CycleRecord& r, hal::CanControllerState can,
                                       std::int64_t recorder_dropped,
                                       const char* recorder_state) noexcept {
  if (!started_) {
    // The window opens at the first cycle: its first line one second later.
    started_ = true;
    next_ns_ = r.deadline_ns + kPeriodNs;
  }
  ++cycles_;
  if (r.frame == executive::FrameCondition::Fresh) ++fresh_;
  if (r.overran) ++overruns_;
  if (r.camera != hal::CameraStatus::Ok) ++camera_faults_;
  if (r.deadline_ns < next_ns_) return nullptr;

  const executive::PositionReport& p = r.report;
  int n = 0;
  if (p.filtered_valid) {
    n = std::snprintf(text_, sizeof text_, "%s pos=(%+.3f %+.3f %+.3f) m", executive::to_string(p.state),
                      p.filtered_m[0], p.filtered_m[1], p.filtered_m[2]);
  } else {
    n = std::snprintf(text_, sizeof text_, "%s pos=none", executive::to_string(p.state));
  }
  if (n < 0) n = 0;
  const auto used = static_cast<std::size_t>(n) < sizeof text_ ? static_cast<std::size_t>(n)
                                                               : sizeof text_ - 1;
  const int m = std::snprintf(text_ + used, sizeof text_ - used,
                              " fps=%u/%u overruns=%u camera-faults=%u can=%s", fresh_, cycles_,
                              overruns_, camera_faults_, hal::to_string(can));
  std::size_t at = used + (m > 0 ? static_cast<std::size_t>(m) : 0U);
  if (recorder_state != nullptr && at < sizeof text_) {
    const int k = std::snprintf(text_ + at, sizeof text_ - at, " rec=%s", recorder_state);
    at += k > 0 ? static_cast<std::size_t>(k) : 0U;
  }
  if (recorder_dropped >= 0 && at < sizeof text_) {
    (void)std::snprintf(text_ + at, sizeof text_ - at, " rec-dropped=%lld",
                        static_cast<long long>(recorder_dropped));
  }
  // The next window starts on this line's second, so a stalled cycle that
  // jumps the grid gives one line, not a burst of catch-up lines.
  next_ns_ = r.deadline_ns + kPeriodNs;
  cycles_ = 0;
  fresh_ = 0;
  overruns_ = 0;
  camera_faults_ = 0;
  ++lines_;
  return text_;
}

}  // namespace aarvis::bsp
