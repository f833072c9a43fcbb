#include "aarvis/sim/board/clocks.hpp"

#include <cerrno>
#include <ctime>

namespace aarvis::sim {

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  (void)clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

std::int64_t RealTimeClock::now_ns() const noexcept { return monotonic_ns(); }

void RealTimeClock::sleep_until(std::int64_t t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000LL);
  // Absolute sleep: an interrupted sleep resumes toward the same instant.
  for (int i = 0; i < 1000; ++i) {
    if (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != EINTR) break;
  }
}

LockStepClock::LockStepClock(std::int64_t start_ns, bool count_compute_time) noexcept
    : virtual_ns_(start_ns), count_compute_(count_compute_time), real_mark_ns_(monotonic_ns()) {}

std::int64_t LockStepClock::now_ns() const noexcept {
  if (!count_compute_) return virtual_ns_;
  return virtual_ns_ + (monotonic_ns() - real_mark_ns_);
}

void LockStepClock::sleep_until(std::int64_t t_ns) noexcept {
  const std::int64_t now = now_ns();
  virtual_ns_ = t_ns > now ? t_ns : now;
  real_mark_ns_ = monotonic_ns();
}

}  // namespace aarvis::sim
