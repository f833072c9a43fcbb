#include "drogue_render.hpp"

#include <cmath>
#include <vector>

namespace aarvis::tracker::test {

namespace {
constexpr double kPi = 3.14159265358979323846;

double smoothstep(double e0, double e1, double x) {
  double t = (x - e0) / (e1 - e0);
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return t * t * (3 - 2 * t);
}

// Drogue appearance at normalised radius rho (0 centre, 1 rim) and angle th.
double drogue(double rho, double th) {
  const double centre = 35.0 + 6.0 * std::cos(3.0 * th) * rho;  // dark centre
  const double rings =
      150.0 + 55.0 * std::cos(2.0 * kPi * 3.2 * rho) + 25.0 * std::sin(2.0 * kPi * 7.0 * rho + 1.0);
  const double spokes = 30.0 * std::cos(8.0 * th) * smoothstep(0.35, 0.55, rho);
  const double w = smoothstep(0.25, 0.38, rho);
  return (1.0 - w) * centre + w * (rings + spokes);
}

// The drogue as a bilinear interpolant of a table over normalised
// coordinates [-kExt, kExt]^2: cheap to evaluate (the tests run under qemu)
// and still one fixed continuous function, so every rendering is an exact
// scale + translation of it.
constexpr int kTable = 320;
constexpr double kExt = 1.1;
// Static storage (not the heap: CppUTest's leak check would see it).
float g_table[kTable * kTable];
bool g_table_ready = false;
const float* table() {
  if (!g_table_ready) {
    for (int j = 0; j < kTable; ++j)
      for (int i = 0; i < kTable; ++i) {
        const double dx = -kExt + 2.0 * kExt * i / (kTable - 1);
        const double dy = -kExt + 2.0 * kExt * j / (kTable - 1);
        g_table[j * kTable + i] =
            static_cast<float>(drogue(std::sqrt(dx * dx + dy * dy), std::atan2(dy, dx)));
      }
    g_table_ready = true;
  }
  return g_table;
}

double drogue_at(const float* t, double dx, double dy) {
  const double fx = (dx + kExt) / (2.0 * kExt) * (kTable - 1);
  const double fy = (dy + kExt) / (2.0 * kExt) * (kTable - 1);
  int ix = static_cast<int>(std::floor(fx));
  int iy = static_cast<int>(std::floor(fy));
  ix = ix < 0 ? 0 : (ix > kTable - 2 ? kTable - 2 : ix);
  iy = iy < 0 ? 0 : (iy > kTable - 2 ? kTable - 2 : iy);
  const double ax = fx - ix;
  const double ay = fy - iy;
  const float* r0 = t + iy * kTable + ix;
  const float* r1 = r0 + kTable;
  const double top = r0[0] + ax * (r0[1] - r0[0]);
  const double bot = r1[0] + ax * (r1[1] - r1[0]);
  return top + ay * (bot - top);
}

std::uint32_t next(std::uint32_t& st) {
  st ^= st << 13;
  st ^= st >> 17;
  st ^= st << 5;
  return st;
}
}  // namespace

void render(const Scene& s, imaging::ImageU8 img) {
  const float* tab = table();
  std::uint32_t st = s.seed * 2654435761u + 12345u;
  const int w = img.width();
  const int h = img.height();
  // Background: 105 + k*35*sin(x/6+ph)*cos(y/9-0.7ph) + k*20*sin((x+y)/17+2ph),
  // evaluated separably at pixel centres away from the rim.
  // Row and column factors at pixel centres.
  std::vector<double> a1(w), a2(w), a3(w), b1(h), b2(h), b3(h);
  for (int x = 0; x < w; ++x) {
    const double ux = x + 0.5;
    a1[x] = std::sin(ux / 6.0 + s.bg_phase);
    a2[x] = std::sin(ux / 17.0 + 2.0 * s.bg_phase);
    a3[x] = std::cos(ux / 17.0 + 2.0 * s.bg_phase);
  }
  for (int y = 0; y < h; ++y) {
    const double uy = y + 0.5;
    b1[y] = std::cos(uy / 9.0 - 0.7 * s.bg_phase);
    b2[y] = std::cos(uy / 17.0);
    b3[y] = std::sin(uy / 17.0);
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      double v = s.flat_value;
      if (!s.flat) {
        const double pcx = (x + 0.5 - s.cx) / s.radius;
        const double pcy = (y + 0.5 - s.cy) / s.radius;
        const double pr = std::sqrt(pcx * pcx + pcy * pcy);
        // The smooth background needs no supersampling: pixel-centre value.
        const double bgv =
            105.0 + s.bg_contrast * (35.0 * a1[x] * b1[y] + 20.0 * (a2[x] * b2[y] + a3[x] * b3[y]));
        if (pr > 1.0 + 3.0 / s.radius) {
          v = bgv;
        } else if (pr < 1.0 - 3.0 / s.radius) {
          double acc = 0;
          for (int sy = 0; sy < 2; ++sy)
            for (int sx2 = 0; sx2 < 2; ++sx2)
              acc += drogue_at(tab, (x + 0.25 + 0.5 * sx2 - s.cx) / s.radius,
                               (y + 0.25 + 0.5 * sy - s.cy) / s.radius);
          v = 0.25 * acc;
        } else {
          // Rim: 2x2 supersampling, blended over ~1 pixel.
          double acc = 0;
          for (int sy = 0; sy < 2; ++sy) {
            for (int sx2 = 0; sx2 < 2; ++sx2) {
              const double ux = x + 0.25 + 0.5 * sx2;
              const double uy = y + 0.25 + 0.5 * sy;
              const double dx = (ux - s.cx) / s.radius;
              const double dy = (uy - s.cy) / s.radius;
              const double rho = std::sqrt(dx * dx + dy * dy);
              const double a = 0.5 * (1.0 - std::tanh((rho - 1.0) * s.radius / 0.7));
              acc += a * drogue_at(tab, dx, dy) + (1.0 - a) * bgv;
            }
          }
          v = 0.25 * acc;
        }
      }
      v = s.gain * v + s.offset + s.ramp_x * x;
      if (s.noise > 0) v += s.noise * ((next(st) % 20001) / 10000.0 - 1.0);
      v = v < 0 ? 0 : (v > 255 ? 255 : v);
      img.at(x, y) = static_cast<std::uint8_t>(std::lround(v));
    }
  }
}

Box drogue_box(const Scene& s) {
  return Box{static_cast<float>(s.cx - s.radius), static_cast<float>(s.cy - s.radius),
             static_cast<float>(2 * s.radius), static_cast<float>(2 * s.radius)};
}

}  // namespace aarvis::tracker::test
