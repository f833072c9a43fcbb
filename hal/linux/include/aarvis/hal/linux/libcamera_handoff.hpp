#pragma once
// The request handoff of the libcamera backend, between three threads:
//  - libcamera's camera-manager thread completes requests (producer of
//    `completed`);
//  - the 60 Hz flight loop takes the newest completed request and gives the
//    others, and later the one it used, back (consumer of `completed`,
//    producer of `released`);
//  - the backend's requeue thread gives released requests back to libcamera
//    (consumer of `released`).
// Both queues are single-producer/single-consumer rings of request indices
// (lock-free: one atomic head and tail each, acquire/release ordering).
// Every request index is in exactly one place at a time (queued in
// libcamera, in `completed`, held by the loop, in `released`), so a ring that
// holds kMaxLibcameraRequests indices can never overflow. The per-request
// metadata is written by the producer before it publishes the index and read
// by the consumer after it has taken it, so it needs no lock either.
// No heap, no blocking, every loop bounded by the ring capacity. Wake-ups
// (eventfd) are the camera's business, not this class's: it is pure and
// unit-tested on any machine (hal_linux_tests).
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "aarvis/hal/linux/camera_logic.hpp"

namespace aarvis::hal::lnx {

constexpr int kMaxLibcameraRequests = 8;

// Single-producer single-consumer ring of request indices.
class IndexRing {
 public:
  static constexpr std::uint32_t kCapacity = 16;  // > kMaxLibcameraRequests, power of 2
  // Producer side. False if full (cannot happen for indices < kMax that are
  // each in one place only).
  bool push(int index) noexcept;
  // Consumer side. False if empty.
  bool pop(int& index) noexcept;
  // Either side; a snapshot.
  std::uint32_t size() const noexcept;
  // Not concurrent with push/pop (start/stop).
  void clear() noexcept;

 private:
  std::atomic<std::uint32_t> head_{0};  // next to pop (consumer writes)
  std::atomic<std::uint32_t> tail_{0};  // next to push (producer writes)
  std::atomic<std::int32_t> slots_[kCapacity]{};
};

// What the completing thread records for one request.
struct CompletedRequest {
  std::uint32_t sequence = 0;     // frame sequence (driver; gaps = drops)
  std::int64_t timestamp_ns = 0;  // CLOCK_MONOTONIC
  std::uint32_t bytes_used = 0;
  bool ok = false;  // request and buffer completed successfully
};

struct HandoffCounters {
  std::uint32_t completed = 0;      // requests taken from `completed`
  std::uint32_t failed = 0;         // of them: cancelled or in error
  std::uint32_t stale_skipped = 0;  // older successful requests given back unused
  std::uint32_t dropped = 0;        // frame sequence gaps
  std::uint32_t bad_release = 0;    // release of an index the loop does not hold
  std::uint32_t ring_full = 0;      // a push that found its ring full (a bug if > 0)
};

class RequestHandoff {
 public:
  // Not concurrent: before the camera starts. count in 1..kMax.
  void reset(int count) noexcept;
  int count() const noexcept { return count_; }

  // --- completing thread (libcamera) ---
  // Records the request's outcome and publishes it. False (and counted) if
  // the index is out of range or the ring is full.
  bool complete(int index, const CompletedRequest& meta) noexcept;

  // --- flight loop ---
  // Takes every completed request. The newest successful one (the last to
  // complete) is returned in `index`/`meta` and is now held by the loop; the
  // older ones and failed ones go to `released` (stale_skipped / failed).
  // Returns the number taken (0: nothing new; index = -1).
  int take_newest(int& index, CompletedRequest& meta) noexcept;
  // Gives a held request back (to `released`). False if it was not held.
  bool release(int index) noexcept;
  HandoffCounters counters() const noexcept;
  int held_count() const noexcept;

  // --- requeue thread ---
  // Next request to give back to libcamera. False if none.
  bool next_to_requeue(int& index) noexcept { return released_.pop(index); }
  // Requests waiting to be queued again (a snapshot, any thread).
  std::uint32_t pending_requeue() const noexcept { return released_.size(); }

 private:
  bool give_back(int index) noexcept;

  int count_ = 0;
  CompletedRequest meta_[kMaxLibcameraRequests]{};
  IndexRing completed_;
  IndexRing released_;
  // Loop-thread state only.
  bool held_[kMaxLibcameraRequests]{};
  HandoffCounters counters_{};
  SequenceTracker sequence_;
  std::atomic<std::uint32_t> producer_errors_{0};
};

// Packed 24-bit RGB to 8-bit luma, BT.601: Y = (77 R + 150 G + 29 B + 128) >> 8.
// libcamera's RGB888 (DRM fourcc RG24) is B,G,R in memory: first_byte_red =
// false; BGR888 (BG24) is R,G,B: true. Pure; unit-tested.
void rgb_to_luma(const std::uint8_t* src, std::ptrdiff_t src_stride, bool first_byte_red, int width,
                 int height, std::uint8_t* dst, std::ptrdiff_t dst_stride) noexcept;

}  // namespace aarvis::hal::lnx
