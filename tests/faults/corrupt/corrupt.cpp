#include "corrupt.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace aarvis::corrupt {

const std::array<KindInfo, 32>& kinds() {
  static constexpr std::array<KindInfo, 32> k = {{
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
      {Kind::Freeze, "freeze", 0,
       "a byte copy of the frame just before the window (a stuck ISP/DMA buffer)"},
      {Kind::Tear, "tear", 0.5,
       "rows from AMOUNT x height down from the previous frame (torn buffer; default 0.5)"},
      {Kind::Blur, "blur", 3, "box defocus of radius AMOUNT px (default 3)"},
      {Kind::MotionBlur, "motion-blur", 8, "horizontal box blur of radius AMOUNT px (default 8)"},
      {Kind::Gamma, "gamma", 2, "v -> 255 (v / 255)^AMOUNT (default 2)"},
      {Kind::Exposure, "exposure", 2, "v -> v x AMOUNT, clipped to 255 (default 2)"},
      {Kind::SaltPepper, "salt-pepper", 0.05,
       "a share AMOUNT of the pixels set to 0 or 255 (seeded; default 0.05)"},
      {Kind::DeadRows, "dead-rows", 8, "every AMOUNT-th row stuck at 0 (default 8)"},
      {Kind::DeadCols, "dead-cols", 8, "every AMOUNT-th column stuck at 255 (default 8)"},
      {Kind::DeadBand, "dead-band", 0.25,
       "a band AMOUNT drogue diameters high on the drogue's centre row at 0 (default 0.25)"},
      {Kind::Translate, "translate", 20,
       "the image moved AMOUNT px right, edge replicated (a mount slip; default 20)"},
      {Kind::Rotate, "rotate", 2, "rotated AMOUNT degrees about the image centre (default 2)"},
      {Kind::VFlip, "vflip", 0, "mirrored top-bottom"},
      {Kind::Ghost, "ghost", 6, "blended 50/50 with the frame AMOUNT frames earlier (default 6)"},
      {Kind::LowContrast, "low-contrast", 0.3, "v -> 128 + (v - 128) x AMOUNT (default 0.3)"},
      {Kind::Drift, "drift", 2,
       "moved right AMOUNT px per frame into the window (a slipping mount; default 2)"},
      {Kind::Interlace, "interlace", 1,
       "the odd rows from the frame AMOUNT frames earlier (field mix-up; default 1)"},
      {Kind::Truncate, "truncate", 0.6,
       "rows from AMOUNT x height down are 0 (a short DMA transfer; default 0.6)"},
      {Kind::ZoomDrift, "zoom-drift", 0.2,
       "zoomed AMOUNT % more each frame into the window (focus breathing; default 0.2)"},
      {Kind::Skew, "skew", 0.05,
       "row y moved right AMOUNT x (y - centre) px (rolling shutter; default 0.05)"},
      {Kind::Glare, "glare", 0.5,
       "a 255 disc of AMOUNT drogue radii on the drogue's right rim (sun glint; default 0.5)"},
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

std::uint8_t to_byte(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

// Every pixel (x, y) of f set bilinearly from the point src(x, y) of the
// frame as it was, edges clamped: the geometric kinds (scale, rotate,
// translate, drift).
template <typename Src>
void remap(Frame& f, Src src) {
  const Frame in = f;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      double sx = 0;
      double sy = 0;
      src(x, y, sx, sy);
      sx = std::clamp(sx, 0.0, f.width - 1.0);
      sy = std::clamp(sy, 0.0, f.height - 1.0);
      const int x0 = std::min(static_cast<int>(sx), f.width - 2);
      const int y0 = std::min(static_cast<int>(sy), f.height - 2);
      const double ax = sx - x0;
      const double ay = sy - y0;
      const double v = (1 - ay) * ((1 - ax) * at(in, x0, y0) + ax * at(in, x0 + 1, y0)) +
                       ay * ((1 - ax) * at(in, x0, y0 + 1) + ax * at(in, x0 + 1, y0 + 1));
      at(f, x, y) = to_byte(v);
    }
  }
}

void scale(Frame& f, double percent) {
  const double s = 1.0 + percent / 100.0;
  const double cx = (f.width - 1) / 2.0;
  const double cy = (f.height - 1) / 2.0;
  remap(f, [&](int x, int y, double& sx, double& sy) {
    sx = cx + (x - cx) / s;
    sy = cy + (y - cy) / s;
  });
}

void rotate(Frame& f, double degrees) {
  const double a = degrees * 3.14159265358979323846 / 180.0;
  const double c = std::cos(a);
  const double s = std::sin(a);
  const double cx = (f.width - 1) / 2.0;
  const double cy = (f.height - 1) / 2.0;
  // The image turned by +a (x right, y down: clockwise on screen): (x, y)
  // shows the source point turned back by -a.
  remap(f, [&](int x, int y, double& sx, double& sy) {
    sx = cx + c * (x - cx) + s * (y - cy);
    sy = cy - s * (x - cx) + c * (y - cy);
  });
}

void translate(Frame& f, double dx) {
  remap(f, [&](int x, int y, double& sx, double& sy) {
    sx = x - dx;
    sy = y;
  });
}

// Box mean over [-rx, rx] x [-ry, ry], edges clamped (separable).
void box_blur(Frame& f, int rx, int ry) {
  const Frame in = f;
  std::vector<double> tmp(f.px.size());
  const auto idx = [&](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width) +
           static_cast<std::size_t>(x);
  };
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      double sum = 0;
      for (int d = -rx; d <= rx; ++d) sum += at(in, std::clamp(x + d, 0, f.width - 1), y);
      tmp[idx(x, y)] = sum / (2 * rx + 1);
    }
  }
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      double sum = 0;
      for (int d = -ry; d <= ry; ++d) sum += tmp[idx(x, std::clamp(y + d, 0, f.height - 1))];
      at(f, x, y) = to_byte(sum / (2 * ry + 1));
    }
  }
}

// The first row of the lower part for a share `share` of the height.
int split_row(double share, const Frame& f) {
  return std::clamp(static_cast<int>(std::lround(share * f.height)), 0, f.height);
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

const char* find_kind_name(Kind kind) {
  for (const KindInfo& k : kinds()) {
    if (k.kind == kind) return k.name;
  }
  return "?";
}

void need_range(const char* kind, double amount, double lo, double hi) {
  if (!(amount >= lo && amount <= hi)) {
    throw std::invalid_argument(std::string(kind) + ": --amount " + std::to_string(amount) +
                                " out of [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
}

const Frame& need_other(const char* kind, const Context& ctx, const Frame& f) {
  if (ctx.other == nullptr || ctx.other->width != f.width || ctx.other->height != f.height) {
    throw std::invalid_argument(std::string(kind) + ": needs the earlier frame, of the same size");
  }
  return *ctx.other;
}

// The camera and link failures (the kinds after wrong-stride).
void apply_camera(Kind kind, double amount, const Context& ctx, Rng& rng, Frame& f) {
  const char* name = find_kind_name(kind);
  const long a = std::lround(amount);
  switch (kind) {
    case Kind::Tear: {
      need_range(name, amount, 0, 1);
      const Frame& prev = need_other(name, ctx, f);
      for (int y = split_row(amount, f); y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x) at(f, x, y) = at(prev, x, y);
      }
      return;
    }
    case Kind::Blur:
    case Kind::MotionBlur:
      need_range(name, amount, 0, 50);
      box_blur(f, static_cast<int>(a), kind == Kind::Blur ? static_cast<int>(a) : 0);
      return;
    case Kind::Gamma:
      need_range(name, amount, 0.05, 20);
      for (std::uint8_t& p : f.px) p = to_byte(255.0 * std::pow(p / 255.0, amount));
      return;
    case Kind::Exposure:
      need_range(name, amount, 0, 100);
      for (std::uint8_t& p : f.px) p = to_byte(p * amount);
      return;
    case Kind::LowContrast:
      need_range(name, amount, -10, 10);
      for (std::uint8_t& p : f.px) p = to_byte(128 + (p - 128) * amount);
      return;
    case Kind::SaltPepper: {
      need_range(name, amount, 0, 1);
      // Two bytes per pixel: one chooses (share out of 65536), one the value.
      const auto threshold = static_cast<unsigned>(std::lround(amount * 65536));
      for (std::uint8_t& p : f.px) {
        const unsigned draw = (static_cast<unsigned>(rng.byte()) << 8) | rng.byte();
        const std::uint8_t v = rng.byte();
        if (draw < threshold) p = v < 128 ? 0 : 255;
      }
      return;
    }
    case Kind::DeadRows:
    case Kind::DeadCols:
      need_range(name, amount, 1, 100000);
      for (int y = 0; y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x) {
          if (kind == Kind::DeadRows && y % a == 0) at(f, x, y) = 0;
          if (kind == Kind::DeadCols && x % a == 0) at(f, x, y) = 255;
        }
      }
      return;
    case Kind::DeadBand: {
      need_range(name, amount, 0, 100);
      const double h = amount * ctx.box.diameter / 2;
      const int y0 = std::clamp(static_cast<int>(std::lround(ctx.box.v - h)), 0, f.height);
      const int y1 = std::clamp(static_cast<int>(std::lround(ctx.box.v + h)), 0, f.height);
      for (int y = y0; y < y1; ++y) {
        for (int x = 0; x < f.width; ++x) at(f, x, y) = 0;
      }
      return;
    }
    case Kind::Translate:
      need_range(name, amount, -1e4, 1e4);
      translate(f, amount);
      return;
    case Kind::Drift:
      need_range(name, amount, -1e4, 1e4);
      translate(f, amount * (ctx.index + 1.0));
      return;
    case Kind::Rotate:
      need_range(name, amount, -360, 360);
      rotate(f, amount);
      return;
    case Kind::VFlip:
      for (int y = 0; y < f.height / 2; ++y) {
        std::swap_ranges(&at(f, 0, y), &at(f, 0, y) + f.width, &at(f, 0, f.height - 1 - y));
      }
      return;
    case Kind::Ghost: {
      const Frame& old = need_other(name, ctx, f);
      for (std::size_t i = 0; i < f.px.size(); ++i) {
        f.px[i] = static_cast<std::uint8_t>((f.px[i] + old.px[i] + 1) / 2);
      }
      return;
    }
    case Kind::Interlace: {
      const Frame& old = need_other(name, ctx, f);
      for (int y = 1; y < f.height; y += 2) {
        for (int x = 0; x < f.width; ++x) at(f, x, y) = at(old, x, y);
      }
      return;
    }
    case Kind::ZoomDrift:
      need_range(name, amount, -10, 10);
      scale(f, amount * (ctx.index + 1.0));
      return;
    case Kind::Skew: {
      need_range(name, amount, -10, 10);
      const double cy = (f.height - 1) / 2.0;
      remap(f, [&](int x, int y, double& sx, double& sy) {
        sx = x - amount * (y - cy);
        sy = y;
      });
      return;
    }
    case Kind::Glare: {
      need_range(name, amount, 0, 100);
      const double r = amount * ctx.box.diameter / 2;
      const double cx = ctx.box.u + ctx.box.diameter / 2;
      for (int y = 0; y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x) {
          if ((x - cx) * (x - cx) + (y - ctx.box.v) * (y - ctx.box.v) <= r * r) at(f, x, y) = 255;
        }
      }
      return;
    }
    case Kind::Truncate:
      need_range(name, amount, 0, 1);
      for (int y = split_row(amount, f); y < f.height; ++y) {
        for (int x = 0; x < f.width; ++x) at(f, x, y) = 0;
      }
      return;
    default:
      return;  // Freeze: the caller replaces the frame
  }
}

}  // namespace

long other_frame_offset(Kind kind, double amount) {
  switch (kind) {
    case Kind::Tear:
      return 1;
    case Kind::Ghost:
    case Kind::Interlace:
      return std::lround(amount);
    default:
      return 0;
  }
}

void apply(Kind kind, double amount, const Box& box, std::uint64_t seed, std::uint32_t frame,
           Frame& f) {
  Context ctx;
  ctx.box = box;
  ctx.seed = seed;
  ctx.frame = frame;
  apply(kind, amount, ctx, f);
}

void apply(Kind kind, double amount, const Context& ctx, Frame& f) {
  if (f.width < 2 || f.height < 2) throw std::invalid_argument("frame smaller than 2x2");
  const Box& box = ctx.box;
  Rng rng{ctx.seed * 0x100000001B3ULL ^
          (static_cast<std::uint64_t>(ctx.frame) + 1) * 0x9E3779B97F4A7C15ULL};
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
    default:
      apply_camera(kind, amount, ctx, rng, f);
      return;
  }
}

}  // namespace aarvis::corrupt
