#include <CppUTest/TestHarness.h>

#include <cmath>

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
