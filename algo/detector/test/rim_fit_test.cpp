// The rim fit must find the drogue's outer edge to sub-pixel accuracy, skip
// masked rays, and refuse when there is no edge.
#include <cmath>

#include "aarvis/detector/rim_fit.hpp"
#include "aarvis/imaging/image.hpp"
#include "alloc_guard.hpp"

#include <CppUTest/TestHarness.h>

namespace {
aarvis::imaging::FixedImage<std::uint8_t, 320, 240> g_img;
aarvis::imaging::FixedImage<std::uint8_t, 320, 240> g_mask;

// Dark centre (r < rc), canopy grey, bright rim ring up to r_outer, then a
// background, anti-aliased by 4x4 supersampling.
void render(float cx, float cy, float rc, float r_outer, int background) {
  CHECK(g_img.resize(320, 240));
  auto v = g_img.view();
  for (int y = 0; y < 240; ++y) {
    for (int x = 0; x < 320; ++x) {
      float acc = 0;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const float px = static_cast<float>(x) + (static_cast<float>(sx) + 0.5F) / 4.0F - 0.5F;
          const float py = static_cast<float>(y) + (static_cast<float>(sy) + 0.5F) / 4.0F - 0.5F;
          const float r = std::hypot(px - cx, py - cy);
          acc += r < rc                ? 15.0F
                 : r < 0.85F * r_outer ? 110.0F
                 : r < r_outer         ? 200.0F
                                       : static_cast<float>(background);
        }
      }
      v.at(x, y) = static_cast<std::uint8_t>(std::lround(acc / 16.0F));
    }
  }
}
}  // namespace

TEST_GROUP(RimFit){};

TEST(RimFit, FindsTheOuterEdgeToSubPixel) {
  for (const int bg : {40, 235}) {  // dark tanker underside, bright sky
    render(151.3F, 118.7F, 14.0F, 61.4F, bg);
    aarvis::test::AllocGuard guard;
    const auto fit = aarvis::detector::fit_rim_radius(g_img.view(), 151.3F, 118.7F, 55.0F, {});
    LONGS_EQUAL(0, guard.allocations());
    CHECK(fit.ok);
    DOUBLES_EQUAL(61.4, fit.radius, 0.3);
    LONGS_EQUAL(aarvis::detector::kRimRays, fit.rays_used);
  }
}

TEST(RimFit, SkipsRaysUnderTheProbeMask) {
  render(160.0F, 120.0F, 12.0F, 50.0F, 60);
  CHECK(g_mask.resize(320, 240));
  g_mask.fill(0);
  auto m = g_mask.view();
  for (int y = 120; y < 240; ++y)
    for (int x = 150; x < 175; ++x) m.at(x, y) = 255;
  // Paint the "probe" into the image too: a bright bar that would look like
  // an edge if the masked rays were used.
  auto v = g_img.view();
  for (int y = 120; y < 240; ++y)
    for (int x = 150; x < 175; ++x) v.at(x, y) = 250;
  const auto fit =
      aarvis::detector::fit_rim_radius(g_img.view(), 160.0F, 120.0F, 45.0F, g_mask.view());
  CHECK(fit.ok);
  CHECK(fit.rays_used < aarvis::detector::kRimRays);
  DOUBLES_EQUAL(50.0, fit.radius, 0.3);
}

TEST(RimFit, NoEdgeOrBadInputGivesNoAnswer) {
  CHECK(g_img.resize(320, 240));
  g_img.fill(128);
  CHECK_FALSE(aarvis::detector::fit_rim_radius(g_img.view(), 160.0F, 120.0F, 40.0F, {}).ok);
  CHECK_FALSE(aarvis::detector::fit_rim_radius(g_img.view(), NAN, 120.0F, 40.0F, {}).ok);
  CHECK_FALSE(aarvis::detector::fit_rim_radius(g_img.view(), 160.0F, 120.0F, 0.0F, {}).ok);
  // Centre near the border: most rays leave the image.
  render(5.0F, 5.0F, 3.0F, 30.0F, 60);
  CHECK_FALSE(aarvis::detector::fit_rim_radius(g_img.view(), 5.0F, 5.0F, 28.0F, {}).ok);
}
