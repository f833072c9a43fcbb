#include "aarvis/hal/linux/camera_logic.hpp"

namespace aarvis::hal::lnx {

Frame make_luma_frame(const std::uint8_t* base, PixelFormat format, int width, int height,
                      std::ptrdiff_t bytes_per_line) noexcept {
  Frame f{};
  f.luma = base;  // YUYV: Y0 is byte 0, Y1 byte 2, ...
  f.width = width;
  f.height = height;
  f.stride_bytes = bytes_per_line;
  f.pixel_step = format == PixelFormat::Yuyv ? 2 : 1;
  f.format = format;
  return f;
}

std::size_t min_image_bytes(PixelFormat format, int height,
                            std::ptrdiff_t bytes_per_line) noexcept {
  static_cast<void>(format);  // both formats are one packed plane
  if (height <= 0 || bytes_per_line <= 0) {
    return 0;
  }
  return static_cast<std::size_t>(height) * static_cast<std::size_t>(bytes_per_line);
}

std::uint32_t SequenceTracker::update(std::uint32_t sequence) noexcept {
  std::uint32_t gap = 0;
  if (has_prev_) {
    const std::uint32_t step = sequence - prev_;  // modulo 2^32
    // A step of 0 or "backwards" (a restart the caller did not report) resyncs.
    if (step != 0U && step < 0x80000000U) {
      gap = step - 1U;
    }
  }
  has_prev_ = true;
  prev_ = sequence;
  dropped_ += gap;
  return gap;
}

}  // namespace aarvis::hal::lnx
