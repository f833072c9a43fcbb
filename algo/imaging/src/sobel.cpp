#include "aarvis/imaging/sobel.hpp"

#include <cstdint>

#include "aarvis/imaging/kernels.hpp"

namespace aarvis::imaging {

bool sobel_magnitude(ConstImageU8 src, ImageU8 dst) noexcept {
  if (src.empty() || dst.width() != src.width() || dst.height() != src.height() ||
      src.width() > kMaxFrameWidth) {
    return false;
  }
  const int w = src.width();
  const int h = src.height();
  // Row scratch of the kernel (kernels.hpp): the vertical halves with one
  // replicated column on each side.
  std::int16_t smooth[kMaxFrameWidth + 2];
  std::int16_t diff[kMaxFrameWidth + 2];
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* a = src.row(y > 0 ? y - 1 : 0);
    const std::uint8_t* c = src.row(y + 1 < h ? y + 1 : h - 1);
    kernels::sobel_row(a, src.row(y), c, dst.row(y), w, smooth, diff);
  }
  return true;
}

}  // namespace aarvis::imaging
