#pragma once
// Shared by the detector and tracker fuzz targets: the first bytes of the
// input pick the frame size and a region; the rest are pixels (repeated to
// fill the frame, so short inputs still give a full frame).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace aarvis::fuzz {

inline constexpr int kMaxW = 192;
inline constexpr int kMaxH = 160;
inline constexpr std::size_t kHeader = 12;

struct ImageInput {
  int width = 0;
  int height = 0;
  float roi[4] = {};  // x, y, w, h (may be partly or wholly outside the frame)
  std::uint8_t knobs[4] = {};
  std::uint8_t pixels[kMaxW * kMaxH] = {};
};

// Fills `in`; false if the input is too short to be useful.
inline bool take_image(const std::uint8_t* data, std::size_t size, ImageInput& in) {
  if (size < kHeader + 1) return false;
  // Sizes 0..kMax: 0 and odd sizes are legal inputs (must be refused cleanly).
  in.width = data[0] % (kMaxW + 1);
  in.height = data[1] % (kMaxH + 1);
  for (int i = 0; i < 4; ++i) {
    const auto raw = static_cast<std::int16_t>(static_cast<std::uint16_t>(data[2 + 2 * i]) |
                                               (static_cast<std::uint16_t>(data[3 + 2 * i]) << 8U));
    in.roi[i] = static_cast<float>(raw) / 64.0F;  // +-512 px in 1/64 px steps
  }
  std::memcpy(in.knobs, data + 10, 2);
  in.knobs[2] = data[kHeader - 1];
  const std::uint8_t* px = data + kHeader;
  const std::size_t n = size - kHeader;
  const std::size_t total =
      static_cast<std::size_t>(in.width) * static_cast<std::size_t>(in.height);
  for (std::size_t i = 0; i < total; ++i) in.pixels[i] = px[i % n];
  return true;
}

inline bool finite(float v) { return std::isfinite(v); }

}  // namespace aarvis::fuzz
