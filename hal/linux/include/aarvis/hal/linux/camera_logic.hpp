#pragma once
// Pure parts of the V4L2 driver, unit-tested without a video device: the
// luma view of a GREY or YUYV buffer, sequence-gap (dropped frame) counting.
#include <cstddef>
#include <cstdint>

#include "aarvis/hal/camera.hpp"

namespace aarvis::hal::lnx {

// Frame view of a mapped buffer. Grey8: luma = base, pixel_step 1.
// Yuyv (Y0 U Y1 V ...): luma = base, pixel_step 2, so luma[y*stride + x*2] = Y.
Frame make_luma_frame(const std::uint8_t* base, PixelFormat format, int width, int height,
                      std::ptrdiff_t bytes_per_line) noexcept;

// Minimum buffer size in bytes of such a frame (height rows of the line).
std::size_t min_image_bytes(PixelFormat format, int height, std::ptrdiff_t bytes_per_line) noexcept;

inline std::uint8_t luma_at(const Frame& f, int x, int y) noexcept {
  return f.luma[y * f.stride_bytes + static_cast<std::ptrdiff_t>(x) * f.pixel_step];
}

// Frames the driver lost between two dequeued sequence numbers (uint32 wrap
// is handled). The first frame after (re)start has no predecessor: 0.
class SequenceTracker {
 public:
  // Returns the gap before `sequence` and remembers it.
  std::uint32_t update(std::uint32_t sequence) noexcept;
  void reset() noexcept { has_prev_ = false; }
  std::uint32_t total_dropped() const noexcept { return dropped_; }

 private:
  bool has_prev_ = false;
  std::uint32_t prev_ = 0;
  std::uint32_t dropped_ = 0;
};

}  // namespace aarvis::hal::lnx
