// The sub-pixel refinement must remove the threshold boundary's inward bias on
// a dark centre inside a bright collar (the simulator's drogue: 32 -> 185),
// drop points on the probe, and the coverage must see a partial arc.
#include <cmath>

#include "aarvis/detector/detector.hpp"
#include "aarvis/detector/edge_refine.hpp"
#include "aarvis/imaging/image.hpp"
#include "alloc_guard.hpp"

#include <CppUTest/TestHarness.h>

namespace {
aarvis::imaging::FixedImage<std::uint8_t, 160, 120> g_img;
aarvis::imaging::FixedImage<std::uint8_t, 160, 120> g_mask;
aarvis::detector::ContourPoint g_pts[1024];
aarvis::detector::ContourWorkspace g_ws;  // ~2.8 MB: static

// Throat (10) inside 0.55 rc, coupling (32) to rc, collar (185) to rc + 2.6,
// canopy (130) beyond; 4x4 supersampled.
void render(float cx, float cy, float rc) {
  CHECK(g_img.resize(160, 120));
  auto v = g_img.view();
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      float acc = 0;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const float px = static_cast<float>(x) + (static_cast<float>(sx) + 0.5F) / 4.0F - 0.5F;
          const float py = static_cast<float>(y) + (static_cast<float>(sy) + 0.5F) / 4.0F - 0.5F;
          const float r = std::hypot(px - cx, py - cy);
          acc += r < 0.55F * rc ? 10.0F : r < rc ? 32.0F : r < rc + 2.6F ? 185.0F : 130.0F;
        }
      }
      v.row(y)[x] = static_cast<std::uint8_t>(std::lround(acc / 16.0F));
    }
  }
}

double mean_radius(const aarvis::detector::ContourPoint* p, int n, float cx, float cy) {
  double s = 0;
  for (int i = 0; i < n; ++i) s += std::hypot(p[i].x - cx, p[i].y - cy);
  return n > 0 ? s / n : 0.0;
}
}  // namespace

TEST_GROUP(EdgeRefine){};

TEST(EdgeRefine, RemovesTheThresholdBiasOfTheDarkCentre) {
  const float cx = 80.3F;
  const float cy = 59.7F;
  const float rc = 14.2F;  // the simulator's centre at 7.6 m
  render(cx, cy, rc);
  const int n = aarvis::detector::extract_dark_centre_contour(
      g_ws, g_img.view(), aarvis::imaging::Rect{40, 20, 80, 80}, 60, g_pts, 1024);
  CHECK(n > 50);
  const double raw = mean_radius(g_pts, n, cx, cy);
  // The thresholded boundary is inside the edge (this is what the refinement fixes).
  CHECK(raw < rc - 0.15);
  aarvis::test::AllocGuard g;
  const int k = aarvis::detector::refine_contour_subpixel(g_img.view(), cx + 0.4F, cy - 0.3F, g_pts,
                                                          n, aarvis::imaging::ConstImageU8{});
  LONGS_EQUAL(0, g.allocations());
  CHECK(k >= n * 9 / 10);
  DOUBLES_EQUAL(rc, mean_radius(g_pts, k, cx, cy), 0.06);
  for (int i = 0; i < k; ++i) DOUBLES_EQUAL(rc, std::hypot(g_pts[i].x - cx, g_pts[i].y - cy), 0.35);
  DOUBLES_EQUAL(1.0, aarvis::detector::angular_coverage(g_pts, k, cx, cy), 1e-6);
}

TEST(EdgeRefine, DropsProbePointsAndCoverageSeesThePartialArc) {
  const float cx = 80.0F;
  const float cy = 60.0F;
  const float rc = 20.0F;
  render(cx, cy, rc);
  CHECK(g_mask.resize(160, 120));
  auto m = g_mask.view();
  // Probe over the right half of the centre.
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) m.row(y)[x] = x >= 80 ? 255 : 0;
  }
  const int n = aarvis::detector::extract_dark_centre_contour(
      g_ws, g_img.view(), aarvis::imaging::Rect{30, 10, 100, 100}, 60, g_pts, 1024, g_mask.view());
  CHECK(n > 20);
  const int k =
      aarvis::detector::refine_contour_subpixel(g_img.view(), cx, cy, g_pts, n, g_mask.view());
  CHECK(k > 10);
  for (int i = 0; i < k; ++i) CHECK(g_pts[i].x < 80.0F - 0.4F);
  const float cov = aarvis::detector::angular_coverage(g_pts, k, cx, cy);
  CHECK(cov > 0.3F);
  CHECK(cov < 0.6F);
}

TEST(EdgeRefine, RefusesFlatProfilesAndBadInput) {
  CHECK(g_img.resize(160, 120));
  auto v = g_img.view();
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) v.row(y)[x] = 100;
  }
  for (int i = 0; i < 8; ++i) {
    g_pts[i] =
        aarvis::detector::ContourPoint{80.0F + 10.0F * std::cos(0.8F * static_cast<float>(i)),
                                       60.0F + 10.0F * std::sin(0.8F * static_cast<float>(i))};
  }
  LONGS_EQUAL(0, aarvis::detector::refine_contour_subpixel(g_img.view(), 80.0F, 60.0F, g_pts, 8,
                                                           aarvis::imaging::ConstImageU8{}));
  LONGS_EQUAL(0, aarvis::detector::refine_contour_subpixel(g_img.view(), NAN, 60.0F, g_pts, 8,
                                                           aarvis::imaging::ConstImageU8{}));
  DOUBLES_EQUAL(0.0, aarvis::detector::angular_coverage(g_pts, 0, 0.0F, 0.0F), 1e-9);
}
