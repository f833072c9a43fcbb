#pragma once
// Image pyramids with fixed-capacity storage, built over a region of interest.
//
// A tracking frame must not pay for the whole image: PyramidF builds levels
// only over a rectangle of the frame. Level j is the 2^(base+j) block mean of
// the frame over that rectangle (downsample.hpp: the 2x2 box filter composes
// exactly into block means), so a large drogue can start at a coarser base
// level without any full-resolution intermediate buffer. The region's origin
// is aligned to 2^(base+levels-1) frame pixels so that every level's origin
// is a whole pixel of that level; in pixel-corner coordinates a frame point u
// is at (u - origin) / 2^(base+j) in level j.
//
// MaskPyramidU8 keeps a whole-frame 8-bit exclusion mask (the probe mask P)
// and its max-filtered levels.
#include <cstddef>
#include <cstdint>

#include "aarvis/imaging/downsample.hpp"
#include "aarvis/imaging/image.hpp"

namespace aarvis::imaging {

namespace detail {
constexpr std::size_t pyramid_capacity(int max_w, int max_h, int max_levels) noexcept {
  std::size_t n = 0;
  for (int k = 0; k < max_levels; ++k)
    n += static_cast<std::size_t>(max_w >> k) * static_cast<std::size_t>(max_h >> k);
  return n;
}
}  // namespace detail

template <typename T, int MaxW, int MaxH, int MaxLevels>
class PyramidStorage {
  static_assert(MaxLevels >= 1 && MaxLevels <= 8, "1..8 levels");
  static_assert((MaxW >> (MaxLevels - 1)) > 0 && (MaxH >> (MaxLevels - 1)) > 0,
                "capacity too small for the number of levels");

 public:
  static constexpr int kMaxWidth = MaxW;
  static constexpr int kMaxHeight = MaxH;
  static constexpr int kMaxLevels = MaxLevels;

  int levels() const noexcept { return levels_; }
  ImageView<const T> level(int j) const noexcept {
    if (j < 0 || j >= levels_) return ImageView<const T>{};
    return ImageView<const T>(&data_[offset(j)], w_[j], h_[j], stride(j));
  }
  ImageView<T> mutable_level(int j) noexcept {
    if (j < 0 || j >= levels_) return ImageView<T>{};
    return ImageView<T>(&data_[offset(j)], w_[j], h_[j], stride(j));
  }

 protected:
  // Sets the sizes: level 0 is (w, h), level k is (w >> k, h >> k) (the floor
  // sizes of repeated downsampling). False if it exceeds the capacity.
  bool set_sizes(int w, int h, int levels) noexcept {
    levels_ = 0;
    if (levels < 1 || levels > MaxLevels || w < 1 || h < 1 || w > MaxW || h > MaxH) return false;
    if ((w >> (levels - 1)) < 1 || (h >> (levels - 1)) < 1) return false;
    for (int k = 0; k < levels; ++k) {
      w_[k] = w >> k;
      h_[k] = h >> k;
    }
    levels_ = levels;
    return true;
  }
  static constexpr std::ptrdiff_t stride(int k) noexcept {
    return static_cast<std::ptrdiff_t>(MaxW >> k) * static_cast<std::ptrdiff_t>(sizeof(T));
  }
  static constexpr std::size_t offset(int k) noexcept {
    return detail::pyramid_capacity(MaxW, MaxH, k);
  }

 private:
  T data_[detail::pyramid_capacity(MaxW, MaxH, MaxLevels)] = {};
  int w_[static_cast<std::size_t>(MaxLevels)] = {};
  int h_[static_cast<std::size_t>(MaxLevels)] = {};
  int levels_ = 0;
};

// Float pyramid of a region of an 8-bit frame.
template <int MaxW, int MaxH, int MaxLevels>
class PyramidF : public PyramidStorage<float, MaxW, MaxH, MaxLevels> {
  using Base = PyramidStorage<float, MaxW, MaxH, MaxLevels>;

 public:
  // Builds `levels` levels over `roi` (frame pixels). Level j is the
  // 2^(base_log2 + j) block mean of the frame. The region is clipped to the
  // frame, its origin moved down to a multiple of A = 2^(base_log2+levels-1),
  // its far edge kept (so the region covers roi where the frame does), and if
  // it exceeds the capacity it is shrunk around the roi centre. Returns false
  // (levels() == 0) on an empty frame, a region outside the frame, a bad
  // level count or a region too small for the levels.
  // smooth: levels above 0 by downsample_by_2_smooth instead of the box (level
  // 0 is the block mean either way).
  bool build(ConstImageU8 frame, Rect roi, int base_log2, int levels,
             bool smooth = false) noexcept {
    region_ = Rect{};
    if (frame.empty() || base_log2 < 0 || levels < 1 || levels > MaxLevels ||
        base_log2 + levels - 1 > 7) {
      this->set_sizes(0, 0, 0);
      return false;
    }
    const int a = 1 << (base_log2 + levels - 1);
    const Rect c = intersect(roi, frame.bounds());
    if (c.empty()) {
      this->set_sizes(0, 0, 0);
      return false;
    }
    int x0 = (c.x / a) * a;
    int y0 = (c.y / a) * a;
    int x1 = c.right();
    int y1 = c.bottom();
    const long cap_w = static_cast<long>(MaxW) << base_log2;
    const long cap_h = static_cast<long>(MaxH) << base_log2;
    if (x1 - x0 > cap_w) {
      const int cx = c.x + c.width / 2;
      x0 = ((cx - static_cast<int>(cap_w / 2)) / a) * a;
      if (x0 < 0) x0 = 0;
      x1 = x0 + static_cast<int>(cap_w);
      if (x1 > frame.width()) x1 = frame.width();
    }
    if (y1 - y0 > cap_h) {
      const int cy = c.y + c.height / 2;
      y0 = ((cy - static_cast<int>(cap_h / 2)) / a) * a;
      if (y0 < 0) y0 = 0;
      y1 = y0 + static_cast<int>(cap_h);
      if (y1 > frame.height()) y1 = frame.height();
    }
    const int w = (x1 - x0) >> base_log2;
    const int h = (y1 - y0) >> base_log2;
    if (!this->set_sizes(w, h, levels)) return false;
    const Rect used{x0, y0, w << base_log2, h << base_log2};
    if (!downsample_block(frame.sub(used), base_log2, this->mutable_level(0))) {
      this->set_sizes(0, 0, 0);
      return false;
    }
    for (int k = 1; k < levels; ++k) {
      const bool ok = smooth ? downsample_by_2_smooth(this->level(k - 1), this->mutable_level(k))
                             : downsample_by_2(this->level(k - 1), this->mutable_level(k));
      if (!ok) {
        this->set_sizes(0, 0, 0);
        return false;
      }
    }
    region_ = used;
    base_log2_ = base_log2;
    return true;
  }

  // The frame rectangle covered by level 0 (frame pixels).
  Rect region() const noexcept { return region_; }
  int base_log2() const noexcept { return base_log2_; }
  // Origin of level j in pixels of frame pyramid level (base_log2 + j).
  int origin_x(int j) const noexcept { return region_.x >> (base_log2_ + j); }
  int origin_y(int j) const noexcept { return region_.y >> (base_log2_ + j); }

 private:
  Rect region_{};
  int base_log2_ = 0;
};

// Whole-frame 8-bit exclusion mask and its max-filtered levels.
template <int MaxW, int MaxH, int MaxLevels>
class MaskPyramidU8 : public PyramidStorage<std::uint8_t, MaxW, MaxH, MaxLevels> {
 public:
  // Copies mask into level 0 (nonzero becomes 255) and builds `levels` levels
  // with downsample_max_by_2. False on an empty mask, one beyond capacity or a
  // bad level count.
  bool build(ConstImageU8 mask, int levels) noexcept {
    if (mask.empty() || !this->set_sizes(mask.width(), mask.height(), levels)) return false;
    ImageU8 l0 = this->mutable_level(0);
    for (int y = 0; y < l0.height(); ++y) {
      const std::uint8_t* s = mask.row(y);
      std::uint8_t* d = l0.row(y);
      for (int x = 0; x < l0.width(); ++x) d[x] = s[x] != 0 ? std::uint8_t{255} : std::uint8_t{0};
    }
    for (int k = 1; k < levels; ++k) {
      if (!downsample_max_by_2(this->level(k - 1), this->mutable_level(k))) return false;
    }
    return true;
  }
};

}  // namespace aarvis::imaging
