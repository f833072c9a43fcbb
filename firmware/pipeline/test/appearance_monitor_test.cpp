// AppearanceMonitor: the tracked region against the template's cells.
#include "aarvis/pipeline/appearance_monitor.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using aarvis::imaging::ConstImageU8;
using aarvis::pipeline::AppearanceMonitor;
using aarvis::tracker::RoiF;

namespace {
constexpr int kW = 200;
constexpr int kH = 160;

// A drogue-like pattern: dark centre, bright ring, mid background, with a
// gain and offset.
std::vector<std::uint8_t> drogue(double cx, double cy, double r, double gain, double offset) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(kW * kH));
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double d = std::hypot(x - cx, y - cy) / r;
      const double v = d < 0.3 ? 20.0 : d < 0.6 ? 200.0 : d < 1.0 ? 120.0 + 60.0 * std::sin(8 * d) : 90.0;
      px[static_cast<std::size_t>(y * kW + x)] =
          static_cast<std::uint8_t>(std::fmin(255.0, std::fmax(0.0, gain * v + offset)));
    }
  }
  return px;
}

ConstImageU8 view(const std::vector<std::uint8_t>& px) { return ConstImageU8(px.data(), kW, kH, kW); }
}  // namespace

TEST_GROUP(AppearanceMonitor){};

TEST(AppearanceMonitor, TheSameDrogueUnderAnotherGainScoresNearOne) {
  AppearanceMonitor m;
  const auto a = drogue(100, 80, 50, 1.0, 0.0);
  m.capture(view(a), RoiF{50, 30, 100, 100}, ConstImageU8{});
  CHECK_TRUE(m.has_reference());
  const auto b = drogue(110, 75, 55, 0.6, 30.0);  // moved, 10 % larger, darker: the ROI follows
  float z = 0.0F;
  CHECK_TRUE(m.score(view(b), RoiF{55, 20, 110, 110}, ConstImageU8{}, &z));
  CHECK(z > 0.95F);
}

TEST(AppearanceMonitor, NoiseAndAFlatRegionScoreLow) {
  AppearanceMonitor m;
  const auto a = drogue(100, 80, 50, 1.0, 0.0);
  m.capture(view(a), RoiF{50, 30, 100, 100}, ConstImageU8{});
  std::vector<std::uint8_t> noise(static_cast<std::size_t>(kW * kH));
  std::uint32_t s = 12345;
  for (auto& p : noise) {
    s = s * 1664525U + 1013904223U;
    p = static_cast<std::uint8_t>(s >> 24);
  }
  float z = 1.0F;
  CHECK_TRUE(m.score(view(noise), RoiF{50, 30, 100, 100}, ConstImageU8{}, &z));
  CHECK(std::fabs(z) < 0.3F);
  const std::vector<std::uint8_t> flat(static_cast<std::size_t>(kW * kH), 128);
  CHECK_TRUE(m.score(view(flat), RoiF{50, 30, 100, 100}, ConstImageU8{}, &z));
  DOUBLES_EQUAL(0.0, z, 0.0);
}

TEST(AppearanceMonitor, TooFewVisibleCellsGiveNoScore) {
  AppearanceMonitor m;
  const auto a = drogue(100, 80, 50, 1.0, 0.0);
  float z = 0.0F;
  CHECK_FALSE(m.score(view(a), RoiF{50, 30, 100, 100}, ConstImageU8{}, &z));  // no reference
  m.capture(view(a), RoiF{50, 30, 100, 100}, ConstImageU8{});
  // The ROI almost wholly outside the image.
  CHECK_FALSE(m.score(view(a), RoiF{185, 145, 100, 100}, ConstImageU8{}, &z));
  // A probe mask over most of it.
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(kW * kH), 0);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      if (y > 40) mask[static_cast<std::size_t>(y * kW + x)] = 255;
    }
  }
  CHECK_FALSE(m.score(view(a), RoiF{50, 30, 100, 100}, view(mask), &z));
  m.clear();
  CHECK_FALSE(m.has_reference());
}
