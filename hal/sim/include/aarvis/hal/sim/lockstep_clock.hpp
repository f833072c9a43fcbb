#pragma once
// The host-sim board's virtual clock. (In real time the board uses
// hal::lnx::PosixClock, the flight board's clock.)
// sleep_until jumps straight to the deadline, so a run goes as fast as the
// machine allows. In pure mode time moves only through sleeps and advance(),
// so a run is bit-for-bit reproducible (tests); with count_compute_time, the
// real compute time between sleeps is added, so stage timings stay
// meaningful in a fast lock-step run of the firmware.
#include <cstdint>

#include "aarvis/hal/clock.hpp"

namespace aarvis::hal::sim {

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

}  // namespace aarvis::hal::sim
