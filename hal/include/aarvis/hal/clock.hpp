#pragma once
// Clock interface: monotonic time in nanoseconds and an absolute-time sleep,
// so the executive's deadlines never drift. Implementations: POSIX
// clock_nanosleep(TIMER_ABSTIME) (hal/linux), real-time and lock-step (hal/sim).
#include <cstdint>

namespace aarvis::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  // Interfaces are used through references to one board-owned object.
  Clock(const Clock&) = delete;
  Clock& operator=(const Clock&) = delete;
  Clock(Clock&&) = delete;
  Clock& operator=(Clock&&) = delete;

 protected:
  Clock() = default;

 public:
  virtual std::int64_t now_ns() const noexcept = 0;
  // Returns at or after the absolute monotonic time t_ns.
  virtual void sleep_until(std::int64_t t_ns) noexcept = 0;
};

}  // namespace aarvis::hal
