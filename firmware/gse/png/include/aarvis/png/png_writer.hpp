#pragma once
// Overlay pictures for aarvis-replay: a grey frame with coloured marks,
// written as an 8-bit palette PNG with stored (uncompressed) deflate blocks,
// so no zlib is needed. Host only.
#include <cstdint>
#include <string>
#include <vector>

namespace aarvis::replay {

enum class Colour : std::uint8_t { Green = 252, Yellow = 253, Red = 254, Cyan = 255 };

class Overlay {
 public:
  // Copies the grey frame (w*h bytes, packed); grey levels 0..251 of the palette.
  Overlay(const std::uint8_t* grey, int width, int height);
  void set(int x, int y, Colour c);
  // Axis-aligned box, 2 px wide, corner convention (x, y, w, h).
  void rect(double x, double y, double w, double h, Colour c);
  // Crosshair of half-size r px, 1 px wide plus a 1 px dark outline.
  void cross(double cx, double cy, int r, Colour c);
  void write_png(const std::string& path) const;

  int width() const noexcept { return w_; }
  int height() const noexcept { return h_; }
  std::uint8_t index(int x, int y) const {
    return px_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) +
               static_cast<std::size_t>(x)];
  }

 private:
  int w_ = 0;
  int h_ = 0;
  std::vector<std::uint8_t> px_;  // palette indices
};

// CRC-32 (PNG, ISO 3309) and Adler-32 (zlib), exposed for the tests.
std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc = 0);
std::uint32_t adler32(const std::uint8_t* data, std::size_t n);

}  // namespace aarvis::replay
