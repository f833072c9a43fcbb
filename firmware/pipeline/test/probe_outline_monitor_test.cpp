// ProbeOutlineMonitor: the probe's outline against where it was learned.
#include "aarvis/pipeline/probe_outline_monitor.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using aarvis::imaging::ConstImageU8;
using aarvis::pipeline::ProbeOutline;
using aarvis::pipeline::ProbeOutlineMonitor;
using aarvis::pipeline::ProbeZoomCheck;

namespace {
constexpr int kW = 200;
constexpr int kH = 160;
using Pixels = std::vector<std::uint8_t>;

// The probe's shape: a capsule whose tip is at the image centre, or (for
// the zoom) a sector of the image centre whose sides are lines through it
// and whose tip is an arc 60 px out: the simulator's probe points at the
// centre the same way, its sides on lines through it. A plain sector has
// no pattern inside its outline (nothing to tell a zoom by).
enum class Shape { Capsule, Sector, PlainSector };
// Distance of (x, y) to the capsule's axis: a segment from the bottom edge
// (150, 170) up and left to its tip (100, 80).
double axis_distance(double x, double y) {
  const double ax = 150.0;
  const double ay = 170.0;
  const double bx = 100.0;
  const double by = 80.0;
  const double vx = bx - ax;
  const double vy = by - ay;
  double t = ((x - ax) * vx + (y - ay) * vy) / (vx * vx + vy * vy);
  t = std::fmax(0.0, std::fmin(1.0, t));
  return std::hypot(x - (ax + t * vx), y - (ay + t * vy));
}

// How far (x, y) lies inside the probe (px; negative outside).
double inside(double x, double y, Shape shape) {
  if (shape == Shape::Capsule) return 20.0 - axis_distance(x, y);
  const double cx = 0.5 * (kW - 1);
  const double cy = 0.5 * (kH - 1);
  const double r = std::hypot(x - cx, y - cy);
  const double angle = std::atan2(y - cy, x - cx) - std::atan2(1.0, 1.3);  // towards bottom right
  return std::fmin(r - 60.0, r * (0.3 - std::fabs(angle)));
}

// How far (x, y) lies behind the sector's tip (px; the arc 60 px out).
double behind_tip(double x, double y) {
  return std::hypot(x - 0.5 * (kW - 1), y - 0.5 * (kH - 1)) - 60.0;
}

// The probe's mask, `grow` pixels wider than the probe (a loose mask).
Pixels mask(double grow = 0.0, Shape shape = Shape::Capsule) {
  Pixels m(static_cast<std::size_t>(kW * kH));
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      m[static_cast<std::size_t>(y * kW + x)] = inside(x, y, shape) >= -grow ? 255 : 0;
    }
  }
  return m;
}

// A frame: a textured background, the probe brighter (shaded), noise, a
// gain; the scene seen through an image shifted by (sx, sy), or mirrored,
// or zoomed by 1 + zoom about the image centre.
Pixels frame(std::uint32_t seed, double gain, double sx = 0.0, double sy = 0.0,
             bool mirror = false, double zoom = 0.0, Shape shape = Shape::Capsule) {
  Pixels px(static_cast<std::size_t>(kW * kH));
  std::uint32_t s = seed;
  const double cx = 0.5 * (kW - 1);
  const double cy = 0.5 * (kH - 1);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      // Where this pixel looks in the scene.
      const double wx = cx + ((mirror ? kW - 1 - x : x) - cx) / (1.0 + zoom) - sx;
      const double wy = cy + (y - cy) / (1.0 + zoom) - sy;
      const double d = inside(wx, wy, shape);
      double v = 70.0 + 25.0 * std::sin(wx * 0.11) * std::cos(wy * 0.07);
      if (d >= 0.0) v = 160.0 + 1.5 * std::fmin(d, 20.0);
      // A nozzle's ring: a dark band 4-8 px behind the tip.
      const double t = behind_tip(wx, wy);
      if (shape == Shape::Sector && d >= 0.0 && t >= 4.0 && t < 8.0) v -= 50.0;
      if (shape == Shape::PlainSector && d >= 0.0) v = 175.0;
      s = s * 1664525U + 1013904223U;
      v = gain * v + static_cast<double>(s >> 29) - 3.5;  // +-4 grey levels of noise
      px[static_cast<std::size_t>(y * kW + x)] =
          static_cast<std::uint8_t>(std::fmin(255.0, std::fmax(0.0, v)));
    }
  }
  return px;
}

ConstImageU8 view(const Pixels& px) { return ConstImageU8(px.data(), kW, kH, kW); }

// Learning frames: Learning until the window is full, then InPlace.
void learn(ProbeOutlineMonitor& m, double sx = 0.0, Shape shape = Shape::Capsule) {
  for (int k = 0; k < ProbeOutlineMonitor::kLearnFrames; ++k) {
    const Pixels f =
        frame(100U + static_cast<std::uint32_t>(k), 0.9 + 0.02 * k, sx, 0.0, false, 0.0, shape);
    const ProbeOutline s = m.observe(view(f));
    if (k + 1 < ProbeOutlineMonitor::kLearnFrames) CHECK_TRUE(s == ProbeOutline::Learning);
  }
}
}  // namespace

TEST_GROUP(ProbeOutlineMonitor){};

TEST(ProbeOutlineMonitor, TheProbeInPlaceUnderNoiseAndAnotherGainIsInPlace) {
  const Pixels mk = mask();
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  CHECK_TRUE(m.state() == ProbeOutline::Learning);  // power-up: not verified yet
  CHECK(m.points() >= ProbeOutlineMonitor::kMinPoints);
  learn(m);
  CHECK_TRUE(m.state() == ProbeOutline::InPlace);
  CHECK_FALSE(m.accepted_after_refusals());  // nothing was refused before it
  CHECK(m.learned_points() >= m.points() * 3 / 4);
  for (std::uint32_t k = 0; k < 20; ++k) {
    const Pixels f = frame(500U + k, 0.7 + 0.03 * k);
    CHECK_TRUE(m.observe(view(f)) == ProbeOutline::InPlace);
    CHECK(m.last_share() > 0.9F);
  }
  LONGS_EQUAL(0, m.moved_frames());
}

TEST(ProbeOutlineMonitor, AShiftedOrMirroredImageHasMoved) {
  const Pixels mk = mask();
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn(m);
  // Across the probe's long sides (2.6 and 3.6 px), a raster one row down
  // and 40 px on, mirrored. (A shift along the probe's axis moves its sides
  // along themselves: only the tip sees it, too few points to judge by.)
  CHECK_TRUE(m.observe(view(frame(7, 1.0, 3.0, 0.0))) == ProbeOutline::Moved);
  CHECK_TRUE(m.observe(view(frame(8, 1.0, -3.0, 2.0))) == ProbeOutline::Moved);
  CHECK_TRUE(m.observe(view(frame(9, 1.0, 0.0, 1.0))) == ProbeOutline::InPlace);  // within a pixel
  CHECK_TRUE(m.observe(view(frame(10, 1.0, 40.0, 1.0))) == ProbeOutline::Moved);
  const ProbeOutline mirrored = m.observe(view(frame(11, 1.0, 0.0, 0.0, true)));
  CHECK_TRUE(mirrored == ProbeOutline::Moved);
  CHECK_TRUE(m.observe(view(frame(12, 1.0))) == ProbeOutline::InPlace);  // and back
  LONGS_EQUAL(4, m.moved_frames());
}

TEST(ProbeOutlineMonitor, ALooseMaskLearnsItsOffset) {
  const Pixels mk = mask(3.0);  // drawn 3 px wider than the probe
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn(m);
  CHECK(m.learned_points() >= m.points() * 3 / 4);
  CHECK_TRUE(m.observe(view(frame(20, 1.0))) == ProbeOutline::InPlace);
  CHECK_TRUE(m.observe(view(frame(21, 1.0, 3.0, 0.0))) == ProbeOutline::Moved);
}

TEST(ProbeOutlineMonitor, NoMaskNoContrastOrSwitchedOffIsOff) {
  ProbeOutlineMonitor none;
  none.configure(ConstImageU8{});
  LONGS_EQUAL(0, none.points());
  const Pixels f = frame(1, 1.0);
  CHECK_TRUE(none.observe(view(f)) == ProbeOutline::Off);
  const Pixels mk = mask();
  ProbeOutlineMonitor off;
  off.configure(view(mk), false);
  CHECK_TRUE(off.observe(view(f)) == ProbeOutline::Off);
  // A probe of the background's grey: no edge at the outline in a whole
  // window, so nothing to check by (not a refusal of every frame).
  ProbeOutlineMonitor flat_start;
  flat_start.configure(view(mk));
  const Pixels flat(static_cast<std::size_t>(kW * kH), 120);
  for (int k = 0; k < ProbeOutlineMonitor::kLearnFrames; ++k) (void)flat_start.observe(view(flat));
  CHECK_TRUE(flat_start.state() == ProbeOutline::Off);
}

TEST(ProbeOutlineMonitor, AFrameWithoutTheProbeHasMovedOneOfAnotherSizeIsUnmonitored) {
  const Pixels mk = mask();
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn(m);
  // A blank mid-grey buffer: neither black nor saturated, but no probe.
  const Pixels flat(static_cast<std::size_t>(kW * kH), 120);
  CHECK_TRUE(m.observe(view(flat)) == ProbeOutline::Moved);
  // Shifted far: the probe's sides left their windows, which see only the
  // background (few edges, so only the absent-outline rule can see it).
  CHECK_TRUE(m.observe(view(frame(31, 1.0, 40.0, 0.0))) == ProbeOutline::Moved);
  CHECK(m.last_edges() < m.learned_points() / 2);
  const Pixels small(static_cast<std::size_t>(100 * 80), 120);
  CHECK_TRUE(m.observe(ConstImageU8(small.data(), 100, 80, 100)) == ProbeOutline::Unmonitored);
  CHECK_TRUE(m.observe(view(frame(30, 1.0))) == ProbeOutline::InPlace);
}

TEST(ProbeOutlineMonitor, EdgesThatDoNotHoldStillAtPowerUpKeepItLearningThenOff) {
  const Pixels mk = mask();
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  // Every frame shifted differently: no offset wins a point's vote.
  const int frames = ProbeOutlineMonitor::kLearnFrames * ProbeOutlineMonitor::kMaxLearnWindows;
  for (int k = 0; k < frames; ++k) {
    CHECK_TRUE(m.state() == ProbeOutline::Learning);
    (void)m.observe(view(frame(40U + static_cast<std::uint32_t>(k), 1.0, 4.0 * (k % 4) - 6.0)));
  }
  CHECK_TRUE(m.state() == ProbeOutline::Off);
}

TEST(ProbeOutlineMonitor, AStartOnAShiftedImageIsNotLearned) {
  const Pixels mk = mask();
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn(m, 7.0);  // power-up on an image 7 px off: the offsets do not fit the mask
  CHECK_TRUE(m.state() == ProbeOutline::Learning);
  CHECK(m.mask_shift_px() > ProbeOutlineMonitor::kMaxMaskShift);
  learn(m);  // the image is right from now on
  CHECK_TRUE(m.state() == ProbeOutline::InPlace);
  CHECK(m.mask_shift_px() < 1.0F);
  CHECK_TRUE(m.accepted_after_refusals());  // the refused window's track is suspect
  CHECK_TRUE(m.observe(view(frame(300, 1.0, 7.0))) == ProbeOutline::Moved);
  CHECK_FALSE(m.accepted_after_refusals());
}

TEST(ProbeOutlineMonitor, ALongRunOfMovedFramesIsLearnedAgainOnlyWithinTheMasksTolerance) {
  const Pixels mk = mask();
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn(m);
  // 2.5 px off (a camera that settled on its mount): refused for
  // kRelearnAfter frames in a row, then learned again (within kMaxMaskShift).
  std::uint32_t k = 0;
  for (; k + 1 < ProbeOutlineMonitor::kRelearnAfter; ++k) {
    CHECK_TRUE(m.observe(view(frame(400U + k, 1.0, 2.5))) == ProbeOutline::Moved);
  }
  CHECK_TRUE(m.observe(view(frame(400U + k, 1.0, 2.5))) == ProbeOutline::Learning);
  LONGS_EQUAL(1, m.relearns());
  learn(m, 2.5);
  CHECK_TRUE(m.observe(view(frame(900, 1.0, 2.5))) == ProbeOutline::InPlace);
  // 7 px off for as long: refused, learned again, and the new reference does
  // not fit the mask, so the frames stay refused (never Off).
  for (k = 0; k < ProbeOutlineMonitor::kRelearnAfter + 8 * ProbeOutlineMonitor::kLearnFrames;
       ++k) {
    const ProbeOutline s = m.observe(view(frame(1000U + k, 1.0, 7.0)));
    CHECK_TRUE(s == ProbeOutline::Moved || s == ProbeOutline::Learning);
  }
  CHECK_TRUE(m.state() == ProbeOutline::Learning);
}

namespace {
// Learns the outline, then the zoom check's profiles (kLearnFrames clean
// frames checked after the reference).
void learn_with_zoom(ProbeOutlineMonitor& m, Shape shape) {
  learn(m, 0.0, shape);
  CHECK_TRUE(m.state() == ProbeOutline::InPlace);
  for (int k = 0; k < ProbeZoomCheck::kLearnFrames; ++k) {
    CHECK_TRUE(m.zoom_check().learning());
    const Pixels f = frame(500U + static_cast<std::uint32_t>(k), 1.0, 0.0, 0.0, false, 0.0, shape);
    CHECK_TRUE(m.observe(view(f)) == ProbeOutline::InPlace);
  }
  CHECK_FALSE(m.zoom_check().learning());
}
}  // namespace

// A zoom about the image centre moves a probe that points at the centre
// along its own sides: only the tip moves off its place, so the share in
// place stays high. The probe's pattern inside its outline shows the zoom.
TEST(ProbeOutlineMonitor, AZoomAboutTheImageCentreHasMovedThoughItsSidesStayInPlace) {
  const Pixels mk = mask(0.0, Shape::Sector);
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn_with_zoom(m, Shape::Sector);
  CHECK(m.zoom_check().points() >= ProbeZoomCheck::kMinPoints);
  for (std::uint32_t k = 0; k < 5; ++k) {  // clean, under another gain: no zoom
    CHECK_TRUE(m.observe(view(frame(600U + k, 0.85, 0.0, 0.0, false, 0.0, Shape::Sector))) ==
               ProbeOutline::InPlace);
    CHECK(m.last_zoom_score() < ProbeZoomCheck::kMinScore);
  }
  const ProbeOutline zoomed =
      m.observe(view(frame(610, 1.0, 0.0, 0.0, false, 0.08, Shape::Sector)));
  CHECK(m.last_share() >= ProbeOutlineMonitor::kMinShare);  // the share alone passes it
  CHECK_TRUE(zoomed == ProbeOutline::Moved);
  // Its size, not its sign: a zoom in uncovers the background at the tip,
  // which a zoom out's profile may fit (the header says so).
  CHECK(std::fabs(m.last_zoom()) >= 0.04F);
  CHECK(m.last_zoom_score() >= ProbeZoomCheck::kMinScore);
  CHECK_TRUE(m.observe(view(frame(614, 1.0, 0.0, 0.0, false, 0.0, Shape::Sector))) ==
             ProbeOutline::InPlace);  // set back: in place at once
  const ProbeOutline out = m.observe(view(frame(611, 1.0, 0.0, 0.0, false, -0.08, Shape::Sector)));
  CHECK_TRUE(out == ProbeOutline::Moved);  // zoomed out: the sides move inward
  CHECK(std::fabs(m.last_zoom()) >= 0.04F);
  // A zoom that moves no point kMinShift steps is not seen.
  CHECK_TRUE(m.observe(view(frame(612, 1.0, 0.0, 0.0, false, 0.005, Shape::Sector))) ==
             ProbeOutline::InPlace);
}

// The check compares only what lies inside the probe's outline: an edge
// just outside the tip where a zoom would put the tip's edge (the drogue's
// rim or hub behind the probe) does not pose as one. A probe with no
// pattern inside its outline cannot show a zoom at all: it stays unseen
// (docs/integrity.md says so).
TEST(ProbeOutlineMonitor, OnlyTheProbesOwnPatternCanShowAZoom) {
  const Pixels mk = mask(0.0, Shape::Sector);
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn_with_zoom(m, Shape::Sector);
  // A bright arc 3-6 px outside the tip, 61 px from the centre: a zoom out
  // of 5-10 % would bring the tip's edge there.
  Pixels f = frame(620, 1.0, 0.0, 0.0, false, 0.0, Shape::Sector);
  const double cx = 0.5 * (kW - 1);
  const double cy = 0.5 * (kH - 1);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double r = std::hypot(x - cx, y - cy);
      if (r >= 54.0 && r < 57.0) f[static_cast<std::size_t>(y * kW + x)] = 250;
    }
  }
  CHECK_TRUE(m.observe(view(f)) == ProbeOutline::InPlace);
  CHECK(m.last_zoom_score() < ProbeZoomCheck::kMinScore);

  const Pixels plain_mask = mask(0.0, Shape::PlainSector);
  ProbeOutlineMonitor plain;
  plain.configure(view(plain_mask));
  learn_with_zoom(plain, Shape::PlainSector);
  CHECK_TRUE(plain.observe(view(frame(630, 1.0, 0.0, 0.0, false, 0.08, Shape::PlainSector))) ==
             ProbeOutline::InPlace);
  CHECK(plain.last_zoom_score() < ProbeZoomCheck::kMinScore);
}

// A zoom held past kRelearnAfter frames is not learned as the reference (the
// fit to the mask would not bound its zoom): it stays Moved, and the image
// set back is in place at once.
TEST(ProbeOutlineMonitor, AZoomHeldLongIsNeverLearnedAsTheReference) {
  const Pixels mk = mask(0.0, Shape::Sector);
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn_with_zoom(m, Shape::Sector);
  for (int k = 0; k < ProbeOutlineMonitor::kRelearnAfter + 10; ++k) {
    const Pixels f =
        frame(700U + static_cast<std::uint32_t>(k), 1.0, 0.0, 0.0, false, 0.08, Shape::Sector);
    CHECK_TRUE(m.observe(view(f)) == ProbeOutline::Moved);
  }
  LONGS_EQUAL(0, m.relearns());
  CHECK_TRUE(m.observe(view(frame(900, 1.0, 0.0, 0.0, false, 0.0, Shape::Sector))) ==
             ProbeOutline::InPlace);
}

// A shift along the probe's axis moves only its tip, as a zoom does: the
// check reads it as one (refused, and never re-learned). The price of never
// learning a zoom: a camera that settled along the probe's axis stays
// refused (docs/integrity.md, "Re-learning").
TEST(ProbeOutlineMonitor, AShiftAlongTheProbesAxisReadsAsAZoom) {
  const Pixels mk = mask(0.0, Shape::Sector);
  ProbeOutlineMonitor m;
  m.configure(view(mk));
  learn_with_zoom(m, Shape::Sector);
  // 4 px along the sector's axis, away from the centre (1.3, 1 normalised).
  const double ux = 1.3 / std::hypot(1.3, 1.0);
  const double uy = 1.0 / std::hypot(1.3, 1.0);
  const ProbeOutline s =
      m.observe(view(frame(800, 1.0, 4.0 * ux, 4.0 * uy, false, 0.0, Shape::Sector)));
  CHECK(m.last_share() >= ProbeOutlineMonitor::kMinShare);  // the sides stay in place
  CHECK_TRUE(s == ProbeOutline::Moved);
  CHECK(m.last_zoom() > 0.0F);  // read as a zoom in
}
