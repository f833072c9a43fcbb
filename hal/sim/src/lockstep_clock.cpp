#include "aarvis/hal/sim/lockstep_clock.hpp"

#include "aarvis/hal/linux/posix_clock.hpp"

namespace aarvis::hal::sim {

using hal::lnx::monotonic_now_ns;

LockStepClock::LockStepClock(std::int64_t start_ns, bool count_compute_time) noexcept
    : virtual_ns_(start_ns),
      count_compute_(count_compute_time),
      real_mark_ns_(monotonic_now_ns()) {}

std::int64_t LockStepClock::now_ns() const noexcept {
  if (!count_compute_) return virtual_ns_;
  return virtual_ns_ + (monotonic_now_ns() - real_mark_ns_);
}

void LockStepClock::sleep_until(std::int64_t t_ns) noexcept {
  const std::int64_t now = now_ns();
  virtual_ns_ = t_ns > now ? t_ns : now;
  real_mark_ns_ = monotonic_now_ns();
}

}  // namespace aarvis::hal::sim
