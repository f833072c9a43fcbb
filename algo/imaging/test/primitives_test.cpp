// Tests of the shared primitives: downsampling, sampling, gradients, pyramids.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdint>

#include "aarvis/imaging/downsample.hpp"
#include "aarvis/imaging/gradient.hpp"
#include "aarvis/imaging/image.hpp"
#include "aarvis/imaging/pyramid.hpp"
#include "aarvis/imaging/sampling.hpp"
#include "alloc_guard.hpp"

using aarvis::imaging::FixedImage;
using aarvis::imaging::Rect;

namespace {
FixedImage<std::uint8_t, 96, 80> g_u8;
FixedImage<std::uint8_t, 48, 40> g_u8_half;
FixedImage<float, 96, 80> g_f;
FixedImage<float, 48, 40> g_f_half;
FixedImage<float, 24, 20> g_f_quarter;
FixedImage<float, 96, 80> g_gx;
FixedImage<float, 96, 80> g_gy;
aarvis::imaging::PyramidF<96, 80, 3> g_full;
aarvis::imaging::PyramidF<48, 48, 3> g_roi;
aarvis::imaging::MaskPyramidU8<96, 80, 3> g_mask;

std::uint8_t pattern(int x, int y) {
  return static_cast<std::uint8_t>((x * 37 + y * 91 + ((x * y) % 13) * 11) % 256);
}

void fill_pattern(int w, int h) {
  CHECK(g_u8.resize(w, h));
  auto v = g_u8.view();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) v.at(x, y) = pattern(x, y);
}
}  // namespace

TEST_GROUP(Downsample){};

TEST(Downsample, U8IsRoundedBlockMeanAndRejectsWrongSize) {
  fill_pattern(9, 7);  // odd sizes: last row and column dropped
  CHECK(g_u8_half.resize(4, 3));
  CHECK(aarvis::imaging::downsample_by_2(g_u8.view(), g_u8_half.view()));
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      const int s = pattern(2 * x, 2 * y) + pattern(2 * x + 1, 2 * y) + pattern(2 * x, 2 * y + 1) +
                    pattern(2 * x + 1, 2 * y + 1);
      LONGS_EQUAL((s + 2) / 4, g_u8_half.view().at(x, y));
    }
  CHECK(g_u8_half.resize(5, 3));
  CHECK_FALSE(aarvis::imaging::downsample_by_2(g_u8.view(), g_u8_half.view()));
  CHECK_FALSE(aarvis::imaging::downsample_by_2(aarvis::imaging::ConstImageU8{}, g_u8_half.view()));
}

TEST(Downsample, BlockMeanEqualsRepeatedFloatSteps) {
  fill_pattern(96, 80);
  CHECK(g_f.resize(96, 80));
  CHECK(g_f_half.resize(48, 40));
  CHECK(g_f_quarter.resize(24, 20));
  CHECK(aarvis::imaging::downsample_block(g_u8.view(), 0, g_f.view()));
  CHECK(aarvis::imaging::downsample_by_2(g_f.view(), g_f_half.view()));
  CHECK(aarvis::imaging::downsample_by_2(g_f_half.view(), g_f_quarter.view()));
  FixedImage<float, 24, 20> direct;
  CHECK(direct.resize(24, 20));
  aarvis::test::AllocGuard guard;
  CHECK(aarvis::imaging::downsample_block(g_u8.view(), 2, direct.view()));
  LONGS_EQUAL(0, guard.allocations());
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 24; ++x)
      DOUBLES_EQUAL(g_f_quarter.view().at(x, y), direct.view().at(x, y), 1e-4);
  CHECK_FALSE(aarvis::imaging::downsample_block(g_u8.view(), 2, g_f_half.view()));
  CHECK_FALSE(aarvis::imaging::downsample_block(g_u8.view(), 8, direct.view()));
}

TEST(Downsample, MaxFilterKeepsAnyNonzeroPixel) {
  CHECK(g_u8.resize(8, 8));
  g_u8.fill(0);
  g_u8.view().at(5, 2) = 1;
  CHECK(g_u8_half.resize(4, 4));
  CHECK(aarvis::imaging::downsample_max_by_2(g_u8.view(), g_u8_half.view()));
  LONGS_EQUAL(255, g_u8_half.view().at(2, 1));
  int nonzero = 0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) nonzero += g_u8_half.view().at(x, y) != 0 ? 1 : 0;
  LONGS_EQUAL(1, nonzero);
}

TEST_GROUP(Sampling){};

TEST(Sampling, BilinearIsExactOnAPlaneAndReportsInside) {
  CHECK(g_f.resize(10, 8));
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 10; ++x)
      g_f.view().at(x, y) = 3.0f * static_cast<float>(x) - 2.0f * static_cast<float>(y) + 5.0f;
  float v = -1.0f;
  CHECK(aarvis::imaging::sample_bilinear(g_f.view(), 2.25f, 3.5f, &v));
  DOUBLES_EQUAL(3.0 * 2.25 - 2.0 * 3.5 + 5.0, v, 1e-5);
  CHECK(aarvis::imaging::sample_bilinear(g_f.view(), 9.0f, 7.0f, &v));  // last pixel centre
  DOUBLES_EQUAL(3.0 * 9 - 2.0 * 7 + 5.0, v, 1e-5);
  CHECK_FALSE(aarvis::imaging::sample_bilinear(g_f.view(), 9.01f, 3.0f, &v));
  DOUBLES_EQUAL(0.0, v, 0.0);
  CHECK_FALSE(aarvis::imaging::sample_bilinear(g_f.view(), -0.01f, 3.0f, &v));
  CHECK_FALSE(aarvis::imaging::sample_bilinear(g_f.view(), 1.0f, std::nanf(""), &v));
}

TEST(Sampling, U8BilinearAndNearest) {
  CHECK(g_u8.resize(4, 4));
  g_u8.fill(0);
  g_u8.view().at(1, 1) = 100;
  g_u8.view().at(2, 1) = 200;
  float v = 0.0f;
  CHECK(aarvis::imaging::sample_bilinear(g_u8.view(), 1.5f, 1.0f, &v));
  DOUBLES_EQUAL(150.0, v, 1e-4);
  std::uint8_t m = 0;
  CHECK(aarvis::imaging::sample_nearest(g_u8.view(), 1.6f, 0.6f, &m));
  LONGS_EQUAL(200, m);
  CHECK_FALSE(aarvis::imaging::sample_nearest(g_u8.view(), 3.6f, 0.0f, &m));
}

TEST_GROUP(Gradient){};

TEST(Gradient, RampGivesConstantGradientIncludingBorders) {
  CHECK(g_f.resize(12, 9));
  CHECK(g_gx.resize(12, 9));
  CHECK(g_gy.resize(12, 9));
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 12; ++x)
      g_f.view().at(x, y) = 4.0f * static_cast<float>(x) + 1.5f * static_cast<float>(y);
  CHECK(aarvis::imaging::gradient_central(g_f.view(), g_gx.view(), g_gy.view()));
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 12; ++x) {
      DOUBLES_EQUAL(4.0, g_gx.view().at(x, y), 1e-5);
      DOUBLES_EQUAL(1.5, g_gy.view().at(x, y), 1e-5);
    }
  CHECK(g_gy.resize(11, 9));
  CHECK_FALSE(aarvis::imaging::gradient_central(g_f.view(), g_gx.view(), g_gy.view()));
}

TEST_GROUP(Pyramid){};

TEST(Pyramid, RoiPyramidMatchesTheFullPyramidAtAlignedOrigin) {
  fill_pattern(96, 80);
  CHECK(g_full.build(g_u8.view(), Rect{0, 0, 96, 80}, 0, 3));
  LONGS_EQUAL(3, g_full.levels());
  LONGS_EQUAL(24, g_full.level(2).width());
  aarvis::test::AllocGuard guard;
  // Origin 13,10 is moved down to the 4-pixel grid: 12,8.
  CHECK(g_roi.build(g_u8.view(), Rect{13, 10, 30, 30}, 0, 3));
  LONGS_EQUAL(0, guard.allocations());
  LONGS_EQUAL(12, g_roi.region().x);
  LONGS_EQUAL(8, g_roi.region().y);
  CHECK(g_roi.region().right() >= 43);
  for (int j = 0; j < 3; ++j) {
    const auto r = g_roi.level(j);
    const auto f = g_full.level(j);
    const int ox = g_roi.origin_x(j);
    const int oy = g_roi.origin_y(j);
    for (int y = 0; y < r.height(); ++y)
      for (int x = 0; x < r.width(); ++x) DOUBLES_EQUAL(f.at(x + ox, y + oy), r.at(x, y), 1e-4);
  }
}

TEST(Pyramid, BaseLevelAndCapacityLimits) {
  fill_pattern(96, 80);
  // Base level 1: level 0 of the pyramid is the 2x2 block mean.
  CHECK(g_roi.build(g_u8.view(), Rect{0, 0, 96, 80}, 1, 2));
  LONGS_EQUAL(48, g_roi.level(0).width());
  LONGS_EQUAL(40, g_roi.level(0).height());
  const double expect = (pattern(10, 6) + pattern(11, 6) + pattern(10, 7) + pattern(11, 7)) / 4.0;
  DOUBLES_EQUAL(expect, g_roi.level(0).at(5, 3), 1e-4);
  // Base 0 over the whole 96x80 frame exceeds 48x48: shrunk around the centre.
  CHECK(g_roi.build(g_u8.view(), Rect{0, 0, 96, 80}, 0, 3));
  CHECK(g_roi.level(0).width() <= 48);
  CHECK(g_roi.region().x > 0);
  CHECK_FALSE(g_roi.build(g_u8.view(), Rect{200, 0, 10, 10}, 0, 3));
  LONGS_EQUAL(0, g_roi.levels());
  CHECK_FALSE(g_roi.build(g_u8.view(), Rect{0, 0, 3, 3}, 0, 3));  // too small for 3 levels
}

TEST(Pyramid, MaskPyramidIsConservative) {
  CHECK(g_u8.resize(96, 80));
  g_u8.fill(0);
  g_u8.view().at(50, 41) = 7;
  CHECK(g_mask.build(g_u8.view(), 3));
  LONGS_EQUAL(255, g_mask.level(0).at(50, 41));
  LONGS_EQUAL(255, g_mask.level(2).at(12, 10));
  LONGS_EQUAL(0, g_mask.level(2).at(11, 10));
}

TEST(Downsample, SmoothFilterKeepsRampsAndConstantsAndTheHalvingGeometry) {
  CHECK(g_f.resize(20, 16));
  CHECK(g_f_half.resize(10, 8));
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 20; ++x)
      g_f.view().at(x, y) = 2.0f * static_cast<float>(x) + 0.5f * static_cast<float>(y) + 7.0f;
  CHECK(aarvis::imaging::downsample_by_2_smooth(g_f.view(), g_f_half.view()));
  // Interior: dst pixel x is centred on src x = 2x + 0.5 (pixel-centre coords).
  for (int y = 1; y < 7; ++y)
    for (int x = 1; x < 9; ++x)
      DOUBLES_EQUAL(2.0 * (2 * x + 0.5) + 0.5 * (2 * y + 0.5) + 7.0, g_f_half.view().at(x, y),
                    1e-4);
  g_f.fill(42.0f);
  CHECK(aarvis::imaging::downsample_by_2_smooth(g_f.view(), g_f_half.view()));
  DOUBLES_EQUAL(42.0, g_f_half.view().at(0, 0), 1e-5);
  DOUBLES_EQUAL(42.0, g_f_half.view().at(9, 7), 1e-5);
  CHECK(g_f_half.resize(9, 8));
  CHECK_FALSE(aarvis::imaging::downsample_by_2_smooth(g_f.view(), g_f_half.view()));
}
