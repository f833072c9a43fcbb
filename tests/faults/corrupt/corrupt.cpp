#include "corrupt.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aarvis::corrupt {

const std::array<KindInfo, 11>& kinds() {
  static constexpr std::array<KindInfo, 11> k = {{
      {Kind::None, "none", 0, "control: frames copied unchanged"},
      {Kind::BoxNoise, "box-noise", 0, "random bytes over the drogue's box"},
      {Kind::RasterShift, "raster-shift", 1000, "raster rotated by AMOUNT bytes (default 1000)"},
      {Kind::Scale, "scale", 5, "zoom by AMOUNT % about the image centre (default 5)"},
      {Kind::Splice, "splice", 60,
       "the frame AMOUNT frames earlier of the same run (later if that is before 0; default 60)"},
      {Kind::RowShift, "row-shift", 16,
       "rows from the drogue's centre down moved right by AMOUNT px, wrapping (default 16)"},
      {Kind::Flip, "flip", 0, "mirrored left-right"},
      {Kind::Invert, "invert", 0, "255 - v"},
      {Kind::DuplicateDrogue, "duplicate-drogue", -1.25,
       "a copy of the drogue's box pasted AMOUNT diameters to the right (default -1.25: left)"},
      {Kind::HalfNoise, "half-noise", 0, "random bytes over the right half of the drogue's box"},
      {Kind::WrongStride, "wrong-stride", 4,
       "rows read with a stride AMOUNT bytes too long (default 4)"},
  }};
  return k;
}

const KindInfo& find_kind(const std::string& name) {
  std::string all;
  for (const KindInfo& k : kinds()) {
    if (name == k.name) return k;
    all += all.empty() ? "" : ", ";
    all += k.name;
  }
  throw std::invalid_argument("unknown kind '" + name + "' (one of " + all + ")");
}

namespace {

// splitmix64: a small, portable generator (same bytes on every host).
struct Rng {
  std::uint64_t s;
  std::uint8_t byte() {
    s += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = s;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<std::uint8_t>((z ^ (z >> 31)) >> 56);
  }
};

// The box as whole pixels [x0, x1) x [y0, y1), clipped to the image.
struct Rect {
  int x0, y0, x1, y1;
};
Rect box_rect(const Box& b, const Frame& f) {
  const double h = b.diameter / 2;
  auto clip = [](double v, int hi) {
    return static_cast<int>(std::clamp(std::lround(v), 0L, static_cast<long>(hi)));
  };
  return {clip(b.u - h, f.width), clip(b.v - h, f.height), clip(b.u + h, f.width),
          clip(b.v + h, f.height)};
}

std::uint8_t& at(Frame& f, int x, int y) {
  return f.px[static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width) +
              static_cast<std::size_t>(x)];
}
std::uint8_t at(const Frame& f, int x, int y) {
  return f.px[static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width) +
              static_cast<std::size_t>(x)];
}

void noise(Frame& f, const Rect& r, Rng& rng) {
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) at(f, x, y) = rng.byte();
  }
}

// i mod n in [0, n): the rotations wrap past the end of the raster or row.
long wrap(long i, long n) { return ((i % n) + n) % n; }

void scale(Frame& f, double percent) {
  const Frame in = f;
  const double s = 1.0 + percent / 100.0;
  const double cx = (f.width - 1) / 2.0;
  const double cy = (f.height - 1) / 2.0;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      // Bilinear from the source point that lands on (x, y), edges clamped.
      const double sx = std::clamp(cx + (x - cx) / s, 0.0, f.width - 1.0);
      const double sy = std::clamp(cy + (y - cy) / s, 0.0, f.height - 1.0);
      const int x0 = std::min(static_cast<int>(sx), f.width - 2);
      const int y0 = std::min(static_cast<int>(sy), f.height - 2);
      const double ax = sx - x0;
      const double ay = sy - y0;
      const double v = (1 - ay) * ((1 - ax) * at(in, x0, y0) + ax * at(in, x0 + 1, y0)) +
                       ay * ((1 - ax) * at(in, x0, y0 + 1) + ax * at(in, x0 + 1, y0 + 1));
      at(f, x, y) = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

void duplicate(Frame& f, const Rect& r, double diameters) {
  const Frame in = f;
  const int w = r.x1 - r.x0;
  int dx = static_cast<int>(std::lround(diameters * w));
  if (r.x1 + dx > f.width || r.x0 + dx < 0) dx = -dx;  // no room on that side: the other one
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      if (x + dx >= 0 && x + dx < f.width) at(f, x + dx, y) = at(in, x, y);
    }
  }
}

}  // namespace

void apply(Kind kind, double amount, const Box& box, std::uint64_t seed, std::uint32_t frame,
           Frame& f) {
  if (f.width < 2 || f.height < 2) throw std::invalid_argument("frame smaller than 2x2");
  Rng rng{seed * 0x100000001B3ULL ^
          (static_cast<std::uint64_t>(frame) + 1) * 0x9E3779B97F4A7C15ULL};
  const Rect r = box_rect(box, f);
  const long n = static_cast<long>(f.px.size());
  const long a = std::lround(amount);
  switch (kind) {
    case Kind::None:
    case Kind::Splice:
      return;
    case Kind::BoxNoise:
      noise(f, r, rng);
      return;
    case Kind::HalfNoise:
      noise(f, {std::clamp(static_cast<int>(std::lround(box.u)), r.x0, r.x1), r.y0, r.x1, r.y1},
            rng);
      return;
    case Kind::RasterShift: {
      const Frame in = f;
      for (long i = 0; i < n; ++i) f.px[static_cast<std::size_t>(i)] = in.px[wrap(i - a, n)];
      return;
    }
    case Kind::WrongStride: {
      // Row y starts y * (width + a) bytes into the raster the camera wrote.
      const Frame in = f;
      for (long y = 0; y < f.height; ++y) {
        for (long x = 0; x < f.width; ++x) {
          f.px[static_cast<std::size_t>(y * f.width + x)] = in.px[wrap(y * (f.width + a) + x, n)];
        }
      }
      return;
    }
    case Kind::RowShift: {
      const Frame in = f;
      const int y0 = std::clamp(static_cast<int>(std::lround(box.v)), 0, f.height);
      for (int y = y0; y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x)
          at(f, x, y) = at(in, static_cast<int>(wrap(x - a, f.width)), y);
      }
      return;
    }
    case Kind::Scale:
      scale(f, amount);
      return;
    case Kind::Flip:
      for (int y = 0; y < f.height; ++y) {
        std::uint8_t* row = &at(f, 0, y);
        std::reverse(row, row + f.width);
      }
      return;
    case Kind::Invert:
      for (std::uint8_t& p : f.px) p = static_cast<std::uint8_t>(255 - p);
      return;
    case Kind::DuplicateDrogue:
      duplicate(f, r, amount);
      return;
  }
}

}  // namespace aarvis::corrupt
