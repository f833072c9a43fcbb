#include "aarvis/png/png_writer.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <stdexcept>

namespace aarvis::replay {

namespace {
constexpr int kGreyLevels = 252;  // palette 0..251 grey, 252.. marks

void put32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  v.push_back(static_cast<std::uint8_t>(x >> 24));
  v.push_back(static_cast<std::uint8_t>(x >> 16));
  v.push_back(static_cast<std::uint8_t>(x >> 8));
  v.push_back(static_cast<std::uint8_t>(x));
}

void chunk(std::ofstream& o, const char* type, const std::vector<std::uint8_t>& data) {
  std::vector<std::uint8_t> c;
  put32(c, static_cast<std::uint32_t>(data.size()));
  c.insert(c.end(), type, type + 4);
  c.insert(c.end(), data.begin(), data.end());
  put32(c, crc32(c.data() + 4, c.size() - 4));
  o.write(reinterpret_cast<const char*>(c.data()), static_cast<std::streamsize>(c.size()));
}
}  // namespace

std::uint32_t crc32(const std::uint8_t* data, std::size_t n, std::uint32_t crc) {
  static std::uint32_t table[256];
  static bool init = false;
  if (!init) {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      table[i] = c;
    }
    init = true;
  }
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFU] ^ (crc >> 8);
  return ~crc;
}

std::uint32_t adler32(const std::uint8_t* data, std::size_t n) {
  std::uint32_t a = 1, b = 0;
  for (std::size_t i = 0; i < n; ++i) {
    a = (a + data[i]) % 65521U;
    b = (b + a) % 65521U;
  }
  return (b << 16) | a;
}

Overlay::Overlay(const std::uint8_t* grey, int width, int height)
    : w_(width),
      h_(height),
      px_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
  for (std::size_t i = 0; i < px_.size(); ++i) {
    px_[i] = static_cast<std::uint8_t>((grey[i] * (kGreyLevels - 1) + 127) / 255);
  }
}

void Overlay::set(int x, int y, Colour c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  px_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x)] =
      static_cast<std::uint8_t>(c);
}

void Overlay::rect(double x, double y, double w, double h, Colour c) {
  const int x0 = static_cast<int>(std::lround(x));
  const int y0 = static_cast<int>(std::lround(y));
  const int x1 = static_cast<int>(std::lround(x + w)) - 1;
  const int y1 = static_cast<int>(std::lround(y + h)) - 1;
  for (int t = 0; t < 2; ++t) {
    for (int i = x0; i <= x1; ++i) {
      set(i, y0 + t, c);
      set(i, y1 - t, c);
    }
    for (int j = y0; j <= y1; ++j) {
      set(x0 + t, j, c);
      set(x1 - t, j, c);
    }
  }
}

void Overlay::cross(double cx, double cy, int r, Colour c) {
  const int x = static_cast<int>(std::floor(cx));
  const int y = static_cast<int>(std::floor(cy));
  for (int i = -r; i <= r; ++i) {
    set(x + i, y, c);
    set(x, y + i, c);
  }
}

void Overlay::write_png(const std::string& path) const {
  std::ofstream o(path, std::ios::binary);
  if (!o) throw std::runtime_error(path + ": cannot write");
  static const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  o.write(reinterpret_cast<const char*>(sig), 8);
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(w_));
  put32(ihdr, static_cast<std::uint32_t>(h_));
  ihdr.insert(ihdr.end(), {8, 3, 0, 0, 0});  // 8-bit, palette, deflate, filter 0, no interlace
  chunk(o, "IHDR", ihdr);
  std::vector<std::uint8_t> plte;
  for (int i = 0; i < kGreyLevels; ++i) {
    const auto g = static_cast<std::uint8_t>((i * 255 + (kGreyLevels - 1) / 2) / (kGreyLevels - 1));
    plte.insert(plte.end(), {g, g, g});
  }
  plte.insert(plte.end(), {0, 230, 0, 255, 220, 0, 255, 40, 40, 0, 220, 255});
  chunk(o, "PLTE", plte);
  // Raw scanlines (filter byte 0), then zlib with stored blocks.
  std::vector<std::uint8_t> raw;
  raw.reserve(static_cast<std::size_t>(h_) * static_cast<std::size_t>(w_ + 1));
  for (int y = 0; y < h_; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), px_.begin() + static_cast<std::ptrdiff_t>(y) * w_,
               px_.begin() + static_cast<std::ptrdiff_t>(y + 1) * w_);
  }
  std::vector<std::uint8_t> z = {0x78, 0x01};
  std::size_t pos = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - pos);
    const bool last = pos + n == raw.size();
    z.push_back(last ? 1 : 0);
    z.push_back(static_cast<std::uint8_t>(n & 0xFFU));
    z.push_back(static_cast<std::uint8_t>(n >> 8));
    z.push_back(static_cast<std::uint8_t>(~n & 0xFFU));
    z.push_back(static_cast<std::uint8_t>((~n >> 8) & 0xFFU));
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(pos),
             raw.begin() + static_cast<std::ptrdiff_t>(pos + n));
    pos += n;
  } while (pos < raw.size());
  put32(z, adler32(raw.data(), raw.size()));
  chunk(o, "IDAT", z);
  chunk(o, "IEND", {});
  if (!o) throw std::runtime_error(path + ": write failed");
}

}  // namespace aarvis::replay
