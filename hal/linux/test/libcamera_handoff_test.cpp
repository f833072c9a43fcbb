// Unit tests of the libcamera backend's request handoff (pure, no libcamera):
// newest wins, no stale frame is ever handed out twice or late, counters,
// ownership of every request kept across a concurrent producer and consumer,
// no allocation in the loop-side calls.
#include <atomic>
#include <cstdint>
#include <thread>

#include "CppUTest/TestHarness.h"
#include "aarvis/hal/linux/libcamera_handoff.hpp"
#include "alloc_guard.hpp"

using namespace aarvis::hal::lnx;

namespace {
CompletedRequest ok_request(std::uint32_t seq) {
  CompletedRequest m;
  m.sequence = seq;
  m.timestamp_ns = static_cast<std::int64_t>(seq) * 37'000'000;
  m.bytes_used = 100;
  m.ok = true;
  return m;
}
}  // namespace

TEST_GROUP(IndexRing){};

TEST(IndexRing, FifoAndBoundedCapacity) {
  IndexRing r;
  int v = -1;
  CHECK_FALSE(r.pop(v));
  for (int i = 0; i < static_cast<int>(IndexRing::kCapacity); ++i) {
    CHECK(r.push(i % kMaxLibcameraRequests));
  }
  CHECK_FALSE(r.push(3));
  UNSIGNED_LONGS_EQUAL(IndexRing::kCapacity, r.size());
  for (int i = 0; i < static_cast<int>(IndexRing::kCapacity); ++i) {
    CHECK(r.pop(v));
    LONGS_EQUAL(i % kMaxLibcameraRequests, v);
  }
  CHECK_FALSE(r.pop(v));
  // Wrap-around of the free-running counters.
  for (int i = 0; i < 100; ++i) {
    CHECK(r.push(i % 5));
    CHECK(r.pop(v));
    LONGS_EQUAL(i % 5, v);
  }
}

TEST_GROUP(RequestHandoff) {
  RequestHandoff h;
  void setup() override { h.reset(4); }
};

TEST(RequestHandoff, NewestWinsAndOlderGoBackToLibcamera) {
  CHECK(h.complete(0, ok_request(10)));
  CHECK(h.complete(1, ok_request(11)));
  CHECK(h.complete(2, ok_request(12)));
  int index = -1;
  CompletedRequest meta;
  LONGS_EQUAL(3, h.take_newest(index, meta));
  LONGS_EQUAL(2, index);
  UNSIGNED_LONGS_EQUAL(12, meta.sequence);
  LONGS_EQUAL(1, h.held_count());
  const HandoffCounters c = h.counters();
  UNSIGNED_LONGS_EQUAL(3, c.completed);
  UNSIGNED_LONGS_EQUAL(2, c.stale_skipped);
  UNSIGNED_LONGS_EQUAL(0, c.dropped);
  // The two older requests wait for the requeue thread, oldest first.
  int q = -1;
  CHECK(h.next_to_requeue(q));
  LONGS_EQUAL(0, q);
  CHECK(h.next_to_requeue(q));
  LONGS_EQUAL(1, q);
  CHECK_FALSE(h.next_to_requeue(q));
  // The used one goes back on release.
  CHECK(h.release(2));
  CHECK(h.next_to_requeue(q));
  LONGS_EQUAL(2, q);
  LONGS_EQUAL(0, h.held_count());
}

TEST(RequestHandoff, NoStaleFrameInALaterCycle) {
  CHECK(h.complete(0, ok_request(1)));
  int index = -1;
  CompletedRequest meta;
  LONGS_EQUAL(1, h.take_newest(index, meta));
  LONGS_EQUAL(0, index);
  CHECK(h.release(0));
  // Nothing new: nothing is handed out, not even the last frame again.
  LONGS_EQUAL(0, h.take_newest(index, meta));
  LONGS_EQUAL(-1, index);
  // A frame that completes later is the next one, never an older one.
  CHECK(h.complete(3, ok_request(2)));
  LONGS_EQUAL(1, h.take_newest(index, meta));
  LONGS_EQUAL(3, index);
  UNSIGNED_LONGS_EQUAL(2, meta.sequence);
}

TEST(RequestHandoff, SequenceGapsAreDrops) {
  int index = -1;
  CompletedRequest meta;
  CHECK(h.complete(0, ok_request(100)));
  CHECK(h.complete(1, ok_request(103)));  // 101, 102 lost by the driver
  LONGS_EQUAL(2, h.take_newest(index, meta));
  CHECK(h.release(index));
  CHECK(h.complete(2, ok_request(104)));
  CHECK(h.complete(3, ok_request(107)));  // 105, 106
  LONGS_EQUAL(2, h.take_newest(index, meta));
  const HandoffCounters c = h.counters();
  UNSIGNED_LONGS_EQUAL(4, c.dropped);
  // Stale skipping is not dropping: one stale per take.
  UNSIGNED_LONGS_EQUAL(2, c.stale_skipped);
}

TEST(RequestHandoff, FailedRequestsAreNeverHandedOut) {
  CompletedRequest bad = ok_request(5);
  bad.ok = false;
  CHECK(h.complete(1, bad));
  int index = -1;
  CompletedRequest meta;
  LONGS_EQUAL(1, h.take_newest(index, meta));
  LONGS_EQUAL(-1, index);
  UNSIGNED_LONGS_EQUAL(1, h.counters().failed);
  int q = -1;
  CHECK(h.next_to_requeue(q));
  LONGS_EQUAL(1, q);
  // A failed request after a good one does not displace it.
  CHECK(h.complete(0, ok_request(6)));
  CHECK(h.complete(2, bad));
  LONGS_EQUAL(2, h.take_newest(index, meta));
  LONGS_EQUAL(0, index);
  UNSIGNED_LONGS_EQUAL(0, h.counters().stale_skipped);
}

TEST(RequestHandoff, BadReleasesAndIndicesAreRefusedAndCounted) {
  CHECK_FALSE(h.release(1));  // not held
  CHECK_FALSE(h.release(-1));
  CHECK_FALSE(h.release(kMaxLibcameraRequests));
  CHECK(h.complete(0, ok_request(1)));
  int index = -1;
  CompletedRequest meta;
  LONGS_EQUAL(1, h.take_newest(index, meta));
  CHECK(h.release(0));
  CHECK_FALSE(h.release(0));  // twice
  UNSIGNED_LONGS_EQUAL(4, h.counters().bad_release);
  CHECK_FALSE(h.complete(4, ok_request(2)));  // beyond reset(4)
  CHECK_FALSE(h.complete(-1, ok_request(2)));
  UNSIGNED_LONGS_EQUAL(2, h.counters().ring_full);
}

TEST(RequestHandoff, LoopSideCallsDoNotAllocate) {
  int index = -1;
  CompletedRequest meta;
  aarvis::test::AllocGuard g;
  std::uint32_t seq = 0;
  for (int cycle = 0; cycle < 200; ++cycle) {
    CHECK(h.complete(cycle % 4, ok_request(seq++)));
    if (h.take_newest(index, meta) > 0 && index >= 0) {
      CHECK(h.release(index));
    }
    int q = -1;
    while (h.next_to_requeue(q)) {
    }
  }
  LONGS_EQUAL(0, g.allocations());
  UNSIGNED_LONGS_EQUAL(200, h.counters().completed);
}

// A producer thread plays libcamera and the requeue thread (completes every
// request it gets back, with increasing sequence numbers); the test thread
// plays the loop. Every request stays in exactly one place, the loop sees
// strictly increasing sequences, and the counters add up.
TEST(RequestHandoff, ConcurrentProducerKeepsOwnershipAndOrder) {
  constexpr int kRequests = 4;
  constexpr std::uint32_t kFrames = 5000;
  h.reset(kRequests);
  std::atomic<bool> done{false};
  std::atomic<bool> abort{false};
  std::atomic<std::uint32_t> produced{0};
  std::atomic<int> left_in_camera{0};
  std::thread producer([&] {
    // All requests start queued in "libcamera".
    int in_camera[kRequests] = {0, 1, 2, 3};
    int n_in_camera = kRequests;
    std::uint32_t seq = 0;
    while (seq < kFrames && !abort.load(std::memory_order_relaxed)) {
      int q = -1;
      while (h.next_to_requeue(q)) {
        in_camera[n_in_camera++] = q;
      }
      if (n_in_camera == 0) {
        std::this_thread::yield();
        continue;
      }
      const int i = in_camera[0];
      for (int k = 1; k < n_in_camera; ++k) {
        in_camera[k - 1] = in_camera[k];
      }
      --n_in_camera;
      // Every 7th frame is lost by the "driver" (sequence gap).
      seq += (seq % 7 == 6) ? 2U : 1U;
      if (!h.complete(i, ok_request(seq))) {
        break;
      }
      produced.fetch_add(1, std::memory_order_relaxed);
    }
    left_in_camera.store(n_in_camera, std::memory_order_relaxed);
    done.store(true, std::memory_order_release);
  });
  std::uint32_t last_seq = 0;
  std::uint32_t handed = 0;
  bool order_ok = true;
  bool one_held = true;
  bool finished = false;
  // Bounded: a producer that stalls (it never should) ends the test, failed.
  for (long spin = 0; spin < 20'000'000L && !finished; ++spin) {
    int index = -1;
    CompletedRequest meta;
    finished = done.load(std::memory_order_acquire);
    h.take_newest(index, meta);
    if (index >= 0) {
      order_ok = order_ok && (handed == 0 || meta.sequence > last_seq);
      one_held = one_held && h.held_count() == 1;
      last_seq = meta.sequence;
      ++handed;
      h.release(index);
      finished = false;  // take again: the producer's last frames may follow
    } else {
      std::this_thread::yield();  // under qemu-user, let the producer run
    }
  }
  abort.store(true, std::memory_order_relaxed);
  producer.join();
  CHECK(finished);
  CHECK(order_ok);
  CHECK(one_held);
  const HandoffCounters c = h.counters();
  UNSIGNED_LONGS_EQUAL(produced.load(), c.completed);
  UNSIGNED_LONGS_EQUAL(c.completed, handed + c.stale_skipped + c.failed);
  UNSIGNED_LONGS_EQUAL(0, c.ring_full);
  UNSIGNED_LONGS_EQUAL(0, c.bad_release);
  CHECK(handed > 0);
  // Drops are the sequence gaps: seq grew to last_seq over `completed` frames.
  UNSIGNED_LONGS_EQUAL(last_seq - c.completed, c.dropped);
  // Every request is back in the requeue ring or still in "libcamera" (none
  // lost, none duplicated).
  bool seen[kRequests] = {false, false, false, false};
  int q = -1;
  int back = 0;
  while (h.next_to_requeue(q)) {
    CHECK(q >= 0 && q < kRequests);
    CHECK_FALSE(seen[q]);
    seen[q] = true;
    ++back;
  }
  LONGS_EQUAL(kRequests, back + left_in_camera.load());
}
