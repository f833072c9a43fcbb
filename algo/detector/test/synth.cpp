#include "synth.hpp"

#include <cmath>

namespace aarvis::detector::synth {

namespace {
constexpr float kPi = 3.14159265F;

std::uint8_t clamp8(float v) {
  if (v < 0.0F) return 0;
  if (v > 255.0F) return 255;
  return static_cast<std::uint8_t>(std::lround(v));
}

struct Lcg {
  std::uint32_t s;
  std::uint32_t next() {
    s = s * 1664525U + 1013904223U;
    return s >> 8;
  }
  float uniform() { return static_cast<float>(next() & 0xFFFFFF) / 16777216.0F; }
  int range(int lo, int hi) {
    return lo + static_cast<int>(uniform() * static_cast<float>(hi - lo));
  }
};

// Drogue value at (x, y), or -1 outside the drogue.
float drogue_value(const Drogue& d, float x, float y) {
  const float R = 0.5F * d.diameter;
  const float dx = x - d.cx;
  const float dy = y - d.cy;
  const float r = std::sqrt(dx * dx + dy * dy);
  if (r > R) return -1.0F;
  const float rc = R / d.ratio;
  const float ex = x - d.cx - d.centre_dx;
  const float ey = y - d.cy - d.centre_dy;
  const bool in_centre = d.square_centre
                             ? (std::fabs(ex) <= rc * 0.886F && std::fabs(ey) <= rc * 0.886F)
                             : (ex * ex + ey * ey <= rc * rc);
  if (in_centre) return 25.0F;
  if (d.rim && r > 0.9F * R) return 235.0F;
  // Canopy: panels and struts.
  float th = std::atan2(dy, dx) - d.rotation;
  const float sector = 2.0F * kPi / static_cast<float>(d.panels);
  th = std::fmod(th + 8.0F * kPi, 2.0F * kPi);
  const float k = std::floor(th / sector);
  const float into = th - k * sector;  // angle into the panel
  const float strut_w = 1.2F;          // px
  if (r * into < strut_w || r * (sector - into) < strut_w) return 70.0F;
  // Shading: panels alternate, darker towards the centre.
  const float base = (static_cast<int>(k) % 2 == 0) ? 150.0F : 120.0F;
  return base * (0.75F + 0.25F * r / R);
}
}  // namespace

void sky(imaging::ImageU8 img, int top, int bottom) {
  for (int y = 0; y < img.height(); ++y) {
    const float t =
        img.height() > 1 ? static_cast<float>(y) / static_cast<float>(img.height() - 1) : 0.0F;
    const std::uint8_t v = clamp8(static_cast<float>(top) + t * static_cast<float>(bottom - top));
    for (int x = 0; x < img.width(); ++x) img.at(x, y) = v;
  }
}

void fill(imaging::ImageU8 img, int value) {
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) img.at(x, y) = static_cast<std::uint8_t>(value);
}

void draw_drogue(imaging::ImageU8 img, const Drogue& d) {
  const float R = 0.5F * d.diameter + 1.0F;
  const int x0 = static_cast<int>(std::floor(d.cx - R));
  const int x1 = static_cast<int>(std::ceil(d.cx + R));
  const int y0 = static_cast<int>(std::floor(d.cy - R));
  const int y1 = static_cast<int>(std::ceil(d.cy + R));
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if (!img.contains(x, y)) continue;
      const float bg = img.at(x, y);
      float acc = 0.0F;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const float px = static_cast<float>(x) + (static_cast<float>(sx) - 1.5F) / 4.0F;
          const float py = static_cast<float>(y) + (static_cast<float>(sy) - 1.5F) / 4.0F;
          const float v = drogue_value(d, px, py);
          acc += v < 0.0F ? bg : d.gain * v + d.offset;
        }
      }
      img.at(x, y) = clamp8(acc / 16.0F);
    }
  }
}

void draw_disc(imaging::ImageU8 img, float cx, float cy, float r, int value) {
  for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y) {
    for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x) {
      if (!img.contains(x, y)) continue;
      int in = 0;
      for (int s = 0; s < 16; ++s) {
        const float px = static_cast<float>(x) + (static_cast<float>(s % 4) - 1.5F) / 4.0F - cx;
        const float py = static_cast<float>(y) + (static_cast<float>(s / 4) - 1.5F) / 4.0F - cy;
        in += px * px + py * py <= r * r ? 1 : 0;
      }
      const float bg = img.at(x, y);
      img.at(x, y) =
          clamp8((bg * static_cast<float>(16 - in) + static_cast<float>(value * in)) / 16.0F);
    }
  }
}

void clutter(imaging::ImageU8 img, std::uint32_t seed, int count) {
  Lcg g{seed};
  for (int i = 0; i < count; ++i) {
    const int w = g.range(4, img.width() / 4);
    const int h = g.range(4, img.height() / 4);
    const int x = g.range(-w / 2, img.width());
    const int y = g.range(-h / 2, img.height());
    const int v = g.range(40, 230);
    for (int yy = y; yy < y + h; ++yy)
      for (int xx = x; xx < x + w; ++xx)
        if (img.contains(xx, yy)) img.at(xx, yy) = static_cast<std::uint8_t>(v);
  }
  // A few thin lines (wires, edges of structure).
  for (int i = 0; i < count / 4; ++i) {
    const float x0 = g.uniform() * static_cast<float>(img.width());
    const float y0 = g.uniform() * static_cast<float>(img.height());
    const float a = g.uniform() * kPi;
    const int v = g.range(30, 240);
    for (int t = -img.width(); t < img.width(); ++t) {
      const int x = static_cast<int>(x0 + static_cast<float>(t) * std::cos(a));
      const int y = static_cast<int>(y0 + static_cast<float>(t) * std::sin(a));
      if (img.contains(x, y)) img.at(x, y) = static_cast<std::uint8_t>(v);
    }
  }
}

void noise(imaging::ImageU8 img, float sigma, std::uint32_t seed) {
  Lcg g{seed};
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      // Sum of 4 uniforms: variance 4/12 -> scale by sqrt(3).
      const float u = g.uniform() + g.uniform() + g.uniform() + g.uniform() - 2.0F;
      img.at(x, y) = clamp8(static_cast<float>(img.at(x, y)) + sigma * 1.7320508F * u);
    }
  }
}

void random_pixels(imaging::ImageU8 img, std::uint32_t seed) {
  Lcg g{seed};
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) img.at(x, y) = static_cast<std::uint8_t>(g.next() & 0xFF);
}

void stripes(imaging::ImageU8 img, int period) {
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      img.at(x, y) = static_cast<std::uint8_t>((x % period) < period / 2 ? 0 : 255);
}

void probe(imaging::ImageU8 img, imaging::ImageU8 mask, float tip_x, float tip_y,
           float tip_half_width, float base_half_width, int value) {
  const float base_y = static_cast<float>(img.height() - 1);
  const float base_x = static_cast<float>(img.width()) * 0.5F;
  for (int y = 0; y < img.height(); ++y) {
    const float fy = static_cast<float>(y);
    if (fy < tip_y - tip_half_width) continue;
    const float t = base_y > tip_y ? (fy - tip_y) / (base_y - tip_y) : 0.0F;
    const float cx = tip_x + t * (base_x - tip_x);
    const float hw = tip_half_width + (t > 0.0F ? t : 0.0F) * (base_half_width - tip_half_width);
    for (int x = 0; x < img.width(); ++x) {
      const float fx = static_cast<float>(x);
      bool in = std::fabs(fx - cx) <= hw && fy >= tip_y;
      // Rounded tip.
      const float dx = fx - tip_x;
      const float dy = fy - tip_y;
      in = in || (dx * dx + dy * dy <= tip_half_width * tip_half_width);
      if (!in) continue;
      img.at(x, y) = static_cast<std::uint8_t>(value);
      if (!mask.empty()) mask.at(x, y) = 255;
    }
  }
}

double visible_fraction(imaging::ConstImageU8 mask, float cx, float cy, float r) {
  int total = 0;
  int vis = 0;
  for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y) {
    for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x) {
      const float dx = static_cast<float>(x) - cx;
      const float dy = static_cast<float>(y) - cy;
      if (dx * dx + dy * dy > r * r) continue;
      ++total;
      if (mask.contains(x, y) && mask.at(x, y) == 0) ++vis;
    }
  }
  return total > 0 ? static_cast<double>(vis) / total : 0.0;
}

}  // namespace aarvis::detector::synth
