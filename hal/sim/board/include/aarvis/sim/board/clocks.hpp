#pragma once
// Clocks of the host-sim board.
//  - RealTimeClock: CLOCK_MONOTONIC; sleep_until is clock_nanosleep with
//    TIMER_ABSTIME, so deadlines never accumulate sleep error.
//  - LockStepClock: virtual time. sleep_until jumps straight to the deadline
//    (as fast as possible). In pure mode time moves only through sleeps and
//    advance(), so a run is bit-for-bit reproducible (tests); with
//    count_compute_time, real compute time between sleeps is added, so stage
//    timings stay meaningful in a fast lock-step run of the firmware.
#include <cstdint>

#include "aarvis/hal/clock.hpp"

namespace aarvis::sim {

class RealTimeClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override;
  void sleep_until(std::int64_t t_ns) noexcept override;
};

class LockStepClock final : public hal::Clock {
 public:
  explicit LockStepClock(std::int64_t start_ns = 1'000'000'000,
                         bool count_compute_time = false) noexcept;
  std::int64_t now_ns() const noexcept override;
  void sleep_until(std::int64_t t_ns) noexcept override;
  void advance(std::int64_t ns) noexcept { virtual_ns_ += ns; }

 private:
  std::int64_t virtual_ns_;
  bool count_compute_;
  std::int64_t real_mark_ns_ = 0;
};

// CLOCK_MONOTONIC in ns (also used by the board's parts for bookkeeping).
std::int64_t monotonic_ns() noexcept;

}  // namespace aarvis::sim
