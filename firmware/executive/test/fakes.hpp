#pragma once
// Test doubles for the executive: a virtual clock, a camera that makes a
// frame on every acquire, a recording link, a work whose stages can be made
// slow on purpose (they advance the virtual clock) and a health output that
// records when it was kicked.
#include <cstdint>

#include "aarvis/executive/cycle_work.hpp"
#include "aarvis/executive/link.hpp"
#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/hal/health.hpp"

namespace aarvis::executive::test {

class FakeClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override { return now_; }
  void sleep_until(std::int64_t t) noexcept override {
    if (t > now_) now_ = t;
    now_ += oversleep_next_;
    oversleep_next_ = 0;
  }
  void advance(std::int64_t ns) noexcept { now_ += ns; }
  std::int64_t now_ = 1'000'000'000;
  std::int64_t oversleep_next_ = 0;
};

class FakeCamera final : public hal::Camera {
 public:
  explicit FakeCamera(FakeClock& clock) noexcept : clock_(clock) {
    for (std::uint8_t& p : pixels_) p = 100;  // mid-grey: passes the executive's image check
  }
  hal::CameraStatus start() noexcept override { return hal::CameraStatus::Ok; }
  void stop() noexcept override {}
  hal::CameraStatus acquire_latest(hal::Frame& out, std::int64_t) noexcept override {
    if (fail_next_ > 0) {
      --fail_next_;
      return hal::CameraStatus::Timeout;
    }
    out.luma = pixels_;
    out.width = width_next_ > 0 ? width_next_ : 8;
    width_next_ = 0;
    out.height = 8;
    out.stride_bytes = 8;
    out.exposure_ns = clock_.now_ns() - exposure_age_ns_;
    if (!repeat_next_) {
      sequence_ += 1U + skip_next_;
      // A live sensor's temporal noise: every new frame differs in the
      // last bit (0/1 and 254/255 stay clipped), unless frozen.
      if (!frozen_) {
        for (std::uint8_t& p : pixels_) p ^= 1U;
      }
    }
    skip_next_ = 0;
    repeat_next_ = false;
    out.sequence = sequence_;
    out.buffer_index = 0;
    ++held_;
    return hal::CameraStatus::Ok;
  }
  void release(const hal::Frame&) noexcept override { --held_; }
  hal::CameraCounters counters() const noexcept override { return {}; }

  FakeClock& clock_;
  std::uint8_t pixels_[64] = {};
  std::uint32_t sequence_ = 0;
  std::int64_t exposure_age_ns_ = 5'000'000;
  bool repeat_next_ = false;
  bool frozen_ = false;          // new sequence numbers, the same image (a stuck sensor)
  std::uint32_t skip_next_ = 0;  // the next frame's sequence jumps by 1 + skip_next_
  int width_next_ = 0;           // > 0: the next frame claims this width
  int fail_next_ = 0;
  int held_ = 0;
};

class RecordingLink final : public Link {
 public:
  void publish_position(const PositionReport& r) noexcept override {
    last_ = r;
    ++positions_;
  }
  void publish_status(const StatusReport& s) noexcept override {
    status_ = s;
    ++statuses_;
  }
  bool poll_command(Command& out) noexcept override {
    if (!has_command_) return false;
    out = command_;
    has_command_ = false;
    return true;
  }
  LinkCounters counters() const noexcept override { return {}; }

  PositionReport last_;
  StatusReport status_;
  int positions_ = 0;
  int statuses_ = 0;
  bool has_command_ = false;
  Command command_ = Command::Track;
};

// Measures a constant position; stages cost `detect_cost_ns` / `pose_cost_ns`
// of virtual time, plus `slow_ns` on the cycle numbered `slow_cycle`.
class ScriptedWork final : public CycleWork {
 public:
  explicit ScriptedWork(FakeClock& clock) noexcept : clock_(clock) {}
  void detect_or_track(const CycleInput& in) noexcept override {
    ++calls_;
    fresh_ = in.frame != nullptr;
    if (in.frame != nullptr) exposure_ = in.frame->exposure_ns;
    if (in.condition == FrameCondition::Stale) ++stale_seen_;
    if (in.frame == nullptr && in.condition == FrameCondition::Fresh) ++bad_input_;
    clock_.advance(detect_cost_ns_);
    if (calls_ == slow_cycle_ || calls_ == slow_cycle2_) clock_.advance(slow_ns_);
  }
  void estimate_pose(Measurement& out) noexcept override {
    clock_.advance(pose_cost_ns_);
    out = Measurement{};
    out.state = VisionState::Tracking;
    if (!fresh_) return;
    out.image_moved = image_moved_;
    out.valid = true;
    out.position_m = position_;
    out.sigma_m = sigma_;
    out.exposure_ns = exposure_;
    out.integrity = integrity_;
    out.bias_m = bias_;
    if ((integrity_ & 0x00FFU) != 0U) out.valid = false;  // a pipeline fault
  }
  void reset() noexcept override { ++resets_; }

  FakeClock& clock_;
  int calls_ = 0;
  int resets_ = 0;
  int stale_seen_ = 0;
  int bad_input_ = 0;
  bool fresh_ = false;
  std::int64_t exposure_ = 0;
  std::int64_t detect_cost_ns_ = 3'000'000;
  std::int64_t pose_cost_ns_ = 200'000;
  int slow_cycle_ = -1;
  int slow_cycle2_ = -1;
  std::int64_t slow_ns_ = 0;
  Eigen::Vector3d position_{0.1, -0.2, 5.0};
  Eigen::Vector3d sigma_{0.01, 0.01, 0.05};
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  std::uint16_t integrity_ = 0;
  bool image_moved_ = false;
};

// Records each kick's virtual time, how many DROGUE_POS the link had sent
// by then, and the healthy value set after it (the first kMaxKicks kicks).
class RecordingHealth final : public hal::Health {
 public:
  static constexpr int kMaxKicks = 512;
  RecordingHealth(const FakeClock& clock, const RecordingLink& link) noexcept
      : clock_(clock), link_(link) {}
  void kick_watchdog() noexcept override {
    if (kicks_ < kMaxKicks) {
      kick_ns_[kicks_] = clock_.now_ns();
      positions_at_kick_[kicks_] = link_.positions_;
    }
    ++kicks_;
  }
  void set_healthy(bool healthy) noexcept override {
    if (kicks_ >= 1 && kicks_ <= kMaxKicks) healthy_after_kick_[kicks_ - 1] = healthy;
    ++healthy_calls_;
  }
  // Longest time between two consecutive recorded kicks, and how many such
  // gaps exceed `timeout_ns` (how often a watchdog of that timeout fires).
  std::int64_t max_gap_ns() const noexcept {
    std::int64_t m = 0;
    for (int i = 1; i < kicks_ && i < kMaxKicks; ++i) {
      if (kick_ns_[i] - kick_ns_[i - 1] > m) m = kick_ns_[i] - kick_ns_[i - 1];
    }
    return m;
  }
  int gaps_over(std::int64_t timeout_ns) const noexcept {
    int n = 0;
    for (int i = 1; i < kicks_ && i < kMaxKicks; ++i) {
      if (kick_ns_[i] - kick_ns_[i - 1] > timeout_ns) ++n;
    }
    return n;
  }

  const FakeClock& clock_;
  const RecordingLink& link_;
  int kicks_ = 0;
  int healthy_calls_ = 0;
  std::int64_t kick_ns_[kMaxKicks] = {};
  int positions_at_kick_[kMaxKicks] = {};
  bool healthy_after_kick_[kMaxKicks] = {};
};

}  // namespace aarvis::executive::test
