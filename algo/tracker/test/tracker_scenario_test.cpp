// Scenario tests of the tracker at 640x480 (host-release only, label scenario).
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdint>

#include "aarvis/imaging/image.hpp"
#include "aarvis/tracker/tracker.hpp"
#include "alloc_guard.hpp"
#include "drogue_render.hpp"

using aarvis::imaging::FixedImage;
using aarvis::tracker::InitStatus;
using aarvis::tracker::RoiF;
using aarvis::tracker::Tracker;
using aarvis::tracker::TrackerConfig;
using aarvis::tracker::TrackResult;
using aarvis::tracker::test::Scene;

namespace {
FixedImage<std::uint8_t, 640, 480> g_frame;
Tracker g_tracker{TrackerConfig{}};

RoiF box(const Scene& s) {
  const auto b = aarvis::tracker::test::drogue_box(s);
  return RoiF{b.x, b.y, b.w, b.h};
}
}  // namespace

TEST_GROUP(TrackerScenario){};

TEST(TrackerScenario, ApproachFromSmallToFullFrameDrogueAcrossTemplateCaps) {
  // The drogue grows from 100 px to ~860 px (the approach). The tracker is
  // re-initialised whenever it reports a loss (as the firmware would, from
  // detection; here from the truth) and every 60 frames (template refresh).
  // The base level must rise with the size (template cap) and every valid
  // ROI must be accurate relative to the drogue size.
  CHECK(g_frame.resize(640, 480));
  Scene s;
  s.cx = 320;
  s.cy = 240;
  s.radius = 50;
  int max_base = 0;
  int valid = 0;
  aarvis::tracker::test::render(s, g_frame.view());
  LONGS_EQUAL(static_cast<int>(InitStatus::Ok),
              static_cast<int>(g_tracker.init(g_frame.view(), box(s))));
  int lost = 0;
  for (int k = 1; k <= 480; ++k) {
    s.radius = 50.0 * std::pow(1.0045, k);  // x8.6; the width grows < 5 px per frame
    s.cx = 320.0 + 6.0 * std::sin(0.1 * k);
    s.cy = 240.0 + 4.0 * std::cos(0.13 * k);
    aarvis::tracker::test::render(s, g_frame.view());
    const TrackResult r = g_tracker.step(g_frame.view());
    lost += r.lost ? 1 : 0;
    if (!r.lost) {
      ++valid;
      const double ex = static_cast<double>(r.roi.x + 0.5f * r.roi.width) - s.cx;
      const double ey = static_cast<double>(r.roi.y + 0.5f * r.roi.height) - s.cy;
      CHECK(std::hypot(ex, ey) < 0.01 * s.radius + 0.1);
      CHECK(std::fabs(static_cast<double>(r.roi.width) - 2.0 * s.radius) < 0.01 * s.radius + 0.2);
    }
    if (r.lost || k % 60 == 0) {
      if (g_tracker.init(g_frame.view(), box(s)) == InitStatus::Ok &&
          g_tracker.base_log2() > max_base)
        max_base = g_tracker.base_log2();
    }
  }
  CHECK(max_base >= 2);  // a 450+ px radius drogue is tracked from 1/4 resolution or coarser
  CHECK(valid > 200);    // most frames tracked
}

TEST(TrackerScenario, ThreeHundredPixelDrogueConvergesAtHalfResolutionBase) {
  CHECK(g_frame.resize(640, 480));
  Scene s;
  s.cx = 320.4;
  s.cy = 241.3;
  s.radius = 150;
  aarvis::tracker::test::render(s, g_frame.view());
  LONGS_EQUAL(static_cast<int>(InitStatus::Ok),
              static_cast<int>(g_tracker.init(g_frame.view(), box(s))));
  LONGS_EQUAL(1, g_tracker.base_log2());
  s.cx += 3.3;
  s.cy -= 2.1;
  s.radius *= 1.015;
  aarvis::tracker::test::render(s, g_frame.view());
  aarvis::test::AllocGuard guard;
  const TrackResult r = g_tracker.step(g_frame.view());
  LONGS_EQUAL(0, guard.allocations());
  CHECK_FALSE(r.lost);
  DOUBLES_EQUAL(3.3, r.p[1], 0.05);
  DOUBLES_EQUAL(-2.1, r.p[2], 0.05);
  DOUBLES_EQUAL(0.015, r.p[0], 0.001);
}
