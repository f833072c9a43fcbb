// Unit tests of the HMPMR-ICIA tracker on synthetic drogue images (160x120).
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdint>
#include <cstdio>

#include "aarvis/imaging/image.hpp"
#include "aarvis/tracker/tracker.hpp"
#include "alloc_guard.hpp"
#include "drogue_render.hpp"

using aarvis::imaging::FixedImage;
using aarvis::tracker::Criterion;
using aarvis::tracker::Illumination;
using aarvis::tracker::InitStatus;
using aarvis::tracker::RoiF;
using aarvis::tracker::StopReason;
using aarvis::tracker::Tracker;
using aarvis::tracker::TrackerConfig;
using aarvis::tracker::TrackResult;
using aarvis::tracker::test::Scene;

namespace {
constexpr int kW = 160;
constexpr int kH = 120;
FixedImage<std::uint8_t, kW, kH> g_frame0;
FixedImage<std::uint8_t, kW, kH> g_frame;
FixedImage<std::uint8_t, kW, kH> g_frame2;
FixedImage<std::uint8_t, kW, kH> g_probe;
Tracker g_tracker{TrackerConfig{}};

void render(const Scene& s, FixedImage<std::uint8_t, kW, kH>& img) {
  CHECK(img.resize(kW, kH));
  aarvis::tracker::test::render(s, img.view());
}

RoiF box(const Scene& s) {
  const auto b = aarvis::tracker::test::drogue_box(s);
  return RoiF{b.x, b.y, b.w, b.h};
}

// Inits on scene s0 with config c.
void init_on(const Scene& s0, const TrackerConfig& c) {
  CHECK(g_tracker.configure(c));
  CHECK(g_tracker.set_probe_mask(aarvis::imaging::ConstImageU8{}));
  render(s0, g_frame0);
  LONGS_EQUAL(static_cast<int>(InitStatus::Ok),
              static_cast<int>(g_tracker.init(g_frame0.view(), box(s0))));
}

// Centre error of a result against a scene, frame pixels.
double centre_err(const TrackResult& r, const Scene& s) {
  const double cx = static_cast<double>(r.roi.x) + 0.5 * static_cast<double>(r.roi.width);
  const double cy = static_cast<double>(r.roi.y) + 0.5 * static_cast<double>(r.roi.height);
  return std::hypot(cx - s.cx, cy - s.cy);
}

// Probe: a bar rising from the bottom of the frame at x in [x0, x1) up to y_top.
void make_probe(int x0, int x1, int y_top) {
  CHECK(g_probe.resize(kW, kH));
  g_probe.fill(0);
  for (int y = y_top; y < kH; ++y)
    for (int x = x0; x < x1; ++x) g_probe.view().at(x, y) = 255;
}
void paint_probe(FixedImage<std::uint8_t, kW, kH>& img) {
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (g_probe.view().at(x, y) != 0)
        img.view().at(x, y) = static_cast<std::uint8_t>(200 + ((x / 3 + y / 5) % 2) * 40);
}
}  // namespace

TEST_GROUP(TrackerConvergence){};

TEST(TrackerConvergence, KnownWarpsConvergeToFiveHundredthsOfAPixel) {
  const double cases[][3] = {
      {1.7, -2.3, 1.0}, {3.2, 1.1, 1.03}, {-2.5, 2.0, 0.97}, {0.4, 0.3, 1.01}, {-4.0, -3.5, 1.0}};
  for (const auto& c : cases) {
    Scene s0;
    init_on(s0, TrackerConfig{});
    Scene s1 = s0;
    s1.cx += c[0];
    s1.cy += c[1];
    s1.radius *= c[2];
    render(s1, g_frame);
    const TrackResult r = g_tracker.step(g_frame.view());
    std::printf("\n  warp (%.2f, %.2f, %.3f): p = (%.5f, %.4f, %.4f) it = %d/%d/%d mae0 = %.2f",
                c[0], c[1], c[2], static_cast<double>(r.p[0]), static_cast<double>(r.p[1]),
                static_cast<double>(r.p[2]), r.iterations[2], r.iterations[1], r.iterations[0],
                static_cast<double>(r.mae[0]));
    DOUBLES_EQUAL(c[0], r.p[1], 0.05);
    DOUBLES_EQUAL(c[1], r.p[2], 0.05);
    DOUBLES_EQUAL(c[2] - 1.0, r.p[0], 0.001);
  }
}

TEST(TrackerConvergence, ConvergesWithOneLevelAndWithThreeToTheSameWarp) {
  // Small motion: both converge; the hierarchy must not bias the result.
  Scene s0;
  Scene s1 = s0;
  s1.cx += 0.8;
  s1.cy -= 0.6;
  s1.radius *= 1.02;
  TrackerConfig one;
  one.levels = 1;
  init_on(s0, one);
  render(s1, g_frame);
  const TrackResult a = g_tracker.step(g_frame.view());
  LONGS_EQUAL(1, a.levels_used);
  init_on(s0, TrackerConfig{});
  const TrackResult b = g_tracker.step(g_frame.view());
  LONGS_EQUAL(3, b.levels_used);
  CHECK_FALSE(a.lost);
  CHECK_FALSE(b.lost);
  DOUBLES_EQUAL(a.p[1], b.p[1], 0.02);
  DOUBLES_EQUAL(a.p[2], b.p[2], 0.02);
  DOUBLES_EQUAL(a.p[0], b.p[0], 0.0005);
}

TEST_GROUP(TrackerLevels){};

TEST(TrackerLevels, Eq10KeepsScaleAndDoublesTranslation) {
  const double in[3] = {0.031, -1.25, 2.5};
  double out[3] = {0, 0, 0};
  Tracker::propagate_to_finer(in, out);
  DOUBLES_EQUAL(0.031, out[0], 0.0);
  DOUBLES_EQUAL(-2.5, out[1], 0.0);
  DOUBLES_EQUAL(5.0, out[2], 0.0);
}

TEST(TrackerLevels, CoarseLevelsCarryALargeShiftThatOneLevelCannot) {
  // An 9 px shift is beyond the basin of single-level ICIA on this texture
  // (ring period ~8 px) but well inside the 3-level pyramid's: the coarse
  // estimate, passed down by eq. 10, must land the fine levels on it.
  Scene s0;
  Scene s1 = s0;
  s1.cx += 7.0;
  s1.cy += 5.0;
  TrackerConfig c;
  c.thr_jump_px = 100.0f;  // do not let the jump criterion mask the outcome
  init_on(s0, c);
  render(s1, g_frame);
  const TrackResult r = g_tracker.step(g_frame.view());
  CHECK_FALSE(r.lost);
  DOUBLES_EQUAL(7.0, r.p[1], 0.05);
  DOUBLES_EQUAL(5.0, r.p[2], 0.05);
  // The coarsest level ran translation-only and ended near the truth.
  CHECK(r.iterations[2] >= 1);
  CHECK(r.iterations[1] >= 1);
  c.levels = 1;
  init_on(s0, c);
  const TrackResult one = g_tracker.step(g_frame.view());
  CHECK(std::fabs(one.p[1] - 7.0f) > 0.5f || std::fabs(one.p[2] - 5.0f) > 0.5f);
}

TEST_GROUP(TrackerStopping){};

TEST(TrackerStopping, EachStoppingRuleIsReported) {
  Scene s0;
  Scene s1 = s0;
  s1.cx += 1.3;
  s1.cy += 0.7;
  render(s1, g_frame);
  // 1. Small step (the default thresholds).
  init_on(s0, TrackerConfig{});
  TrackResult r = g_tracker.step(g_frame.view());
  LONGS_EQUAL(static_cast<int>(StopReason::SmallStep), static_cast<int>(r.stop[0]));
  CHECK(r.iterations[0] < 100);
  // 2. Max iterations: 3 allowed, eps 0 never met, patience out of reach.
  TrackerConfig c;
  c.eps = 0.0f;
  c.max_iterations = 3;
  c.mae_patience = 50;
  init_on(s0, c);
  r = g_tracker.step(g_frame.view());
  for (int j = 0; j < 3; ++j) {
    LONGS_EQUAL(static_cast<int>(StopReason::MaxIterations), static_cast<int>(r.stop[j]));
    LONGS_EQUAL(3, r.iterations[j]);
  }
  // 2b. Level 0's own cap: 2 there, the coarser levels keep max_iterations.
  c.finest_max_iterations = 2;
  init_on(s0, c);
  r = g_tracker.step(g_frame.view());
  LONGS_EQUAL(static_cast<int>(StopReason::MaxIterations), static_cast<int>(r.stop[0]));
  LONGS_EQUAL(2, r.iterations[0]);
  LONGS_EQUAL(3, r.iterations[1]);
  LONGS_EQUAL(3, r.iterations[2]);
  c.finest_max_iterations = 0;
  // 3. MAE stalled: eps 0, 100 iterations; the MAE stops decreasing once
  //    converged, so the patience rule ends each level before 100.
  c.max_iterations = 100;
  c.mae_patience = 10;
  init_on(s0, c);
  r = g_tracker.step(g_frame.view());
  LONGS_EQUAL(static_cast<int>(StopReason::MaeStalled), static_cast<int>(r.stop[0]));
  CHECK(r.iterations[0] < 100);
  CHECK(r.iterations[0] > 10);
  DOUBLES_EQUAL(1.3, r.p[1], 0.05);  // the best parameters were kept
  // 4. Too few pixels: the frame no longer contains the drogue's place.
  init_on(s0, TrackerConfig{});
  g_tracker.set_warp(0.0f, 400.0f, 0.0f);
  r = g_tracker.step(g_frame.view());
  CHECK(r.lost);
  LONGS_EQUAL(static_cast<int>(StopReason::TooFewPixels), static_cast<int>(r.stop[0]));
}

TEST_GROUP(TrackerMasks){};

TEST(TrackerMasks, DrogueMaskMakesTrackingImmuneToAChangingBackground) {
  // Influence of the background: the largest distance between the centres
  // tracked over a still background and over a sliding one, same drogue
  // motion. With M the template corners (background) carry no weight.
  double influence[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    double cx[2][12] = {};
    double cy[2][12] = {};
    for (int moving = 0; moving < 2; ++moving) {
      Scene s;
      s.bg_contrast = 2.0;
      TrackerConfig c;
      c.use_drogue_mask = pass == 0;
      c.illumination = Illumination::None;
      init_on(s, c);
      for (int k = 0; k < 12; ++k) {
        if (moving == 1) s.bg_phase = 0.5 * (k + 1);
        s.cx = 80.0 + 0.25 * (k + 1);
        render(s, g_frame);
        const TrackResult r = g_tracker.step(g_frame.view());
        CHECK_FALSE(r.lost);
        cx[moving][k] = static_cast<double>(r.roi.x);
        cy[moving][k] = static_cast<double>(r.roi.y);
      }
    }
    for (int k = 0; k < 12; ++k) {
      const double d = std::hypot(cx[1][k] - cx[0][k], cy[1][k] - cy[0][k]);
      influence[pass] = d > influence[pass] ? d : influence[pass];
    }
  }
  std::printf("\n  background influence: with M %.4f px, without %.4f px", influence[0],
              influence[1]);
  CHECK(influence[0] < 0.04);
  CHECK(influence[1] > 3.0 * influence[0]);
}

TEST(TrackerMasks, ProbeMaskKeepsTrackingThroughAnOcclusion) {
  // The probe covers the lower left part of the drogue (about a third).
  make_probe(50, 85, 62);
  double err[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    Scene s;
    TrackerConfig c;
    c.use_probe_mask = pass == 0;
    init_on(s, c);  // template taken before the probe arrives
    CHECK(g_tracker.set_probe_mask(g_probe.view()));
    double worst = 0;
    for (int k = 1; k <= 8; ++k) {
      s.cx = 80.0 + 0.4 * k;
      s.cy = 60.0 - 0.3 * k;
      render(s, g_frame);
      paint_probe(g_frame);
      const TrackResult r = g_tracker.step(g_frame.view());
      if (r.lost) {
        worst = 1e9;
        break;
      }
      if (pass == 0) CHECK(r.in_image_share < 0.9f);
      CHECK(r.probe_mask_applied == (pass == 0));
      const double e = centre_err(r, s);
      worst = e > worst ? e : worst;
    }
    err[pass] = worst;
  }
  std::printf("\n  probe occlusion: worst error with P %.3f px, without %.3f px", err[0], err[1]);
  CHECK(err[0] < 0.1);
  CHECK(err[1] > 3.0 * err[0]);
}

TEST(TrackerMasks, OverEightyPercentOcclusionIsLostNeverAWildValidRoi) {
  // The probe grows over the drogue; once more than 85 % of the template is
  // under P the in-image share criterion must fire, and every ROI reported
  // valid before that must be accurate.
  Scene s;
  init_on(s, TrackerConfig{});
  bool lost = false;
  for (int k = 0; k < 40 && !lost; ++k) {
    const int top = 90 - 2 * k;  // the probe rises over the whole drogue
    make_probe(20, 140, top < 0 ? 0 : top);
    CHECK(g_tracker.set_probe_mask(g_probe.view()));
    render(s, g_frame);
    paint_probe(g_frame);
    const TrackResult r = g_tracker.step(g_frame.view());
    if (r.lost) {
      lost = true;
      CHECK((r.fired & aarvis::tracker::criterion_bit(Criterion::InImageShare)) != 0);
      CHECK(r.in_image_share < 0.15f);
    } else {
      CHECK(centre_err(r, s) < 0.25);
      CHECK(r.in_image_share >= 0.15f);
    }
  }
  CHECK(lost);
}

TEST(TrackerMasks, TemplateTakenUnderTheProbeLeavesTheProbePixelsOut) {
  // The probe covers the lower left of the drogue when the template is taken;
  // the drogue then moves. With exclude_probe_from_template the template's
  // probe pixels are not matched against the drogue that moves under them.
  make_probe(50, 85, 62);
  double err[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    TrackerConfig c;
    c.exclude_probe_from_template = pass == 0;
    CHECK(g_tracker.configure(c));
    CHECK(g_tracker.set_probe_mask(g_probe.view()));
    Scene s;
    render(s, g_frame0);
    paint_probe(g_frame0);
    LONGS_EQUAL(static_cast<int>(InitStatus::Ok),
                static_cast<int>(g_tracker.init(g_frame0.view(), box(s))));
    double worst = 0;
    for (int k = 1; k <= 10; ++k) {
      s.cx = 80.0 - 0.6 * k;  // into the probe's side, so template probe pixels meet drogue
      s.cy = 60.0 - 0.5 * k;
      render(s, g_frame);
      paint_probe(g_frame);
      const TrackResult r = g_tracker.step(g_frame.view());
      if (r.lost) {
        worst = 1e9;
        break;
      }
      // The share counts the excluded pixels as occluded, in both modes.
      CHECK(r.in_image_share < 0.95f);
      const double e = centre_err(r, s);
      worst = e > worst ? e : worst;
    }
    err[pass] = worst;
  }
  std::printf("\n  template under the probe: worst error excluded %.3f px, kept %.3f px", err[0],
              err[1]);
  CHECK(err[0] < 0.1);
  CHECK(err[1] > 2.0 * err[0]);
}

TEST(TrackerMasks, DilatedProbeMaskIgnoresTheProbesBlurredEdge) {
  // The camera blurs the probe's edge into the pixel next to the mask (a
  // bright halo of mixed grey outside P). With P dilated by one pixel the
  // halo is not used; with the exact mask it biases the drogue's position.
  make_probe(50, 85, 62);
  double err[2] = {0, 0};
  double share[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    Scene s;
    TrackerConfig c;
    c.probe_dilate_px = pass == 0 ? 1 : 0;
    init_on(s, c);
    CHECK(g_tracker.set_probe_mask(g_probe.view()));
    double worst = 0;
    for (int k = 1; k <= 8; ++k) {
      s.cx = 80.0 + 0.4 * k;
      s.cy = 60.0 - 0.3 * k;
      render(s, g_frame);
      paint_probe(g_frame);
      // Halo: the ring of pixels just outside the probe, half probe grey.
      for (int y = 1; y < kH - 1; ++y) {
        for (int x = 1; x < kW - 1; ++x) {
          if (g_probe.view().at(x, y) != 0) continue;
          const bool next = g_probe.view().at(x - 1, y) != 0 || g_probe.view().at(x + 1, y) != 0 ||
                            g_probe.view().at(x, y + 1) != 0 || g_probe.view().at(x, y - 1) != 0;
          if (next)
            g_frame.view().at(x, y) =
                static_cast<std::uint8_t>((g_frame.view().at(x, y) + 240) / 2);
        }
      }
      const TrackResult r = g_tracker.step(g_frame.view());
      if (r.lost) {
        worst = 1e9;
        break;
      }
      share[pass] = r.in_image_share;
      const double e = centre_err(r, s);
      worst = e > worst ? e : worst;
    }
    err[pass] = worst;
  }
  std::printf("\n  blurred probe edge: worst error dilated %.3f px, exact mask %.3f px", err[0],
              err[1]);
  CHECK(share[0] < share[1]);  // the dilated mask uses fewer pixels
  CHECK(err[0] < 0.1);
  CHECK(err[1] > 1.5 * err[0]);
}

TEST(TrackerMasks, ScaleIsHeldWhenLittleOfTheDrogueIsUsable) {
  // Probe over about three quarters of the drogue: level 0 estimates only the
  // translation and the scale stays where it was; once the probe has gone the
  // scale is estimated again, and that frame's width change is no thrB jump
  // (the width was not measured while held). Width threshold 2 px here.
  for (int pass = 0; pass < 2; ++pass) {
    Scene s;
    TrackerConfig c;
    c.thr_jump_width_px = 2.0f;
    init_on(s, c);
    s.radius = 26.5;  // +6 %: the width grows by 3 px
    s.cx = 80.5;
    if (pass == 0) {
      make_probe(0, 160, 50);  // everything below y = 50: the drogue spans 35..85
      CHECK(g_tracker.set_probe_mask(g_probe.view()));
      render(s, g_frame);
      paint_probe(g_frame);
      const TrackResult r = g_tracker.step(g_frame.view());
      CHECK_FALSE(r.lost);
      CHECK(r.in_image_share < 0.5f);
      CHECK_FALSE(r.scale_estimated);
      DOUBLES_EQUAL(0.0, r.p[0], 1e-7);  // no scale rate yet: held where it was
      DOUBLES_EQUAL(80.5, r.roi.x + 0.5 * r.roi.width, 0.3);
      CHECK(g_tracker.set_probe_mask(aarvis::imaging::ConstImageU8{}));
    }
    render(s, g_frame);
    const TrackResult r = g_tracker.step(g_frame.view());
    if (pass == 0) {
      // Released: scale measured again, not a jump.
      CHECK_FALSE(r.lost);
      CHECK(r.scale_estimated);
      DOUBLES_EQUAL(0.06, r.p[0], 0.004);
    } else {
      // The same 3 px width change between two measured frames is a jump.
      CHECK(r.lost);
      CHECK((r.fired & aarvis::tracker::criterion_bit(Criterion::RoiScaleJump)) != 0);
    }
  }
}

TEST_GROUP(TrackerCriteria){};

TEST(TrackerCriteria, JumpThresholdsAreInBaseLevelPixels) {
  // A 200 px drogue is tracked from the half-resolution level (base 1): thrB
  // is 16 px there. A 12 px move between frames is tracked; with the
  // paper's frame-pixel thresholds it is a jump.
  static FixedImage<std::uint8_t, 400, 300> big;
  for (int pass = 0; pass < 2; ++pass) {
    Scene s;
    s.cx = 200;
    s.cy = 150;
    s.radius = 100;
    TrackerConfig c;
    c.thr_jump_in_base_pixels = pass == 0;
    CHECK(g_tracker.configure(c));
    CHECK(g_tracker.set_probe_mask(aarvis::imaging::ConstImageU8{}));
    CHECK(big.resize(400, 300));
    aarvis::tracker::test::render(s, big.view());
    LONGS_EQUAL(static_cast<int>(InitStatus::Ok),
                static_cast<int>(g_tracker.init(big.view(), box(s))));
    LONGS_EQUAL(1, g_tracker.base_log2());
    s.cx += 12.0;
    aarvis::tracker::test::render(s, big.view());
    const TrackResult r = g_tracker.step(big.view());
    if (pass == 0) {
      CHECK_FALSE(r.lost);
      CHECK(centre_err(r, s) < 0.5);
      DOUBLES_EQUAL(12.0, r.jump_xy_px, 0.5);
    } else {
      CHECK(r.lost);
      CHECK((r.fired & aarvis::tracker::criterion_bit(Criterion::RoiJump)) != 0);
    }
  }
}

TEST(TrackerCriteria, LeavingTheImageTripsTheInImageShare) {
  Scene s;
  s.cx = 120;
  init_on(s, TrackerConfig{});
  bool lost = false;
  for (int k = 1; k < 60 && !lost; ++k) {
    s.cx = 120.0 + 1.5 * k;  // out through the right edge
    render(s, g_frame);
    const TrackResult r = g_tracker.step(g_frame.view());
    if (r.lost) {
      lost = true;
      LONGS_EQUAL(static_cast<int>(Criterion::InImageShare), static_cast<int>(r.criterion));
      CHECK(s.cx > kW - 10);  // well out of view by then
    } else {
      CHECK(centre_err(r, s) < 0.3);
    }
  }
  CHECK(lost);
}

TEST(TrackerCriteria, JumpScaleJumpAndMaeCriteriaFireAndAreConfigurable) {
  Scene s0;
  Scene s1 = s0;
  s1.cx += 9.0;  // beyond thrB = 8 px in x
  render(s1, g_frame);
  init_on(s0, TrackerConfig{});
  TrackResult r = g_tracker.step(g_frame.view());
  CHECK(r.lost);
  LONGS_EQUAL(static_cast<int>(Criterion::RoiJump), static_cast<int>(r.criterion));
  DOUBLES_EQUAL(9.0, r.p[1], 0.1);  // it did follow; the jump itself is the alarm
  CHECK_FALSE(g_tracker.tracking());
  r = g_tracker.step(g_frame.view());
  LONGS_EQUAL(static_cast<int>(Criterion::NotInitialised), static_cast<int>(r.criterion));
  TrackerConfig c;
  c.thr_jump_px = 12.0f;
  init_on(s0, c);
  r = g_tracker.step(g_frame.view());
  CHECK_FALSE(r.lost);

  // Width 50 -> 57: beyond 5 px.
  s1 = s0;
  s1.radius *= 1.14;
  render(s1, g_frame);
  init_on(s0, TrackerConfig{});
  r = g_tracker.step(g_frame.view());
  CHECK(r.lost);
  CHECK((r.fired & aarvis::tracker::criterion_bit(Criterion::RoiScaleJump)) != 0);
  CHECK((r.fired & aarvis::tracker::criterion_bit(Criterion::RoiJump)) == 0);
  DOUBLES_EQUAL(0.14, r.p[0], 0.002);

  // A different object where the drogue was: MAE at the coarsest level.
  s1 = s0;
  s1.flat = false;
  s1.gain = 0.2;
  s1.offset = 200;
  render(s1, g_frame);
  TrackerConfig plain;
  plain.illumination = Illumination::None;
  init_on(s0, plain);
  r = g_tracker.step(g_frame.view());
  CHECK(r.lost);
  CHECK((r.fired & aarvis::tracker::criterion_bit(Criterion::MaeCoarse)) != 0);
  CHECK(r.mae_coarse > 50.0f);
}

TEST(TrackerCriteria, MaeUnderGainBiasFiresOnAnObjectNotOnExposure) {
  // A high-contrast object (a black and white checkerboard of 10 px cells)
  // where the drogue was, from one frame to the next: no gain explains it.
  // With the gain band (default) thrA fires; the free fit explains it away
  // (gain at its clamp, the residual bounded by about the template's own
  // mean absolute deviation). tests/eval has the simulator's case (a glint).
  // One level: thrA then looks at the full-resolution residual (the
  // mechanism, without the coarse level's smoothing of a 50 px drogue).
  TrackerConfig banded_cfg;
  banded_cfg.levels = 1;
  Scene s0;
  init_on(s0, banded_cfg);
  render(s0, g_frame);
  const RoiF b = box(s0);
  for (int y = static_cast<int>(b.y); y < static_cast<int>(b.y + b.height); ++y)
    for (int x = static_cast<int>(b.x); x < static_cast<int>(b.x + b.width); ++x)
      g_frame.view().at(x, y) = static_cast<std::uint8_t>(((x / 10 + y / 10) % 2) * 255);
  const TrackResult banded = g_tracker.step(g_frame.view());
  TrackerConfig free_fit = banded_cfg;
  free_fit.mae_photometric_band = 0.0f;
  init_on(s0, free_fit);
  TrackResult r = g_tracker.step(g_frame.view());
  std::printf(
      "\n  checkerboard: MAE^jmax %.1f with the gain band (gain %.2f, fired 0x%02x), %.1f free "
      "(gain %.2f)",
      static_cast<double>(banded.mae_coarse), static_cast<double>(banded.mae_gain), banded.fired,
      static_cast<double>(r.mae_coarse), static_cast<double>(r.mae_gain));
  CHECK(banded.lost);
  CHECK((banded.fired & aarvis::tracker::criterion_bit(Criterion::MaeCoarse)) != 0);
  CHECK(banded.mae_coarse > 50.0f);
  CHECK(r.mae_coarse < 50.0f);
  // Exposure: a x1.6 step at once keeps the track (the bias is refitted
  // for the banded gain), and a fade to a fifth of the contrast plus 200
  // grey over 40 frames is followed: the banded gain ends at the true one.
  init_on(s0, TrackerConfig{});
  Scene s = s0;
  s.gain = 1.6;
  render(s, g_frame);
  r = g_tracker.step(g_frame.view());
  CHECK_FALSE(r.lost);
  CHECK(r.mae_coarse < 25.0f);
  init_on(s0, TrackerConfig{});
  s = s0;
  for (int k = 1; k <= 40; ++k) {
    s.gain = 1.0 - 0.8 * k / 40.0;
    s.offset = 200.0 * k / 40.0;
    render(s, g_frame);
    r = g_tracker.step(g_frame.view());
    CHECK_FALSE(r.lost);
    if (r.lost) break;
    CHECK(r.mae_coarse < 25.0f);
  }
  DOUBLES_EQUAL(0.2, r.mae_gain, 0.02);
  CHECK(centre_err(r, s) < 0.2);
  // Bad bands are refused.
  TrackerConfig bad;
  bad.mae_photometric_band = 0.5f;
  CHECK_FALSE(g_tracker.configure(bad));
  bad.mae_photometric_band = std::nanf("");
  CHECK_FALSE(g_tracker.configure(bad));
}

TEST(TrackerCriteria, InitRejectsBadInput) {
  Scene s;
  render(s, g_frame0);
  CHECK(g_tracker.configure(TrackerConfig{}));
  LONGS_EQUAL(static_cast<int>(InitStatus::BadFrame),
              static_cast<int>(g_tracker.init(aarvis::imaging::ConstImageU8{}, box(s))));
  LONGS_EQUAL(static_cast<int>(InitStatus::BadRoi),
              static_cast<int>(g_tracker.init(g_frame0.view(), RoiF{500, 10, 40, 40})));
  LONGS_EQUAL(static_cast<int>(InitStatus::BadRoi),
              static_cast<int>(g_tracker.init(g_frame0.view(), RoiF{std::nanf(""), 10, 40, 40})));
  LONGS_EQUAL(static_cast<int>(InitStatus::TooSmall),
              static_cast<int>(g_tracker.init(g_frame0.view(), RoiF{10, 10, 5, 5})));
  s.flat = true;
  render(s, g_frame0);
  LONGS_EQUAL(static_cast<int>(InitStatus::TooFlat),
              static_cast<int>(g_tracker.init(g_frame0.view(), box(s))));
  CHECK_FALSE(g_tracker.tracking());
  TrackerConfig bad;
  bad.levels = 9;
  CHECK_FALSE(g_tracker.configure(bad));
}

TEST_GROUP(TrackerBounds){};

TEST(TrackerBounds, ZeroAllocationsOverAThousandStepsAndAReinit) {
  Scene a;
  Scene b = a;
  b.cx += 0.6;
  b.cy -= 0.4;
  render(a, g_frame);
  render(b, g_frame2);
  make_probe(70, 90, 100);
  init_on(a, TrackerConfig{});
  CHECK(g_tracker.set_probe_mask(g_probe.view()));
  int lost = 0;
  aarvis::test::AllocGuard guard;
  for (int k = 0; k < 1000; ++k) {
    const TrackResult r = g_tracker.step((k % 2 == 0 ? g_frame2 : g_frame).view());
    lost += r.lost ? 1 : 0;
    if (k == 500) {
      if (g_tracker.init(g_frame.view(), box(a)) != InitStatus::Ok) ++lost;
    }
  }
  LONGS_EQUAL(0, guard.allocations());
  LONGS_EQUAL(0, lost);
}

TEST(TrackerBounds, PathologicalInputStaysWithinLevelsTimesMaxIterations) {
  Scene s;
  init_on(s, TrackerConfig{});
  Scene flat;
  flat.flat = true;
  Scene noise;
  noise.gain = 0.0;
  noise.offset = 128;
  noise.noise = 127;
  Scene extreme;
  extreme.gain = 40.0;  // saturates to a 0 / 255 pattern
  extreme.offset = -4000;
  const Scene* inputs[] = {&flat, &noise, &extreme};
  for (const Scene* in : inputs) {
    TrackerConfig c;
    c.eps = 0.0f;          // never converge by step size
    c.mae_patience = 100;  // nor by patience: only the iteration cap
    for (int ill = 0; ill < 2; ++ill) {
      c.illumination = ill == 0 ? Illumination::None : Illumination::GainBias;
      init_on(s, c);
      render(*in, g_frame);
      const TrackResult r = g_tracker.step(g_frame.view());
      int total = 0;
      for (int j = 0; j < r.levels_used; ++j) {
        CHECK(r.iterations[j] <= 100);
        total += r.iterations[j];
      }
      CHECK(total <= r.levels_used * 100);
      CHECK(std::isfinite(r.p[0]) || r.lost);
      if (!r.lost) CHECK(centre_err(r, s) < 1.0);  // valid only if still right
    }
  }
}

TEST_GROUP(TrackerIllumination){};

TEST(TrackerIllumination, PlainLosesOnARampAndAnExposureStepGainBiasKeepsIt) {
  for (int scenario = 0; scenario < 2; ++scenario) {
    int lost_at[2] = {-1, -1};
    double worst[2] = {0, 0};
    for (int pass = 0; pass < 2; ++pass) {
      Scene s;
      TrackerConfig c;
      c.illumination = pass == 0 ? Illumination::None : Illumination::GainBias;
      init_on(s, c);
      for (int k = 1; k <= 30; ++k) {
        s.cx = 80.0 + 0.3 * k;
        if (scenario == 0) {
          s.offset = 3.0 * k;   // brightness ramp, +90 grey at the end
          s.ramp_x = 0.01 * k;  // and a growing left-right gradient
        } else {
          s.gain = k >= 5 ? 1.6 : 1.0;  // exposure step at frame 5
        }
        render(s, g_frame);
        const TrackResult r = g_tracker.step(g_frame.view());
        if (r.lost) {
          lost_at[pass] = k;
          break;
        }
        const double e = centre_err(r, s);
        worst[pass] = e > worst[pass] ? e : worst[pass];
      }
    }
    std::printf("\n  %s: plain lost at frame %d; gain-bias lost at %d, worst error %.3f px",
                scenario == 0 ? "ramp" : "exposure step", lost_at[0], lost_at[1], worst[1]);
    CHECK(lost_at[0] > 0);
    LONGS_EQUAL(-1, lost_at[1]);
    CHECK(worst[1] < 0.2);
  }
}

TEST(TrackerMasks, HessianOfTheUsedPixelsConvergesFasterUnderOcclusion) {
  // Half the drogue under P: the precomputed (all-pixel) Hessian overstates
  // the curvature of the remaining half, so its Gauss-Newton steps are too
  // short and skewed; the Hessian of the used pixels is exact for them.
  make_probe(0, kW, 60);
  int iters[2] = {0, 0};
  double err[2] = {0, 0};
  for (int pass = 0; pass < 2; ++pass) {
    Scene s;
    TrackerConfig c;
    c.hessian_from_used_pixels = pass == 0;
    init_on(s, c);
    CHECK(g_tracker.set_probe_mask(g_probe.view()));
    s.cx += 2.2;
    s.cy -= 1.6;
    s.radius *= 1.02;
    render(s, g_frame);
    paint_probe(g_frame);
    const TrackResult r = g_tracker.step(g_frame.view());
    CHECK_FALSE(r.lost);
    iters[pass] = r.iterations[0] + r.iterations[1] + r.iterations[2];
    err[pass] = centre_err(r, s);
  }
  std::printf(
      "\n  half occluded: iterations %d (used-pixel Hessian) vs %d (precomputed); error "
      "%.3f vs %.3f px",
      iters[0], iters[1], err[0], err[1]);
  CHECK(err[0] < 0.05);
  CHECK(iters[0] < iters[1]);
}
