#include "aarvis/hal/linux/libcamera_handoff.hpp"

namespace aarvis::hal::lnx {

bool IndexRing::push(int index) noexcept {
  const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
  const std::uint32_t head = head_.load(std::memory_order_acquire);
  if (tail - head >= kCapacity) {
    return false;
  }
  slots_[tail % kCapacity].store(index, std::memory_order_relaxed);
  tail_.store(tail + 1U, std::memory_order_release);
  return true;
}

bool IndexRing::pop(int& index) noexcept {
  const std::uint32_t head = head_.load(std::memory_order_relaxed);
  const std::uint32_t tail = tail_.load(std::memory_order_acquire);
  if (head == tail) {
    return false;
  }
  index = slots_[head % kCapacity].load(std::memory_order_relaxed);
  head_.store(head + 1U, std::memory_order_release);
  return true;
}

std::uint32_t IndexRing::size() const noexcept {
  const std::uint32_t head = head_.load(std::memory_order_acquire);
  const std::uint32_t tail = tail_.load(std::memory_order_acquire);
  return tail - head;
}

void IndexRing::clear() noexcept {
  head_.store(0, std::memory_order_relaxed);
  tail_.store(0, std::memory_order_relaxed);
}

void RequestHandoff::reset(int count) noexcept {
  count_ = count < 1 ? 1 : (count > kMaxLibcameraRequests ? kMaxLibcameraRequests : count);
  completed_.clear();
  released_.clear();
  for (int i = 0; i < kMaxLibcameraRequests; ++i) {
    meta_[i] = CompletedRequest{};
    held_[i] = false;
  }
  counters_ = HandoffCounters{};
  sequence_.reset();
  producer_errors_.store(0, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
}

bool RequestHandoff::complete(int index, const CompletedRequest& meta) noexcept {
  if (index < 0 || index >= count_) {
    producer_errors_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // The index is owned by this thread until it is pushed: plain write, then
  // the ring's release store publishes it.
  meta_[index] = meta;
  if (!completed_.push(index)) {
    producer_errors_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return true;
}

bool RequestHandoff::give_back(int index) noexcept {
  if (!released_.push(index)) {
    ++counters_.ring_full;
    return false;
  }
  return true;
}

int RequestHandoff::take_newest(int& index, CompletedRequest& meta) noexcept {
  index = -1;
  int taken = 0;
  // At most every request is in the ring: bounded by its capacity.
  for (std::uint32_t k = 0; k < IndexRing::kCapacity; ++k) {
    int i = -1;
    if (!completed_.pop(i)) {
      break;
    }
    ++taken;
    ++counters_.completed;
    const CompletedRequest m = meta_[i];
    if (!m.ok) {
      ++counters_.failed;
      static_cast<void>(give_back(i));
      continue;
    }
    counters_.dropped += sequence_.update(m.sequence);
    if (index >= 0) {
      held_[index] = false;
      static_cast<void>(give_back(index));
      ++counters_.stale_skipped;
    }
    index = i;
    meta = m;
    held_[i] = true;
  }
  return taken;
}

bool RequestHandoff::release(int index) noexcept {
  if (index < 0 || index >= count_ || !held_[index]) {
    ++counters_.bad_release;
    return false;
  }
  held_[index] = false;
  return give_back(index);
}

HandoffCounters RequestHandoff::counters() const noexcept {
  HandoffCounters c = counters_;
  c.ring_full += producer_errors_.load(std::memory_order_relaxed);
  return c;
}

int RequestHandoff::held_count() const noexcept {
  int n = 0;
  for (int i = 0; i < kMaxLibcameraRequests; ++i) {
    n += held_[i] ? 1 : 0;
  }
  return n;
}

}  // namespace aarvis::hal::lnx

namespace aarvis::hal::lnx {

void rgb_to_luma(const std::uint8_t* src, std::ptrdiff_t src_stride, bool first_byte_red, int width,
                 int height, std::uint8_t* dst, std::ptrdiff_t dst_stride) noexcept {
  const unsigned wr = first_byte_red ? 77U : 29U;
  const unsigned wb = first_byte_red ? 29U : 77U;
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* s = src + y * src_stride;
    std::uint8_t* d = dst + y * dst_stride;
    for (int x = 0; x < width; ++x) {
      const unsigned v = wr * s[0] + 150U * s[1] + wb * s[2] + 128U;
      d[x] = static_cast<std::uint8_t>(v >> 8U);
      s += 3;
    }
  }
}

}  // namespace aarvis::hal::lnx
