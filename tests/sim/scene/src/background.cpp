#include "aarvis/sim/background.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "aarvis/sim/random.hpp"

namespace aarvis::sim {
namespace {

// Float canvas with simple drawing primitives used to build the panoramas.
class Canvas {
 public:
  Canvas(int w, int h)
      : w_(w), h_(h), px_(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0F) {}
  int width() const { return w_; }
  int height() const { return h_; }
  float& at(int x, int y) {
    return px_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) +
               static_cast<std::size_t>(x)];
  }

  void fill_rect(double x0, double y0, double x1, double y1, float v) {
    const int ix0 = std::max(0, static_cast<int>(std::floor(x0)));
    const int iy0 = std::max(0, static_cast<int>(std::floor(y0)));
    const int ix1 = std::min(w_, static_cast<int>(std::ceil(x1)));
    const int iy1 = std::min(h_, static_cast<int>(std::ceil(y1)));
    for (int y = iy0; y < iy1; ++y) {
      for (int x = ix0; x < ix1; ++x) at(x, y) = v;
    }
  }
  void frame_rect(double x0, double y0, double x1, double y1, double t, float v) {
    fill_rect(x0, y0, x1, y0 + t, v);
    fill_rect(x0, y1 - t, x1, y1, v);
    fill_rect(x0, y0, x0 + t, y1, v);
    fill_rect(x1 - t, y0, x1, y1, v);
  }
  void fill_ellipse(double cx, double cy, double rx, double ry, float v) {
    const int y0 = std::max(0, static_cast<int>(cy - ry));
    const int y1 = std::min(h_ - 1, static_cast<int>(cy + ry) + 1);
    const int x0 = std::max(0, static_cast<int>(cx - rx));
    const int x1 = std::min(w_ - 1, static_cast<int>(cx + rx) + 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double nx = (x - cx) / rx;
        const double ny = (y - cy) / ry;
        if (nx * nx + ny * ny <= 1.0) at(x, y) = v;
      }
    }
  }
  // Value noise: bilinear interpolation of a random grid with `cell` px.
  void add_value_noise(Rng& rng, int cell, float amplitude) {
    const int gw = w_ / cell + 2;
    const int gh = h_ / cell + 2;
    std::vector<float> g(static_cast<std::size_t>(gw) * static_cast<std::size_t>(gh));
    std::generate(g.begin(), g.end(),
                  [&rng] { return static_cast<float>(rng.uniform(-1.0, 1.0)); });
    for (int y = 0; y < h_; ++y) {
      const int gy = y / cell;
      const float fy = static_cast<float>(y % cell) / static_cast<float>(cell);
      for (int x = 0; x < w_; ++x) {
        const int gx = x / cell;
        const float fx = static_cast<float>(x % cell) / static_cast<float>(cell);
        const auto idx = [&](int i, int j) {
          return g[static_cast<std::size_t>(j) * static_cast<std::size_t>(gw) +
                   static_cast<std::size_t>(i)];
        };
        const float top = idx(gx, gy) * (1 - fx) + idx(gx + 1, gy) * fx;
        const float bot = idx(gx, gy + 1) * (1 - fx) + idx(gx + 1, gy + 1) * fx;
        at(x, y) += amplitude * (top * (1 - fy) + bot * fy);
      }
    }
  }
  template <typename F>
  void map(F f) {
    for (float& v : px_) v = f(std::clamp(v, 0.0F, 255.0F));
  }
  void to_u8(std::vector<std::uint8_t>& out) const {
    out.resize(px_.size());
    for (std::size_t i = 0; i < px_.size(); ++i) {
      out[i] = static_cast<std::uint8_t>(std::clamp(std::lround(px_[i]), 0L, 255L));
    }
  }

 private:
  int w_;
  int h_;
  std::vector<float> px_;
};

void sky_gradient(Canvas& c, float top, float bottom) {
  for (int y = 0; y < c.height(); ++y) {
    const float f = static_cast<float>(y) / static_cast<float>(c.height() - 1);
    for (int x = 0; x < c.width(); ++x) c.at(x, y) = top + (bottom - top) * f;
  }
}

void draw_sky(Canvas& c, Rng& rng) {
  sky_gradient(c, 150.0F, 205.0F);
  c.add_value_noise(rng, 96, 9.0F);
  c.add_value_noise(rng, 32, 3.0F);
}

void draw_tanker(Canvas& c, Rng& rng) {
  draw_sky(c, rng);
  const int w = c.width();
  const int h = c.height();
  // Belly of the tanker over the upper part, curving down at the middle.
  const double belly = 0.42 * h;
  for (int x = 0; x < w; ++x) {
    const double u = (x - 0.5 * w) / (0.5 * w);
    const double edge = belly + 0.08 * h * (1.0 - u * u);
    for (int y = 0; y < static_cast<int>(edge) && y < h; ++y) {
      c.at(x, y) = static_cast<float>(118.0 + 18.0 * (y / edge) - 10.0 * std::fabs(u));
    }
  }
  // Skin panels, rivet lines and hatches.
  for (int k = 0; k < 14; ++k) {
    const double x = (k + rng.uniform(0.0, 0.4)) * w / 14.0;
    c.fill_rect(x, 0, x + 2, belly * rng.uniform(0.7, 1.1), 88.0F);
  }
  for (int k = 0; k < 5; ++k) {
    const double y = (k + 1) * belly / 6.0;
    c.fill_rect(0, y, w, y + 1.5, 96.0F);
  }
  for (int k = 0; k < 10; ++k) {
    const double x = rng.uniform(0.0, w - 60.0);
    const double y = rng.uniform(0.0, belly - 40.0);
    const double sx = rng.uniform(20.0, 70.0);
    const double sy = rng.uniform(12.0, 40.0);
    c.frame_rect(x, y, x + sx, y + sy, 2.0, 70.0F);
    c.fill_rect(x + 2, y + 2, x + sx - 2, y + sy - 2,
                static_cast<float>(rng.uniform(100.0, 150.0)));
  }
  // Engine nacelles and the refuelling pod.
  c.fill_ellipse(0.12 * w, 0.44 * h, 0.10 * w, 0.08 * h, 62.0F);
  c.fill_ellipse(0.12 * w, 0.44 * h, 0.05 * w, 0.045 * h, 28.0F);
  c.fill_ellipse(0.88 * w, 0.44 * h, 0.10 * w, 0.08 * h, 62.0F);
  c.fill_ellipse(0.88 * w, 0.44 * h, 0.05 * w, 0.045 * h, 28.0F);
  c.fill_ellipse(0.5 * w, 0.36 * h, 0.05 * w, 0.10 * h, 92.0F);
  c.fill_rect(0.5 * w - 3, 0.36 * h, 0.5 * w + 3, 0.50 * h, 50.0F);  // hose root
  c.add_value_noise(rng, 8, 3.0F);
}

void draw_hangar(Canvas& c, Rng& rng) {
  const int w = c.width();
  const int h = c.height();
  sky_gradient(c, 95.0F, 120.0F);
  // Floor.
  const double floor_y = 0.72 * h;
  for (int y = static_cast<int>(floor_y); y < h; ++y) {
    for (int x = 0; x < w; ++x)
      c.at(x, y) = static_cast<float>(80.0 + 40.0 * (y - floor_y) / (h - floor_y));
  }
  // Racks, cabinets and boxes.
  for (int k = 0; k < 45; ++k) {
    const double sx = rng.uniform(20.0, 140.0);
    const double sy = rng.uniform(20.0, 180.0);
    const double x = rng.uniform(-20.0, w - 20.0);
    const double y = floor_y - sy + rng.uniform(-10.0, 20.0);
    const auto v = static_cast<float>(rng.uniform(40.0, 190.0));
    c.fill_rect(x, y, x + sx, y + sy, v);
    c.frame_rect(x, y, x + sx, y + sy, 2.0, v * 0.6F);
    // Shelves.
    for (int s = 1; 25.0 * s < sy - 5.0; ++s) {
      c.fill_rect(x, y + 25.0 * s, x + sx, y + 25.0 * s + 3, v * 0.5F);
    }
  }
  // Pipes and a gantry.
  for (int k = 0; k < 6; ++k) {
    const double x = rng.uniform(0.0, w);
    c.fill_rect(x, 0, x + rng.uniform(4.0, 12.0), floor_y,
                static_cast<float>(rng.uniform(60.0, 170.0)));
  }
  c.fill_rect(0, 0.12 * h, w, 0.12 * h + 10, 70.0F);
  // Ceiling lights (bright).
  for (int k = 0; k < 7; ++k) {
    const double x = (k + 0.5) * w / 7.0;
    c.fill_rect(x - 30, 0.03 * h, x + 30, 0.03 * h + 10, 250.0F);
  }
  c.add_value_noise(rng, 6, 4.0F);
}

}  // namespace

const char* to_string(BackgroundKind k) noexcept {
  switch (k) {
    case BackgroundKind::Sky:
      return "sky";
    case BackgroundKind::Tanker:
      return "tanker";
    case BackgroundKind::Hangar:
      return "hangar";
    case BackgroundKind::Flat:
      return "flat";
  }
  return "?";
}

BackgroundKind parse_background(const std::string& name) {
  if (name == "sky") return BackgroundKind::Sky;
  if (name == "tanker") return BackgroundKind::Tanker;
  if (name == "hangar") return BackgroundKind::Hangar;
  if (name == "flat") return BackgroundKind::Flat;
  throw std::invalid_argument("unknown background '" + name + "' (sky, tanker, hangar, flat)");
}

const char* to_string(SkyTone t) noexcept {
  switch (t) {
    case SkyTone::Normal:
      return "normal";
    case SkyTone::Bright:
      return "bright";
    case SkyTone::Dark:
      return "dark";
  }
  return "?";
}

SkyTone parse_sky(const std::string& name) {
  if (name == "normal") return SkyTone::Normal;
  if (name == "bright") return SkyTone::Bright;
  if (name == "dark") return SkyTone::Dark;
  throw std::invalid_argument("unknown sky '" + name + "' (normal, bright, dark)");
}

Background::Background(BackgroundKind kind, int width, int height, std::uint64_t seed, SkyTone tone)
    : kind_(kind), width_(width), height_(height), margin_(std::max(width, height) / 4) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("Background: bad size");
  pano_w_ = width + 2 * margin_;
  pano_h_ = height + 2 * margin_;
  Canvas c(pano_w_, pano_h_);
  Rng rng(seed);
  switch (kind) {
    case BackgroundKind::Sky:
      draw_sky(c, rng);
      break;
    case BackgroundKind::Tanker:
      draw_tanker(c, rng);
      break;
    case BackgroundKind::Hangar:
      draw_hangar(c, rng);
      break;
    case BackgroundKind::Flat:
      c.fill_rect(0, 0, pano_w_, pano_h_, 100.0F);
      break;
  }
  // Normal leaves the canvas untouched (the frames of every scenario before
  // the tones existed keep their bytes).
  if (tone == SkyTone::Bright) c.map([](float v) { return 255.0F - 0.5F * (255.0F - v); });
  if (tone == SkyTone::Dark) c.map([](float v) { return 8.0F + 0.45F * v; });
  c.to_u8(pixels_);
}

void Background::render(imaging::ImageU8 out, double dx_px, double dy_px) const {
  if (out.width() != width_ || out.height() != height_) {
    throw std::invalid_argument("Background::render: output size differs");
  }
  const int ox =
      margin_ + static_cast<int>(std::clamp(std::lround(dx_px), -static_cast<long>(margin_),
                                            static_cast<long>(margin_)));
  const int oy =
      margin_ + static_cast<int>(std::clamp(std::lround(dy_px), -static_cast<long>(margin_),
                                            static_cast<long>(margin_)));
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* src = pixels_.data() +
                              static_cast<std::size_t>(oy + y) * static_cast<std::size_t>(pano_w_) +
                              static_cast<std::size_t>(ox);
    std::memcpy(out.row(y), src, static_cast<std::size_t>(width_));
  }
}

}  // namespace aarvis::sim
