#pragma once
// Images on the flight path: a non-owning view and fixed-capacity storage.
//
// A view is (pointer, width, height, stride in bytes). It never owns memory,
// so the camera's buffers, a crop of a frame and statically allocated storage
// all look alike to the algorithms. Storage is sized at compile time; its
// view may use any size up to the capacity.
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace aarvis::imaging {

// Largest frame the flight code accepts (pixels). Configuration constant:
// raising it raises the static memory of every full-frame buffer.
inline constexpr int kMaxFrameWidth = 1280;
inline constexpr int kMaxFrameHeight = 1024;

// Axis-aligned integer rectangle (the paper's ROI: x, y, width, height).
struct Rect {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;

  constexpr bool empty() const noexcept { return width <= 0 || height <= 0; }
  constexpr int right() const noexcept { return x + width; }    // exclusive
  constexpr int bottom() const noexcept { return y + height; }  // exclusive
};

// Intersection of two rectangles (empty if they do not overlap).
constexpr Rect intersect(const Rect& a, const Rect& b) noexcept {
  const int x0 = a.x > b.x ? a.x : b.x;
  const int y0 = a.y > b.y ? a.y : b.y;
  const int x1 = a.right() < b.right() ? a.right() : b.right();
  const int y1 = a.bottom() < b.bottom() ? a.bottom() : b.bottom();
  if (x1 <= x0 || y1 <= y0) return Rect{x0, y0, 0, 0};
  return Rect{x0, y0, x1 - x0, y1 - y0};
}

template <typename T>
class ImageView {
 public:
  constexpr ImageView() noexcept = default;
  constexpr ImageView(T* data, int width, int height, std::ptrdiff_t stride_bytes) noexcept
      : data_(data), width_(width), height_(height), stride_(stride_bytes) {}
  // Tightly packed rows.
  constexpr ImageView(T* data, int width, int height) noexcept
      : ImageView(data, width, height, static_cast<std::ptrdiff_t>(width) *
                                           static_cast<std::ptrdiff_t>(sizeof(T))) {}

  constexpr int width() const noexcept { return width_; }
  constexpr int height() const noexcept { return height_; }
  constexpr std::ptrdiff_t stride_bytes() const noexcept { return stride_; }
  constexpr T* data() const noexcept { return data_; }
  constexpr bool empty() const noexcept { return data_ == nullptr || width_ <= 0 || height_ <= 0; }
  constexpr Rect bounds() const noexcept { return Rect{0, 0, width_, height_}; }

  T* row(int y) const noexcept {
    using Byte = std::conditional_t<std::is_const_v<T>, const unsigned char, unsigned char>;
    return reinterpret_cast<T*>(reinterpret_cast<Byte*>(data_) + stride_ * y);
  }
  T& at(int x, int y) const noexcept { return row(y)[x]; }
  bool contains(int x, int y) const noexcept {
    return x >= 0 && y >= 0 && x < width_ && y < height_;
  }

  // Sub-view over r clipped to the image (empty view if r lies outside).
  ImageView sub(const Rect& r) const noexcept {
    const Rect c = intersect(r, bounds());
    if (c.empty()) return ImageView{};
    return ImageView(row(c.y) + c.x, c.width, c.height, stride_);
  }

  // A view of const pixels over the same memory.
  constexpr operator ImageView<const T>() const noexcept {  // NOLINT(google-explicit-constructor)
    return ImageView<const T>(data_, width_, height_, stride_);
  }

 private:
  T* data_ = nullptr;
  int width_ = 0;
  int height_ = 0;
  std::ptrdiff_t stride_ = 0;
};

using ImageU8 = ImageView<std::uint8_t>;
using ConstImageU8 = ImageView<const std::uint8_t>;
using ImageF = ImageView<float>;
using ConstImageF = ImageView<const float>;

// Fixed-capacity image storage: MaxW x MaxH pixels reserved at compile time,
// used at any size up to that. Lives in static memory or inside an object
// created at init; never on the heap by itself.
template <typename T, int MaxW, int MaxH>
class FixedImage {
  static_assert(MaxW > 0 && MaxH > 0, "capacity must be positive");

 public:
  static constexpr int kMaxWidth = MaxW;
  static constexpr int kMaxHeight = MaxH;

  // Sets the size in use; returns false (and keeps the old size) if it does
  // not fit the capacity.
  bool resize(int width, int height) noexcept {
    if (width < 0 || height < 0 || width > MaxW || height > MaxH) return false;
    width_ = width;
    height_ = height;
    return true;
  }
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }

  ImageView<T> view() noexcept { return ImageView<T>(pixels_, width_, height_, kStride); }
  ImageView<const T> view() const noexcept {
    return ImageView<const T>(pixels_, width_, height_, kStride);
  }

  void fill(T value) noexcept {
    for (int y = 0; y < height_; ++y) {
      T* r = view().row(y);
      for (int x = 0; x < width_; ++x) r[x] = value;
    }
  }

 private:
  static constexpr std::ptrdiff_t kStride = static_cast<std::ptrdiff_t>(MaxW) *
                                            static_cast<std::ptrdiff_t>(sizeof(T));
  T pixels_[static_cast<std::size_t>(MaxW) * static_cast<std::size_t>(MaxH)] = {};
  int width_ = 0;
  int height_ = 0;
};

}  // namespace aarvis::imaging
