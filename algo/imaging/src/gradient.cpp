#include "aarvis/imaging/gradient.hpp"

namespace aarvis::imaging {

bool gradient_central(ConstImageF src, ImageF gx, ImageF gy) noexcept {
  if (src.empty() || gx.width() != src.width() || gx.height() != src.height() ||
      gy.width() != src.width() || gy.height() != src.height() || gx.empty() || gy.empty())
    return false;
  const int w = src.width();
  const int h = src.height();
  for (int y = 0; y < h; ++y) {
    const float* s = src.row(y);
    float* dx = gx.row(y);
    if (w == 1) {
      dx[0] = 0.0f;
    } else {
      dx[0] = s[1] - s[0];
      for (int x = 1; x < w - 1; ++x) dx[x] = 0.5f * (s[x + 1] - s[x - 1]);
      dx[w - 1] = s[w - 1] - s[w - 2];
    }
    float* dy = gy.row(y);
    if (h == 1) {
      for (int x = 0; x < w; ++x) dy[x] = 0.0f;
    } else if (y == 0) {
      const float* n = src.row(1);
      for (int x = 0; x < w; ++x) dy[x] = n[x] - s[x];
    } else if (y == h - 1) {
      const float* p = src.row(h - 2);
      for (int x = 0; x < w; ++x) dy[x] = s[x] - p[x];
    } else {
      const float* p = src.row(y - 1);
      const float* n = src.row(y + 1);
      for (int x = 0; x < w; ++x) dy[x] = 0.5f * (n[x] - p[x]);
    }
  }
  return true;
}

}  // namespace aarvis::imaging
