#pragma once
// POSIX clock for the Linux boards: CLOCK_MONOTONIC time and an absolute-time
// sleep (clock_nanosleep with TIMER_ABSTIME), so deadlines never drift.
#include <cstdint>

#include "aarvis/hal/clock.hpp"

namespace aarvis::hal::lnx {

// Monotonic time in ns (clock_gettime(CLOCK_MONOTONIC)).
std::int64_t monotonic_now_ns() noexcept;
// Realtime (wall clock) in ns (clock_gettime(CLOCK_REALTIME)).
std::int64_t realtime_now_ns() noexcept;

class PosixClock final : public Clock {
 public:
  std::int64_t now_ns() const noexcept override;
  // clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), retried on EINTR (at most
  // kMaxSleepRetries times; a signal storm cannot hold the loop forever).
  void sleep_until(std::int64_t t_ns) noexcept override;
  std::uint32_t interrupted_sleeps() const noexcept { return interrupted_; }
  static constexpr int kMaxSleepRetries = 64;

 private:
  std::uint32_t interrupted_ = 0;
};

}  // namespace aarvis::hal::lnx
