#include "aarvis/imaging/downsample.hpp"

#include "aarvis/imaging/kernels.hpp"

namespace aarvis::imaging {

namespace {
template <typename S, typename D>
bool sizes_ok(ImageView<S> src, ImageView<D> dst) noexcept {
  return !src.empty() && !dst.empty() && dst.width() == src.width() / 2 &&
         dst.height() == src.height() / 2;
}
}  // namespace

bool downsample_by_2(ConstImageU8 src, ImageU8 dst) noexcept {
  if (!sizes_ok(src, dst)) return false;
  for (int y = 0; y < dst.height(); ++y) {
    kernels::downsample2_row_u8(src.row(2 * y), src.row(2 * y + 1), dst.row(y), dst.width());
  }
  return true;
}

bool downsample_by_2(ConstImageF src, ImageF dst) noexcept {
  if (!sizes_ok(src, dst)) return false;
  for (int y = 0; y < dst.height(); ++y) {
    const float* a = src.row(2 * y);
    const float* b = src.row(2 * y + 1);
    float* d = dst.row(y);
    for (int x = 0; x < dst.width(); ++x, a += 2, b += 2) {
      d[x] = 0.25f * ((a[0] + a[1]) + (b[0] + b[1]));
    }
  }
  return true;
}

bool downsample_by_2_smooth(ConstImageF src, ImageF dst) noexcept {
  if (!sizes_ok(src, dst)) return false;
  const int sw = src.width();
  const int sh = src.height();
  const auto clamp = [](int v, int hi) noexcept { return v < 0 ? 0 : (v > hi ? hi : v); };
  for (int y = 0; y < dst.height(); ++y) {
    const float* r0 = src.row(clamp(2 * y - 1, sh - 1));
    const float* r1 = src.row(2 * y);
    const float* r2 = src.row(2 * y + 1);
    const float* r3 = src.row(clamp(2 * y + 2, sh - 1));
    float* d = dst.row(y);
    for (int x = 0; x < dst.width(); ++x) {
      const int x0 = clamp(2 * x - 1, sw - 1);
      const int x1 = 2 * x;
      const int x2 = 2 * x + 1;
      const int x3 = clamp(2 * x + 2, sw - 1);
      const auto h = [&](const float* r) noexcept {
        return (r[x0] + r[x3]) + 3.0f * (r[x1] + r[x2]);
      };
      d[x] = (1.0f / 64.0f) * ((h(r0) + h(r3)) + 3.0f * (h(r1) + h(r2)));
    }
  }
  return true;
}

bool downsample_block(ConstImageU8 src, int log2_factor, ImageF dst) noexcept {
  if (log2_factor < 0 || log2_factor > 7 || src.empty() || dst.empty()) return false;
  if (dst.width() != (src.width() >> log2_factor) || dst.height() != (src.height() >> log2_factor))
    return false;
  // Row by row (kernels.hpp): exact integer block sums, so the result is the
  // same as log2_factor float box steps up to float rounding (IMG-005).
  for (int y = 0; y < dst.height(); ++y) {
    kernels::block_mean_row_u8(src.row(y << log2_factor), src.stride_bytes(), log2_factor,
                               dst.row(y), dst.width());
  }
  return true;
}

bool downsample_max_by_2(ConstImageU8 src, ImageU8 dst) noexcept {
  if (!sizes_ok(src, dst)) return false;
  for (int y = 0; y < dst.height(); ++y) {
    const std::uint8_t* a = src.row(2 * y);
    const std::uint8_t* b = src.row(2 * y + 1);
    std::uint8_t* d = dst.row(y);
    for (int x = 0; x < dst.width(); ++x, a += 2, b += 2) {
      const bool any = (a[0] | a[1] | b[0] | b[1]) != 0;
      d[x] = any ? std::uint8_t{255} : std::uint8_t{0};
    }
  }
  return true;
}

}  // namespace aarvis::imaging
