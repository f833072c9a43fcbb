#pragma once
// The host-sim board's Health: no watchdog to feed, so it counts. Each kick
// is stamped with the board clock (lock-step or real time), and the longest
// gap between two kicks is kept, so the run summary can show whether a
// watchdog of a given timeout would have fired. The healthy line is a flag
// and a count of its changes.
#include <cstdint>

#include "aarvis/hal/clock.hpp"
#include "aarvis/hal/health.hpp"

namespace aarvis::hal::sim {

class CountingHealth final : public hal::Health {
 public:
  explicit CountingHealth(const hal::Clock& clock) noexcept : clock_(clock) {}

  void kick_watchdog() noexcept override {
    const std::int64_t t = clock_.now_ns();
    if (kicks_ == 0) {
      first_kick_ns_ = t;
    } else if (t - last_kick_ns_ > max_gap_ns_) {
      max_gap_ns_ = t - last_kick_ns_;
    }
    last_kick_ns_ = t;
    ++kicks_;
  }

  void set_healthy(bool healthy) noexcept override {
    if (reported_ && healthy != healthy_) ++healthy_changes_;
    if (!healthy) ++unhealthy_reports_;
    healthy_ = healthy;
    reported_ = true;
  }

  std::uint64_t kicks() const noexcept { return kicks_; }
  // Board clock time of the first / last kick (0 before the first kick).
  std::int64_t first_kick_ns() const noexcept { return first_kick_ns_; }
  std::int64_t last_kick_ns() const noexcept { return last_kick_ns_; }
  // Longest time between two consecutive kicks (0 with fewer than two).
  std::int64_t max_kick_gap_ns() const noexcept { return max_gap_ns_; }

  // The last value set (false before any set_healthy call: see reported()).
  bool healthy() const noexcept { return healthy_; }
  bool reported() const noexcept { return reported_; }
  // Changes of the value; the first report is not a change.
  std::uint32_t healthy_changes() const noexcept { return healthy_changes_; }
  // set_healthy(false) calls (the executive: one per cycle with a camera fault).
  std::uint64_t unhealthy_reports() const noexcept { return unhealthy_reports_; }

 private:
  const hal::Clock& clock_;
  std::uint64_t kicks_ = 0;
  std::int64_t first_kick_ns_ = 0;
  std::int64_t last_kick_ns_ = 0;
  std::int64_t max_gap_ns_ = 0;
  bool healthy_ = false;
  bool reported_ = false;
  std::uint32_t healthy_changes_ = 0;
  std::uint64_t unhealthy_reports_ = 0;
};

}  // namespace aarvis::hal::sim
