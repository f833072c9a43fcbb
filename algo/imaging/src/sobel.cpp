#include "aarvis/imaging/sobel.hpp"

#include <cstdint>

namespace aarvis::imaging {

bool sobel_magnitude(ConstImageU8 src, ImageU8 dst) noexcept {
  if (src.empty() || dst.width() != src.width() || dst.height() != src.height() ||
      src.width() > kMaxFrameWidth) {
    return false;
  }
  const int w = src.width();
  const int h = src.height();
  // Vertical smoothing (1 2 1) and vertical difference (-1 0 1) of the three
  // source rows, with one replicated column on each side.
  std::int16_t smooth[kMaxFrameWidth + 2];
  std::int16_t diff[kMaxFrameWidth + 2];
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* a = src.row(y > 0 ? y - 1 : 0);
    const std::uint8_t* b = src.row(y);
    const std::uint8_t* c = src.row(y + 1 < h ? y + 1 : h - 1);
    for (int x = 0; x < w; ++x) {
      smooth[x + 1] = static_cast<std::int16_t>(a[x] + 2 * b[x] + c[x]);
      diff[x + 1] = static_cast<std::int16_t>(c[x] - a[x]);
    }
    smooth[0] = smooth[1];
    diff[0] = diff[1];
    smooth[w + 1] = smooth[w];
    diff[w + 1] = diff[w];
    std::uint8_t* out = dst.row(y);
    for (int x = 0; x < w; ++x) {
      int gx = smooth[x + 2] - smooth[x];
      int gy = diff[x] + 2 * diff[x + 1] + diff[x + 2];
      gx = gx < 0 ? -gx : gx;
      gy = gy < 0 ? -gy : gy;
      const int m = (gx + gy + 2) >> 2;
      out[x] = static_cast<std::uint8_t>(m > 255 ? 255 : m);
    }
  }
  return true;
}

}  // namespace aarvis::imaging
