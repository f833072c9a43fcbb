#include <CppUTest/TestHarness.h>

#include <cstdint>

#include "aarvis/imaging/image.hpp"
#include "aarvis/imaging/sobel.hpp"
#include "alloc_guard.hpp"

using aarvis::imaging::FixedImage;
using aarvis::imaging::sobel_magnitude;

namespace {
FixedImage<std::uint8_t, 64, 48> g_src;
FixedImage<std::uint8_t, 64, 48> g_dst;

// Reference Sobel with clamped coordinates, straight from the definition.
int reference(int x, int y) {
  const auto v = g_src.view();
  auto px = [&](int xx, int yy) {
    xx = xx < 0 ? 0 : (xx >= v.width() ? v.width() - 1 : xx);
    yy = yy < 0 ? 0 : (yy >= v.height() ? v.height() - 1 : yy);
    return static_cast<int>(v.at(xx, yy));
  };
  const int gx = px(x + 1, y - 1) + 2 * px(x + 1, y) + px(x + 1, y + 1) - px(x - 1, y - 1) -
                 2 * px(x - 1, y) - px(x - 1, y + 1);
  const int gy = px(x - 1, y + 1) + 2 * px(x, y + 1) + px(x + 1, y + 1) - px(x - 1, y - 1) -
                 2 * px(x, y - 1) - px(x + 1, y - 1);
  const int m = ((gx < 0 ? -gx : gx) + (gy < 0 ? -gy : gy) + 2) / 4;
  return m > 255 ? 255 : m;
}
}  // namespace

TEST_GROUP(Sobel){};

TEST(Sobel, UniformImageHasNoEdgesIncludingBorders) {
  CHECK(g_src.resize(20, 10));
  CHECK(g_dst.resize(20, 10));
  g_src.fill(200);
  g_dst.fill(7);
  CHECK(sobel_magnitude(g_src.view(), g_dst.view()));
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) LONGS_EQUAL(0, g_dst.view().at(x, y));
}

TEST(Sobel, VerticalStepGivesScaledResponseOnTwoColumns) {
  CHECK(g_src.resize(16, 8));
  CHECK(g_dst.resize(16, 8));
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x) g_src.view().at(x, y) = x < 8 ? 10 : 74;  // step of 64
  CHECK(sobel_magnitude(g_src.view(), g_dst.view()));
  // |gx| = 4 * 64 on both sides of the step, / 4 = 64; zero elsewhere.
  LONGS_EQUAL(64, g_dst.view().at(7, 3));
  LONGS_EQUAL(64, g_dst.view().at(8, 0));  // top row, replicated border
  LONGS_EQUAL(0, g_dst.view().at(5, 3));
  LONGS_EQUAL(0, g_dst.view().at(15, 7));
}

TEST(Sobel, MatchesReferenceOnPseudoRandomImageAndSaturates) {
  CHECK(g_src.resize(37, 23));
  CHECK(g_dst.resize(37, 23));
  std::uint32_t s = 12345;
  for (int y = 0; y < 23; ++y)
    for (int x = 0; x < 37; ++x) {
      s = s * 1664525U + 1013904223U;
      g_src.view().at(x, y) = static_cast<std::uint8_t>(s >> 24);
    }
  aarvis::test::AllocGuard guard;
  CHECK(sobel_magnitude(g_src.view(), g_dst.view()));
  LONGS_EQUAL(0, guard.allocations());
  for (int y = 0; y < 23; ++y)
    for (int x = 0; x < 37; ++x) LONGS_EQUAL(reference(x, y), g_dst.view().at(x, y));
}

TEST(Sobel, FullContrastDiagonalStepSaturates) {
  CHECK(g_src.resize(8, 8));
  CHECK(g_dst.resize(8, 8));
  // Bright only where x + y > 7: at (4, 4) both |gx| and |gy| are large.
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) g_src.view().at(x, y) = x + y > 7 ? 255 : 0;
  CHECK(sobel_magnitude(g_src.view(), g_dst.view()));
  LONGS_EQUAL(255, g_dst.view().at(4, 4));
  LONGS_EQUAL(reference(4, 4), 255);
}

TEST(Sobel, RejectsSizeMismatchAndEmptyInput) {
  CHECK(g_src.resize(16, 8));
  CHECK(g_dst.resize(15, 8));
  CHECK_FALSE(sobel_magnitude(g_src.view(), g_dst.view()));
  CHECK_FALSE(sobel_magnitude(aarvis::imaging::ConstImageU8{}, g_dst.view()));
}
