#include "aarvis/imaging/sampling.hpp"

namespace aarvis::imaging {

namespace {
template <typename T>
bool bilinear(ImageView<const T> img, float x, float y, float* value) noexcept {
  *value = 0.0f;
  if (img.empty()) return false;
  const float xmax = static_cast<float>(img.width() - 1);
  const float ymax = static_cast<float>(img.height() - 1);
  // Written so that NaN fails the test.
  if (!(x >= 0.0f && x <= xmax && y >= 0.0f && y <= ymax)) return false;
  int x0 = static_cast<int>(x);
  int y0 = static_cast<int>(y);
  if (x0 > img.width() - 2) x0 = img.width() - 2;
  if (y0 > img.height() - 2) y0 = img.height() - 2;
  if (x0 < 0) x0 = 0;  // width 1
  if (y0 < 0) y0 = 0;
  const float ax = x - static_cast<float>(x0);
  const float ay = y - static_cast<float>(y0);
  const int x1 = img.width() > 1 ? x0 + 1 : x0;
  const T* r0 = img.row(y0);
  const T* r1 = img.height() > 1 ? img.row(y0 + 1) : r0;
  const float top =
      static_cast<float>(r0[x0]) + ax * (static_cast<float>(r0[x1]) - static_cast<float>(r0[x0]));
  const float bot =
      static_cast<float>(r1[x0]) + ax * (static_cast<float>(r1[x1]) - static_cast<float>(r1[x0]));
  *value = top + ay * (bot - top);
  return true;
}
}  // namespace

bool sample_bilinear(ConstImageF img, float x, float y, float* value) noexcept {
  return bilinear(img, x, y, value);
}

bool sample_bilinear(ConstImageU8 img, float x, float y, float* value) noexcept {
  return bilinear(img, x, y, value);
}

bool sample_nearest(ConstImageU8 img, float x, float y, std::uint8_t* value) noexcept {
  *value = 0;
  if (img.empty()) return false;
  const float xs = x + 0.5f;
  const float ys = y + 0.5f;
  if (!(xs >= 0.0f && ys >= 0.0f && xs < static_cast<float>(img.width()) &&
        ys < static_cast<float>(img.height())))
    return false;
  *value = img.at(static_cast<int>(xs), static_cast<int>(ys));
  return true;
}

}  // namespace aarvis::imaging
