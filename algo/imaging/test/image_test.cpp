#include <CppUTest/TestHarness.h>

#include "aarvis/imaging/image.hpp"
#include "aarvis/imaging/image_ops.hpp"
#include "alloc_guard.hpp"

using aarvis::imaging::FixedImage;
using aarvis::imaging::ImageU8;
using aarvis::imaging::Rect;

namespace {
FixedImage<std::uint8_t, 64, 48> g_a;
FixedImage<std::uint8_t, 64, 48> g_b;
}  // namespace

TEST_GROUP(Image){};

TEST(Image, FixedImageRejectsSizeBeyondCapacity) {
  CHECK(g_a.resize(64, 48));
  CHECK_FALSE(g_a.resize(65, 10));
  LONGS_EQUAL(64, g_a.width());
  CHECK_FALSE(g_a.resize(-1, 10));
}

TEST(Image, StrideIsCapacityAndSubViewAddressesPixels) {
  CHECK(g_a.resize(10, 8));
  auto v = g_a.view();
  LONGS_EQUAL(64, v.stride_bytes());
  for (int y = 0; y < v.height(); ++y)
    for (int x = 0; x < v.width(); ++x) v.at(x, y) = static_cast<std::uint8_t>(10 * y + x);
  auto s = v.sub(Rect{2, 3, 4, 4});
  LONGS_EQUAL(4, s.width());
  LONGS_EQUAL(34, s.at(2, 0));  // (4, 3)
  LONGS_EQUAL(65, s.at(3, 3));  // (5, 6)
  // A rectangle hanging over the border is clipped, one outside is empty.
  LONGS_EQUAL(3, v.sub(Rect{7, 0, 10, 2}).width());
  CHECK(v.sub(Rect{20, 20, 5, 5}).empty());
}

TEST(Image, CopyPixelsCopiesTheOverlapWithoutHeap) {
  CHECK(g_a.resize(8, 8));
  CHECK(g_b.resize(5, 6));
  g_a.fill(9);
  g_b.fill(0);
  aarvis::test::AllocGuard guard;
  const int n = aarvis::imaging::copy_pixels(g_a.view(), g_b.view());
  LONGS_EQUAL(0, guard.allocations());
  LONGS_EQUAL(30, n);
  LONGS_EQUAL(9, g_b.view().at(4, 5));
}
