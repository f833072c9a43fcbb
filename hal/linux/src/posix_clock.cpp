#include "aarvis/hal/linux/posix_clock.hpp"

#include <cerrno>
#include <ctime>

namespace aarvis::hal::lnx {
namespace {
constexpr std::int64_t kNsPerS = 1'000'000'000;

std::int64_t read_clock(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
}
}  // namespace

std::int64_t monotonic_now_ns() noexcept { return read_clock(CLOCK_MONOTONIC); }
std::int64_t realtime_now_ns() noexcept { return read_clock(CLOCK_REALTIME); }

std::int64_t PosixClock::now_ns() const noexcept { return monotonic_now_ns(); }

void PosixClock::sleep_until(std::int64_t t_ns) noexcept {
  if (t_ns < 0) {
    return;
  }
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / kNsPerS);
  ts.tv_nsec = static_cast<long>(t_ns % kNsPerS);
  for (int i = 0; i < kMaxSleepRetries; ++i) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc != EINTR) {
      return;  // 0, or EINVAL for a bad time: nothing to wait for
    }
    ++interrupted_;
  }
}

}  // namespace aarvis::hal::lnx
