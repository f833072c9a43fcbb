// Eigen and the standard headers come before CppUTest's, whose new-macros
// break placement new.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

#include "aarvis/detector/regions.hpp"
#include "alloc_guard.hpp"
#include "synth.hpp"

using aarvis::detector::LabelImage;
using aarvis::detector::RegionTable;
using aarvis::detector::Shape;
using aarvis::imaging::FixedImage;
using aarvis::imaging::Rect;
namespace synth = aarvis::detector::synth;

namespace {
FixedImage<std::uint8_t, 200, 160> g_img;
FixedImage<std::uint8_t, 200, 160> g_mask;
FixedImage<std::uint16_t, 200, 160> g_lab;
RegionTable g_table;

void setup_images(int w, int h, int value) {
  CHECK(g_img.resize(w, h));
  CHECK(g_mask.resize(w, h));
  CHECK(g_lab.resize(w, h));
  g_img.fill(static_cast<std::uint8_t>(value));
  g_mask.fill(0);
}
}  // namespace

TEST_GROUP(Regions){};

TEST(Regions, LabelsEightConnectedRegionsWithStatistics) {
  setup_images(40, 30, 200);
  auto v = g_img.view();
  // A 5x4 block, a diagonal chain (8-connected: one region), an isolated pixel.
  for (int y = 2; y < 6; ++y)
    for (int x = 3; x < 8; ++x) v.at(x, y) = 10;
  for (int i = 0; i < 6; ++i) v.at(20 + i, 10 + i) = 10;
  v.at(35, 25) = 10;
  // A U shape: its arms merge on a later row (union of two provisional labels).
  for (int y = 18; y < 26; ++y) {
    v.at(5, y) = 10;
    v.at(12, y) = 10;
  }
  for (int x = 5; x <= 12; ++x) v.at(x, 26) = 10;
  const int n = g_table.label(g_img.view(), {}, g_img.view().bounds(), 60, g_lab.view());
  LONGS_EQUAL(4, n);
  CHECK_FALSE(g_table.overflow());
  int areas[5] = {};
  for (int i = 1; i <= n; ++i) areas[i] = g_table.region(i).area;
  LONGS_EQUAL(20, areas[1]);  // raster order of first pixels
  LONGS_EQUAL(6, areas[2]);
  LONGS_EQUAL(8 + 8 + 8, areas[3]);
  LONGS_EQUAL(1, areas[4]);
  LONGS_EQUAL(3, g_table.region(1).min_x);
  LONGS_EQUAL(7, g_table.region(1).max_x);
  DOUBLES_EQUAL(5.0, g_table.region(1).centroid_x(), 1e-6);
  DOUBLES_EQUAL(3.5, g_table.region(1).centroid_y(), 1e-6);
  // The U is one label everywhere.
  LONGS_EQUAL(g_lab.view().at(5, 18), g_lab.view().at(12, 18));
}

TEST(Regions, MaskAndAreaLimitTheSegmentation) {
  setup_images(40, 30, 10);  // all dark
  auto m = g_mask.view();
  for (int y = 0; y < 30; ++y) m.at(20, y) = 255;  // a probe column splits it
  const int n = g_table.label(g_img.view(), g_mask.view(), Rect{10, 5, 20, 10}, 60, g_lab.view());
  LONGS_EQUAL(2, n);
  LONGS_EQUAL(10 * 10, g_table.region(1).area);
  LONGS_EQUAL(9 * 10, g_table.region(2).area);
}

TEST(Regions, TooManyRegionsSetsOverflowWithinTheTable) {
  setup_images(200, 160, 200);
  auto v = g_img.view();
  // 100 x 80 = 8000 isolated dark pixels > kMaxLabels.
  for (int y = 0; y < 160; y += 2)
    for (int x = 0; x < 200; x += 2) v.at(x, y) = 0;
  aarvis::test::AllocGuard guard;
  const int n = g_table.label(g_img.view(), {}, g_img.view().bounds(), 60, g_lab.view());
  LONGS_EQUAL(0, guard.allocations());
  CHECK(g_table.overflow());
  CHECK(n <= aarvis::detector::kMaxLabels);
}

TEST(Regions, DiscShapeFitsItsCircleAndSquareDoesNot) {
  setup_images(120, 100, 200);
  synth::draw_disc(g_img.view(), 40.3F, 50.2F, 15.0F, 10);
  for (int y = 45; y < 75; ++y)
    for (int x = 80; x < 108; ++x) g_img.view().at(x, y) = 10;
  const int n = g_table.label(g_img.view(), {}, g_img.view().bounds(), 100, g_lab.view());
  LONGS_EQUAL(2, n);
  const Shape disc = g_table.shape(1, g_lab.view(), {});
  CHECK(disc.fit_ok);
  DOUBLES_EQUAL(40.3, disc.cx, 0.3);
  DOUBLES_EQUAL(50.2, disc.cy, 0.3);
  DOUBLES_EQUAL(15.0, disc.radius, 0.5);
  CHECK(disc.residual < 0.05F);
  DOUBLES_EQUAL(0.785, disc.fill, 0.05);
  DOUBLES_EQUAL(1.0, disc.aspect, 0.1);
  LONGS_EQUAL(0, disc.occluded_points);
  const Shape sq = g_table.shape(2, g_lab.view(), {});
  DOUBLES_EQUAL(1.0, sq.fill, 1e-6);
  CHECK(sq.residual > 0.08F);
}

TEST(Regions, HalfHiddenDiscFitsItsFullCircleFromTheFreeContour) {
  setup_images(120, 100, 200);
  synth::draw_disc(g_img.view(), 60.0F, 50.0F, 20.0F, 10);
  auto m = g_mask.view();
  for (int y = 0; y < 100; ++y)
    for (int x = 62; x < 120; ++x) m.at(x, y) = 255;  // probe over the right half
  const int n =
      g_table.label(g_img.view(), g_mask.view(), g_img.view().bounds(), 100, g_lab.view());
  LONGS_EQUAL(1, n);
  const Shape s = g_table.shape(1, g_lab.view(), g_mask.view());
  CHECK(s.occluded_points > 20);
  CHECK(s.fit_ok);
  DOUBLES_EQUAL(60.0, s.cx, 0.6);
  DOUBLES_EQUAL(50.0, s.cy, 0.6);
  DOUBLES_EQUAL(20.0, s.radius, 0.6);
  CHECK(s.disc_fill > 0.95F);  // the visible part of the disc is all dark
  // The fitted rectangle alone would reject it (aspect ~2).
  CHECK(s.aspect > 1.7F);
}

// ---------------------------------------------------------------- reference
// The segmentation and shape tests as first written (a union of every
// labelled neighbour, statistics pixel by pixel, every contour neighbour
// bounds-tested, the normal equations as 3x3 outer products, the residual
// from a second visit, the disc fill always), against the table on random
// blob images cut by the border, the area and a probe mask. The table's fast
// paths must give the same labels, the same statistics and the same Shape
// bit for bit (disc_fill where the contour is occluded, its only use).
namespace {
FixedImage<std::uint16_t, 200, 160> g_ref_lab;
int g_ref_area[5000];
int g_ref_minx[5000], g_ref_maxx[5000], g_ref_miny[5000], g_ref_maxy[5000];
long long g_ref_sx[5000], g_ref_sy[5000];
int g_ref_stack[200 * 160 * 2];

// 8-connected flood fill in raster order of first pixels: the table's
// numbering (a region's label is the rank of its first pixel).
int reference_label(aarvis::imaging::ConstImageU8 g, aarvis::imaging::ConstImageU8 m, const Rect& a,
                    int thr) {
  const auto dark = [&](int x, int y) {
    return x >= a.x && y >= a.y && x < a.right() && y < a.bottom() && g.at(x, y) < thr &&
           (m.empty() || m.at(x, y) == 0);
  };
  auto l = g_ref_lab.view();
  for (int y = a.y; y < a.bottom(); ++y)
    for (int x = a.x; x < a.right(); ++x) l.at(x, y) = 0;
  int n = 0;
  for (int y = a.y; y < a.bottom(); ++y) {
    for (int x = a.x; x < a.right(); ++x) {
      if (!dark(x, y) || l.at(x, y) != 0) continue;
      ++n;
      g_ref_area[n] = 0;
      g_ref_sx[n] = g_ref_sy[n] = 0;
      g_ref_minx[n] = g_ref_miny[n] = 1 << 20;
      g_ref_maxx[n] = g_ref_maxy[n] = -1;
      int top = 0;
      g_ref_stack[top++] = x;
      g_ref_stack[top++] = y;
      l.at(x, y) = static_cast<std::uint16_t>(n);
      while (top > 0) {
        const int py = g_ref_stack[--top];
        const int px = g_ref_stack[--top];
        ++g_ref_area[n];
        g_ref_sx[n] += px;
        g_ref_sy[n] += py;
        g_ref_minx[n] = std::min(g_ref_minx[n], px);
        g_ref_maxx[n] = std::max(g_ref_maxx[n], px);
        g_ref_miny[n] = std::min(g_ref_miny[n], py);
        g_ref_maxy[n] = std::max(g_ref_maxy[n], py);
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = px + dx;
            const int qy = py + dy;
            if (dark(qx, qy) && l.at(qx, qy) == 0) {
              l.at(qx, qy) = static_cast<std::uint16_t>(n);
              g_ref_stack[top++] = qx;
              g_ref_stack[top++] = qy;
            }
          }
        }
      }
    }
  }
  return n;
}

template <typename F>
void reference_contour(int label, LabelImage lab, aarvis::imaging::ConstImageU8 m, const Rect& a,
                       int w, int h, F&& f) {
  const int kx[4] = {1, -1, 0, 0};
  const int ky[4] = {0, 0, 1, -1};
  for (int y = g_ref_miny[label]; y <= g_ref_maxy[label]; ++y) {
    for (int x = g_ref_minx[label]; x <= g_ref_maxx[label]; ++x) {
      if (lab.at(x, y) != label) continue;
      for (int d = 0; d < 4; ++d) {
        const int qx = x + kx[d];
        const int qy = y + ky[d];
        const float mx = static_cast<float>(x) + 0.5F * static_cast<float>(kx[d]);
        const float my = static_cast<float>(y) + 0.5F * static_cast<float>(ky[d]);
        const bool off_image = qx < 0 || qy < 0 || qx >= w || qy >= h;
        const bool off_area =
            !off_image && (qx < a.x || qy < a.y || qx >= a.right() || qy >= a.bottom());
        if (off_image || (!off_area && !m.empty() && m.at(qx, qy) != 0)) {
          f(mx, my, true);
        } else if (off_area || lab.at(qx, qy) != label) {
          f(mx, my, false);
        }
      }
    }
  }
}

Shape reference_shape(int label, LabelImage lab, aarvis::imaging::ConstImageU8 m, const Rect& a,
                      int w, int h) {
  Shape s;
  const int bw = g_ref_maxx[label] - g_ref_minx[label] + 1;
  const int bh = g_ref_maxy[label] - g_ref_miny[label] + 1;
  s.aspect = static_cast<float>(std::max(bw, bh)) / static_cast<float>(std::min(bw, bh));
  s.fill = static_cast<float>(g_ref_area[label]) / static_cast<float>(bw * bh);
  const double ox = static_cast<double>(g_ref_sx[label]) / g_ref_area[label];
  const double oy = static_cast<double>(g_ref_sy[label]) / g_ref_area[label];
  Eigen::Matrix3d am = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  reference_contour(label, lab, m, a, w, h, [&](float mx, float my, bool occ) {
    if (occ) {
      ++s.occluded_points;
      return;
    }
    ++s.free_points;
    const double x = static_cast<double>(mx) - ox;
    const double y = static_cast<double>(my) - oy;
    const double z = x * x + y * y;
    const Eigen::Vector3d v(x, y, 1.0);
    am += v * v.transpose();
    b -= z * v;
  });
  if (s.free_points < 8) return s;
  const Eigen::Vector3d sol = am.ldlt().solve(b);
  const double ccx = -sol(0) / 2.0;
  const double ccy = -sol(1) / 2.0;
  const double r2 = ccx * ccx + ccy * ccy - sol(2);
  if (!(r2 > 0.25) || !std::isfinite(r2)) return s;
  const double rad = std::sqrt(r2);
  const double extent = static_cast<double>(std::max(bw, bh));
  if (rad > extent || std::fabs(ccx) > extent || std::fabs(ccy) > extent) return s;
  double sq = 0.0;
  reference_contour(label, lab, m, a, w, h, [&](float mx, float my, bool occ) {
    if (occ) return;
    const double dx = static_cast<double>(mx) - ox - ccx;
    const double dy = static_cast<double>(my) - oy - ccy;
    const double e = std::sqrt(dx * dx + dy * dy) - rad;
    sq += e * e;
  });
  s.fit_ok = true;
  s.cx = static_cast<float>(ox + ccx);
  s.cy = static_cast<float>(oy + ccy);
  s.radius = static_cast<float>(rad);
  s.residual = static_cast<float>(std::sqrt(sq / s.free_points) / rad);
  const Rect disc{static_cast<int>(std::floor(s.cx - s.radius)),
                  static_cast<int>(std::floor(s.cy - s.radius)),
                  static_cast<int>(2.0F * s.radius) + 2, static_cast<int>(2.0F * s.radius) + 2};
  const Rect c = intersect(disc, a);
  int visible = 0;
  int inside = 0;
  for (int y = c.y; y < c.bottom(); ++y) {
    for (int x = c.x; x < c.right(); ++x) {
      const float dx = static_cast<float>(x) - s.cx;
      const float dy = static_cast<float>(y) - s.cy;
      if (dx * dx + dy * dy > s.radius * s.radius) continue;
      if (!m.empty() && m.at(x, y) != 0) continue;
      ++visible;
      if (lab.at(x, y) == label) ++inside;
    }
  }
  s.disc_fill = visible > 0 ? static_cast<float>(inside) / static_cast<float>(visible) : 0.0F;
  return s;
}
}  // namespace

TEST(Regions, LabelsAndShapesEqualTheReferenceOnRandomBlobs) {
  std::uint32_t seed = 5;
  const auto rnd = [&](int n) {
    seed = seed * 1664525U + 1013904223U;
    return static_cast<int>((seed >> 8) % static_cast<std::uint32_t>(n));
  };
  int shapes_checked = 0;
  int occluded_checked = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 40 + rnd(160);
    const int h = 30 + rnd(130);
    setup_images(w, h, 200);
    for (int i = 0; i < 3 + rnd(25); ++i) {  // discs, rings and specks, some over the border
      const float cx = static_cast<float>(rnd(w + 20) - 10);
      const float cy = static_cast<float>(rnd(h + 20) - 10);
      const float r = 1.0F + static_cast<float>(rnd(25));
      synth::draw_disc(g_img.view(), cx, cy, r, 10 + rnd(60));
      if (rnd(3) == 0) synth::draw_disc(g_img.view(), cx, cy, 0.5F * r, 200);
    }
    const bool masked = trial % 2 == 1;
    if (masked) {  // a probe bar and a few probe pixels
      const int bx = rnd(w);
      for (int y = h / 2; y < h; ++y)
        for (int x = bx; x < std::min(w, bx + 6); ++x) g_mask.view().at(x, y) = 1;
      for (int i = 0; i < 20; ++i) g_mask.view().at(rnd(w), rnd(h)) = 255;
    }
    const Rect area = trial % 3 == 0
                          ? g_img.view().bounds()
                          : Rect{rnd(w / 3), rnd(h / 3), w / 2 + rnd(w / 2), h / 2 + rnd(h / 2)};
    for (const int thr : {60, 38}) {
      const auto mv =
          masked ? aarvis::imaging::ConstImageU8(g_mask.view()) : aarvis::imaging::ConstImageU8{};
      const int n = g_table.label(g_img.view(), mv, area, thr, g_lab.view());
      const Rect a = g_table.area();
      const int nr = reference_label(g_img.view(), mv, a, thr);
      CHECK_FALSE(g_table.overflow());
      LONGS_EQUAL(nr, n);
      for (int y = a.y; y < a.bottom(); ++y)
        for (int x = a.x; x < a.right(); ++x)
          LONGS_EQUAL(g_ref_lab.view().at(x, y), g_lab.view().at(x, y));
      for (int i = 1; i <= n; ++i) {
        const auto& r = g_table.region(i);
        LONGS_EQUAL(g_ref_area[i], r.area);
        LONGS_EQUAL(g_ref_minx[i], r.min_x);
        LONGS_EQUAL(g_ref_maxx[i], r.max_x);
        LONGS_EQUAL(g_ref_miny[i], r.min_y);
        LONGS_EQUAL(g_ref_maxy[i], r.max_y);
        CHECK(g_ref_sx[i] == r.sum_x);
        CHECK(g_ref_sy[i] == r.sum_y);
        const Shape got = g_table.shape(i, g_lab.view(), mv);
        const Shape ref = reference_shape(i, g_lab.view(), mv, a, w, h);
        LONGS_EQUAL(ref.free_points, got.free_points);
        LONGS_EQUAL(ref.occluded_points, got.occluded_points);
        CHECK(ref.fit_ok == got.fit_ok);
        // Bit for bit: the same float and double operations in the same order.
        CHECK(std::memcmp(&ref.aspect, &got.aspect, sizeof(float)) == 0);
        CHECK(std::memcmp(&ref.fill, &got.fill, sizeof(float)) == 0);
        CHECK(std::memcmp(&ref.cx, &got.cx, sizeof(float)) == 0);
        CHECK(std::memcmp(&ref.cy, &got.cy, sizeof(float)) == 0);
        CHECK(std::memcmp(&ref.radius, &got.radius, sizeof(float)) == 0);
        CHECK(std::memcmp(&ref.residual, &got.residual, sizeof(float)) == 0);
        if (got.occluded_points > 0) {
          CHECK(std::memcmp(&ref.disc_fill, &got.disc_fill, sizeof(float)) == 0);
          ++occluded_checked;
        }
        ++shapes_checked;
      }
    }
  }
  std::printf("\nregions reference: %d shapes, %d with an occluded contour\n", shapes_checked,
              occluded_checked);
  CHECK(shapes_checked > 150);
  CHECK(occluded_checked > 50);
}

namespace {
FixedImage<std::uint16_t, 200, 160> g_lab_pixel;
RegionTable g_table_pixel;
}  // namespace

// label() follows runs of dark pixels; label_by_pixel() is the former
// per-pixel first pass. Both give the same label image, regions and
// overflow flag on random images of every density (isolated pixels, short
// and long runs, whole rows, beyond kMaxLabels), clipped areas and masks:
// the detector's results cannot change with the run labelling.
TEST(Regions, RunLabellingEqualsPixelLabelling) {
  std::uint32_t seed = 11;
  const auto rnd = [&](int n) {
    seed = seed * 1664525U + 1013904223U;
    return static_cast<int>((seed >> 8) % static_cast<std::uint32_t>(n));
  };
  int overflowed = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int kind = trial % 6;
    const int w = kind == 5 ? 200 - rnd(20) : 1 + rnd(200);  // isolated pixels: beyond the table
    const int h = kind == 5 ? 160 - rnd(20) : 1 + rnd(160);
    setup_images(w, h, 200);
    CHECK(g_lab_pixel.resize(w, h));
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        int v = 200;
        if (kind == 0) v = rnd(256);                               // noise: all run lengths
        if (kind == 1) v = rnd(100) < 3 ? 10 : 200;                // sparse specks
        if (kind == 2) v = (x + y) % 2 == 0 ? 10 : 200;            // checkerboard: diagonal links
        if (kind == 3) v = (x / 2) % 2 == 0 ? 10 : 200;            // stripes
        if (kind == 4) v = rnd(10) == 0 ? 200 : 10;                // mostly dark, long runs
        if (kind == 5) v = (x % 2 == 0 && y % 2 == 0) ? 10 : 200;  // isolated: overflow
        g_img.view().at(x, y) = static_cast<std::uint8_t>(v);
      }
    }
    const bool masked = trial % 4 == 1;
    if (masked)
      for (int i = 0; i < w * h / 20 + 1; ++i) g_mask.view().at(rnd(w), rnd(h)) = 1;
    const auto mv =
        masked ? aarvis::imaging::ConstImageU8(g_mask.view()) : aarvis::imaging::ConstImageU8{};
    const Rect area = trial % 3 == 0 || kind == 5
                          ? g_img.view().bounds()
                          : Rect{rnd(w) - 2, rnd(h) - 2, 1 + rnd(w + 4), 1 + rnd(h + 4)};
    for (const int thr : {60, 38, 256}) {
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) g_lab.view().at(x, y) = g_lab_pixel.view().at(x, y) = 7;
      const int n = g_table.label(g_img.view(), mv, area, thr, g_lab.view());
      const int np = g_table_pixel.label_by_pixel(g_img.view(), mv, area, thr, g_lab_pixel.view());
      LONGS_EQUAL(np, n);
      CHECK(g_table_pixel.overflow() == g_table.overflow());
      overflowed += g_table.overflow() ? 1 : 0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) LONGS_EQUAL(g_lab_pixel.view().at(x, y), g_lab.view().at(x, y));
      for (int i = 1; i <= n; ++i) {
        const auto& r = g_table.region(i);
        const auto& p = g_table_pixel.region(i);
        LONGS_EQUAL(p.area, r.area);
        LONGS_EQUAL(p.min_x, r.min_x);
        LONGS_EQUAL(p.max_x, r.max_x);
        LONGS_EQUAL(p.min_y, r.min_y);
        LONGS_EQUAL(p.max_y, r.max_y);
        CHECK(p.sum_x == r.sum_x);
        CHECK(p.sum_y == r.sum_y);
      }
    }
  }
  CHECK(overflowed > 0);  // the per-pixel fallback was taken too
}
