#include "aarvis/imaging/image_ops.hpp"

namespace aarvis::imaging {

int copy_pixels(ConstImageU8 src, ImageU8 dst) noexcept {
  const int w = src.width() < dst.width() ? src.width() : dst.width();
  const int h = src.height() < dst.height() ? src.height() : dst.height();
  if (src.empty() || dst.empty() || w <= 0 || h <= 0) return 0;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* s = src.row(y);
    std::uint8_t* d = dst.row(y);
    for (int x = 0; x < w; ++x) d[x] = s[x];
  }
  return w * h;
}

}  // namespace aarvis::imaging
