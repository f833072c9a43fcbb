// Detector unit tests on small frames (320 x 240; half resolution 160 x 120),
// light enough for qemu. The 640 x 480 sweeps are in detector_scenario_test.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>

#include "aarvis/detector/detector.hpp"
#include "alloc_guard.hpp"
#include "bank.hpp"
#include "synth.hpp"

using aarvis::detector::ContourPoint;
using aarvis::detector::Detection;
using aarvis::detector::Detector;
using aarvis::detector::DetectorConfig;
using aarvis::detector::Method;
using aarvis::detector::Reject;
using aarvis::imaging::FixedImage;
namespace synth = aarvis::detector::synth;

namespace {
constexpr int kW = 320;
constexpr int kH = 240;
constexpr int kBank = 6;
constexpr float kDMin = 30.0F;
constexpr float kDMax = 165.0F;
FixedImage<std::uint8_t, 640, 480> g_frame;
FixedImage<std::uint8_t, 640, 480> g_mask;
Detector g_det{DetectorConfig{}};

DetectorConfig no_fallback() {
  DetectorConfig c;
  c.fallback_enabled = false;
  c.cc_thr = 0.3F;  // let TM candidates reach verification
  return c;
}
Detector g_tm_only{no_fallback()};  // bank template 3 only: its ROI is the one verified

DetectorConfig fallback_only() {
  DetectorConfig c;
  c.fallback_enabled = true;
  return c;
}
Detector g_small_bank{fallback_only()};

void ensure_banks() {
  if (g_det.template_count() == 0) {
    CHECK_EQUAL(kBank, synth::add_bank(g_det, kBank, kDMin, kDMax));
    CHECK(g_tm_only.add_template(
        synth::render_template(synth::bank_diameter(3, kBank, kDMin, kDMax), 0.6F)));
    CHECK(g_small_bank.add_template(synth::render_template(50.0F)));
  }
}

aarvis::imaging::ImageU8 frame(int w = kW, int h = kH) {
  CHECK(g_frame.resize(w, h));
  return g_frame.view();
}

aarvis::imaging::ImageU8 clear_mask(int w = kW, int h = kH) {
  CHECK(g_mask.resize(w, h));
  g_mask.fill(0);
  return g_mask.view();
}

float rx(const aarvis::imaging::Rect& r) {
  return static_cast<float>(r.x) + 0.5F * static_cast<float>(r.width - 1);
}
float ry(const aarvis::imaging::Rect& r) {
  return static_cast<float>(r.y) + 0.5F * static_cast<float>(r.height - 1);
}

// A bank-scale drogue (template 3) on sky.
synth::Drogue scene_drogue(aarvis::imaging::ImageU8 f, float cx = 160.0F, float cy = 120.0F) {
  synth::sky(f, 170, 200);
  synth::Drogue d;
  d.cx = cx;
  d.cy = cy;
  d.diameter = synth::bank_diameter(3, kBank, kDMin, kDMax) * 1.03F;
  d.rotation = 0.1F;
  return d;
}

void print(const char* what, const Detection& r) {
  std::printf("\n  %s: found %d method %s score %.3f (tpl %d) tm %s fb %s roi %d %d %d %d", what,
              r.found ? 1 : 0, to_string(r.method), static_cast<double>(r.best_score),
              r.best_template, to_string(r.tm_reason), to_string(r.fallback_reason), r.roi.x,
              r.roi.y, r.roi.width, r.roi.height);
}
}  // namespace

TEST_GROUP(Detector){void setup() override{ensure_banks();
(void)g_det.set_probe_mask({});
(void)g_tm_only.set_probe_mask({});
}
}
;

TEST(Detector, FindsCentredDrogueByTemplateMatchAndVerifiesItsCentre) {
  auto f = frame();
  const synth::Drogue d = scene_drogue(f);
  synth::draw_drogue(f, d);
  const Detection r = g_det.detect(f);
  print("bank-scale drogue", r);
  CHECK(r.found);
  CHECK(r.method == Method::TemplateMatch);
  LONGS_EQUAL(3, r.best_template);
  CHECK(r.best_score > g_det.config().cc_thr);
  DOUBLES_EQUAL(160.0, rx(r.roi), 4.0);
  DOUBLES_EQUAL(120.0, ry(r.roi), 4.0);
  DOUBLES_EQUAL(160.0, r.centre_x, 1.5);
  DOUBLES_EQUAL(120.0, r.centre_y, 1.5);
  DOUBLES_EQUAL(0.5 * d.diameter / d.ratio, r.centre_radius, 2.0);
  CHECK(r.rim_coverage >= g_det.config().min_rim_coverage);
}

// Two drogues overlapping: a copy drawn 0.6 diameters to the right of the
// drogue, over it. The copy is whole and verifies; the drogue under it does
// not (its centre and rim are partly covered), but it still matches the
// templates well. Nothing tells which is real: the frame is ambiguous, not
// the copy's (the catalogue's duplicate-drogue-near was published 37 cm off).
TEST(Detector, ADrogueShapedPatternOverlappingTheChosenOneMakesItAmbiguous) {
  auto f = frame();
  synth::Drogue d = scene_drogue(f, 120.0F, 120.0F);
  synth::draw_drogue(f, d);
  const Detection alone = g_det.detect(f);
  print("one drogue", alone);
  CHECK(alone.found);  // the control: one drogue is found
  d.cx += 0.6F * d.diameter;
  synth::draw_drogue(f, d);
  const Detection r = g_det.detect(f);
  print("copy 0.6 D beside, over it", r);
  CHECK_FALSE(r.found);
  CHECK(r.tm_reason == Reject::Ambiguous);
}

TEST(Detector, FlatFramesScoreZeroNeverNaNAndFindNothing) {
  for (const int v : {0, 128, 255}) {
    auto f = frame();
    synth::fill(f, v);
    const Detection r = g_det.detect(f);
    CHECK_FALSE(r.found);
    CHECK(r.method == Method::None);
    DOUBLES_EQUAL(0.0, r.best_score, 0.0);
    for (int k = 0; k < r.template_count; ++k) {
      CHECK(std::isfinite(r.template_scores[k]));
      DOUBLES_EQUAL(0.0, r.template_scores[k], 0.0);
    }
    CHECK(r.tm_reason == Reject::BelowCcThr);
  }
}

TEST(Detector, RefusesFlatTinyOversizedTemplatesAndAFullBank) {
  static Detector det{DetectorConfig{}};
  static FixedImage<std::uint8_t, 600, 600> t;
  CHECK(t.resize(60, 60));
  t.fill(90);
  CHECK_FALSE(det.add_template(t.view()));  // flat: would match any flat window
  CHECK(t.resize(10, 10));
  synth::fill(t.view(), 0);
  CHECK_FALSE(det.add_template(t.view()));  // smaller than 2 x coarse_min_side
  CHECK(t.resize(520, 520));
  CHECK_FALSE(det.add_template(t.view()));  // beyond kMaxTemplateSide
  LONGS_EQUAL(0, det.template_count());
  for (int i = 0; i < aarvis::detector::kMaxTemplates; ++i) {
    CHECK(det.add_template(synth::render_template(40.0F + static_cast<float>(i))));
  }
  CHECK_FALSE(det.add_template(synth::render_template(40.0F)));
  LONGS_EQUAL(aarvis::detector::kMaxTemplates, det.template_count());
}

TEST(Detector, TemplatePastedIntoFrameScoresNearOneAtItsPosition) {
  auto f = frame();
  synth::fill(f, 185);
  synth::clutter(f, 21, 4);
  // Paste template 2 at an even position (the half-resolution grid).
  const auto tpl = synth::render_template(synth::bank_diameter(2, kBank, kDMin, kDMax), 0.4F);
  const int px = 100;
  const int py = 60;
  for (int y = 0; y < tpl.height(); ++y)
    for (int x = 0; x < tpl.width(); ++x) f.at(px + x, py + y) = tpl.at(x, y);
  const Detection r = g_det.detect(f);
  print("pasted template", r);
  LONGS_EQUAL(2, r.best_template);
  CHECK(r.best_score > 0.95F);
  CHECK(r.best_score <= 1.0F);
  for (int k = 0; k < r.template_count; ++k) {
    CHECK(r.template_scores[k] >= -1.0F && r.template_scores[k] <= 1.0F);
  }
  CHECK(r.found);
  LONGS_EQUAL(px, r.roi.x);
  LONGS_EQUAL(py, r.roi.y);
}

TEST(Detector, VerificationRejectsCentreOfWrongArea) {
  auto f = frame();
  synth::Drogue d = scene_drogue(f);
  d.ratio = 1.45F;  // centre 3x the expected area
  synth::draw_drogue(f, d);
  const Detection r = g_tm_only.detect(f);
  print("big centre", r);
  CHECK(r.best_score > g_tm_only.config().cc_thr);
  CHECK_FALSE(r.found);
  CHECK(r.tm_reason == Reject::AreaOutOfRange);
}

TEST(Detector, VerificationRejectsSquareCentre) {
  auto f = frame();
  synth::Drogue d = scene_drogue(f);
  d.square_centre = true;
  synth::draw_drogue(f, d);
  const Detection r = g_tm_only.detect(f);
  print("square centre", r);
  CHECK(r.best_score > g_tm_only.config().cc_thr);
  CHECK_FALSE(r.found);
  CHECK(r.tm_reason == Reject::NotCircular);
}

TEST(Detector, VerificationRejectsOffCentreDarkRegion) {
  auto f = frame();
  synth::Drogue d = scene_drogue(f);
  d.centre_dx = 0.26F * d.diameter;  // still inside the canopy
  synth::draw_drogue(f, d);
  const Detection r = g_tm_only.detect(f);
  print("off-centre", r);
  CHECK(r.best_score > g_tm_only.config().cc_thr);
  CHECK_FALSE(r.found);
  CHECK(r.tm_reason == Reject::NotCentred);
}

TEST(Detector, VerificationRejectsCentreMostlyHiddenByTheProbe) {
  auto f = frame();
  const synth::Drogue d = scene_drogue(f);
  synth::draw_drogue(f, d);
  auto m = clear_mask();
  // The probe tip covers ~2/3 of the dark centre.
  const float rc = 0.5F * d.diameter / d.ratio;
  synth::probe(f, m, d.cx + 0.5F * rc, d.cy, 0.9F * rc, 2.0F * rc, 140);
  const double vis = synth::visible_fraction(m, d.cx, d.cy, rc);
  std::printf("\n  visible centre %.2f", vis);
  CHECK(vis > 0.15 && vis < 0.45);
  CHECK(g_tm_only.set_probe_mask(m));
  const Detection r = g_tm_only.detect(f);
  print("hidden centre", r);
  CHECK_FALSE(r.found);
  CHECK(r.tm_reason == Reject::TooOccluded || r.tm_reason == Reject::AreaOutOfRange);
}

TEST(Detector, FallbackRejectsDarkDiscWithoutDrogueRim) {
  auto f = frame();
  synth::sky(f, 170, 200);
  synth::draw_disc(f, 150.0F, 110.0F, 18.0F, 25);
  const Detection r = g_det.detect(f);
  print("dark disc", r);
  CHECK_FALSE(r.found);
  CHECK(r.fallback_reason == Reject::NoRim);
}

TEST(Detector, FallbackFindsDrogueTemplateMatchingMisses) {
  auto f = frame();
  synth::sky(f, 170, 200);
  synth::Drogue d;
  d.cx = 170.5F;
  d.cy = 110.5F;
  d.diameter = 140.0F;  // the bank holds a 50 px template only
  synth::draw_drogue(f, d);
  const Detection r = g_small_bank.detect(f);
  print("fallback", r);
  CHECK(r.tm_reason != Reject::None);
  CHECK(r.found);
  CHECK(r.method == Method::Fallback);
  CHECK(r.fallback_reason == Reject::None);
  DOUBLES_EQUAL(d.cx, rx(r.roi), 2.0);
  DOUBLES_EQUAL(d.cy, ry(r.roi), 2.0);
  DOUBLES_EQUAL(d.diameter, r.roi.width, 0.1 * d.diameter);
  DOUBLES_EQUAL(d.cx, r.centre_x, 1.0);
}

DetectorConfig fallback_without_bank_bound() {
  DetectorConfig c = fallback_only();
  c.fallback_bank_margin = 0.0F;
  return c;
}
Detector g_unbounded{fallback_without_bank_bound()};

// The fallback's smallest centre follows the bank: with a 50 px template and
// margin 1.5 a centre under 50 / 2.5 / 1.5 = 13.3 px is refused (hangar
// clutter: small dark squares passed the circle fit at that size).
TEST(Detector, FallbackRefusesCentresFarBelowTheBanksSmallestScale) {
  if (g_unbounded.template_count() == 0) {
    CHECK(g_unbounded.add_template(synth::render_template(50.0F)));
  }
  auto f = frame();
  synth::sky(f, 170, 200);
  synth::Drogue d;
  d.cx = 170.5F;
  d.cy = 110.5F;
  d.diameter = 30.0F;  // centre 12 px, above min_centre_diameter (10 px)
  synth::draw_drogue(f, d);
  const Detection bounded = g_small_bank.detect(f);
  const Detection unbounded = g_unbounded.detect(f);
  print("fallback bounded", bounded);
  print("fallback unbounded", unbounded);
  CHECK(unbounded.found);
  CHECK(unbounded.method == Method::Fallback);
  CHECK_FALSE(bounded.found);
  // A drogue at 1 / 1.2 of the smallest template is still found.
  synth::sky(f, 170, 200);
  d.diameter = 42.0F;
  synth::draw_drogue(f, d);
  const Detection near = g_small_bank.detect(f);
  CHECK(near.found);
}

TEST(Detector, NothingFoundInClutterDarkRoundObjectOrBrightSky) {
  int found = 0;
  for (int i = 0; i < 6; ++i) {
    auto f = frame();
    synth::sky(f, 150 + 10 * i, 220);
    if (i < 4) synth::clutter(f, 1000U + static_cast<std::uint32_t>(i), 25);
    if (i % 2 == 0)
      synth::draw_disc(f, 100.0F + 20.0F * static_cast<float>(i), 120.0F,
                       15.0F + 3.0F * static_cast<float>(i), 20);
    if (i == 5) synth::fill(f, 250);  // bright sky
    synth::noise(f, 3.0F, 77U + static_cast<std::uint32_t>(i));
    const Detection r = g_det.detect(f);
    if (r.found) print("false detection", r);
    found += r.found ? 1 : 0;
  }
  LONGS_EQUAL(0, found);
}

namespace {
struct Recovery {
  int half_frame = -1;   // first frame with the centre >= 50 % visible
  int first_found = -1;  // first frame with a correct detection
};

// The probe tip sits still; a drogue of diameter d slides out from behind it,
// 1.5 px per frame, as after re-entering the field of view.
Recovery run_recovery(Detector& det, float d_px, bool use_mask, bool print_frames) {
  const float rc = 0.5F * d_px / 2.5F;
  const float tip_x = 160.0F;
  const float tip_y = 120.0F;
  Recovery out;
  for (int i = 0; i < 30; ++i) {
    auto f = frame();
    synth::sky(f, 170, 200);
    synth::Drogue d;
    d.diameter = d_px;
    d.cx = tip_x + 1.5F * static_cast<float>(i) - 5.0F;
    d.cy = tip_y - 4.0F;
    synth::draw_drogue(f, d);
    auto m = clear_mask();
    synth::probe(f, m, tip_x - 10.0F, tip_y, 0.9F * rc, 2.5F * rc, 150);
    CHECK(det.set_probe_mask(use_mask ? aarvis::imaging::ConstImageU8(m)
                                      : aarvis::imaging::ConstImageU8{}));
    const double vis = synth::visible_fraction(m, d.cx, d.cy, rc);
    if (out.half_frame < 0 && vis >= 0.5) out.half_frame = i;
    const Detection r = det.detect(f);
    const bool ok =
        r.found && std::fabs(r.centre_x - d.cx) < 2.5F && std::fabs(r.centre_y - d.cy) < 2.5F;
    if (ok && out.first_found < 0) out.first_found = i;
    if (print_frames) {
      std::printf("\n  frame %2d visible %.2f: %s%s %s/%s", i, vis, ok ? "found " : "",
                  to_string(r.method), to_string(r.tm_reason), to_string(r.fallback_reason));
    }
  }
  return out;
}
}  // namespace

TEST(Detector, RecoversWithinTenFramesOfCentreHalfVisible) {
  const float d = synth::bank_diameter(3, kBank, kDMin, kDMax);
  const Recovery with_mask = run_recovery(g_det, d, true, true);
  const Recovery without = run_recovery(g_det, d, false, false);
  std::printf("\n  half visible at frame %d, found at %d (without the mask: %d)",
              with_mask.half_frame, with_mask.first_found, without.first_found);
  CHECK(with_mask.half_frame > 0);  // starts more than half hidden
  CHECK(with_mask.first_found >= 0);
  CHECK(with_mask.first_found - with_mask.half_frame <= 10);
}

TEST(Detector, FallbackAlsoRecoversAnOccludedCentre) {
  // The 50 px bank cannot match this 100 px drogue: only the fallback's
  // partial-contour test can find it while the probe cuts the centre.
  const Recovery r = run_recovery(g_small_bank, 100.0F, true, false);
  std::printf("\n  fallback: half visible at frame %d, found at %d", r.half_frame, r.first_found);
  CHECK(r.half_frame > 0);
  CHECK(r.first_found >= 0);
  CHECK(r.first_found - r.half_frame <= 10);
  (void)g_small_bank.set_probe_mask({});
}

TEST(Detector, DetectAllocatesNothing) {
  auto f = frame();
  const synth::Drogue d = scene_drogue(f);
  synth::draw_drogue(f, d);
  auto m = clear_mask();
  synth::probe(f, m, 200.0F, 150.0F, 5.0F, 15.0F, 120);
  CHECK(g_det.set_probe_mask(m));
  aarvis::test::AllocGuard guard;
  for (int i = 0; i < 3; ++i) (void)g_det.detect(f);
  synth::random_pixels(f, 5);
  (void)g_det.detect(f);
  ContourPoint pts[64];
  (void)g_det.extract_dark_centre_contour(f, aarvis::imaging::Rect{100, 60, 120, 120}, 60, pts, 64,
                                          m);
  LONGS_EQUAL(0, guard.allocations());
}

TEST(Detector, WorkIsBoundedOnAdversarialFrames) {
  const std::int64_t bound = g_det.worst_case_macs(kW, kH);
  const std::int64_t half_px = static_cast<std::int64_t>(kW / 2) * (kH / 2);
  CHECK(bound > 0);
  for (int kind = 0; kind < 6; ++kind) {
    auto f = frame();
    switch (kind) {
      case 0:
        synth::random_pixels(f, 3);
        break;
      case 1:
        synth::fill(f, 0);
        break;
      case 2:
        synth::fill(f, 255);
        break;
      case 3:
        synth::stripes(f, 4);
        break;
      case 4:
        synth::stripes(f, 10);
        break;
      default:
        for (int y = 0; y < kH; ++y)
          for (int x = 0; x < kW; ++x)
            f.at(x, y) = static_cast<std::uint8_t>(((x / 2 + y / 2) % 2) != 0 ? 10 : 200);
    }
    const Detection r = g_det.detect(f);
    const auto& w = g_det.last_work();
    std::printf(
        "\n  input %d: macs %lld / %lld, segmented %lld, shape scans %lld, regions %d, found %d",
        kind, static_cast<long long>(w.ncc_macs), static_cast<long long>(bound),
        static_cast<long long>(w.segmented_pixels), static_cast<long long>(w.region_scan_pixels),
        w.regions, r.found ? 1 : 0);
    CHECK(w.ncc_macs <= bound);
    CHECK(w.ncc_macs > bound / 2);  // the exhaustive coarse search always runs
    CHECK(w.segmented_pixels <= (1 + g_det.config().max_verify) * half_px);
    CHECK(w.region_scan_pixels <= 48 * w.segmented_pixels);
    CHECK_FALSE(r.found);
  }
}

TEST(Detector, RejectsOddOrEmptyFrames) {
  const Detection a = g_det.detect(frame(321, 240));
  CHECK(a.tm_reason == Reject::BadInput);
  CHECK_FALSE(a.found);
  const Detection b = g_det.detect(aarvis::imaging::ConstImageU8{});
  CHECK(b.tm_reason == Reject::BadInput);
}

TEST(Detector, ContourOfDarkCentreLiesOnItsCircleAndSkipsProbeBoundary) {
  auto f = frame();
  synth::sky(f, 180, 180);
  const float cx = 150.3F;
  const float cy = 118.7F;
  const float r = 20.0F;
  synth::draw_disc(f, cx, cy, r, 20);
  synth::draw_disc(f, 60.0F, 60.0F, 8.0F, 20);  // another dark blob in the ROI corner
  ContourPoint pts[400];
  const aarvis::imaging::Rect roi{50, 50, 200, 140};
  const int n = g_det.extract_dark_centre_contour(f, roi, 100, pts, 400);
  CHECK(n > 100);
  for (int i = 0; i < n; ++i) {
    const float d = std::hypot(pts[i].x - cx, pts[i].y - cy);
    DOUBLES_EQUAL(r, d, 0.8);
  }
  // Capacity is honoured with even subsampling.
  ContourPoint few[16];
  LONGS_EQUAL(16, g_det.extract_dark_centre_contour(f, roi, 100, few, 16));
  // With the probe over the right half, no point lies on the probe boundary.
  auto m = clear_mask();
  for (int y = 0; y < kH; ++y)
    for (int x = static_cast<int>(cx) + 5; x < kW; ++x) m.at(x, y) = 255;
  const int nm = g_det.extract_dark_centre_contour(f, roi, 100, pts, 400, m);
  CHECK(nm > 20);
  CHECK(nm < n);
  for (int i = 0; i < nm; ++i) {
    CHECK(pts[i].x < cx + 5.0F);
    DOUBLES_EQUAL(r, std::hypot(pts[i].x - cx, pts[i].y - cy), 0.8);
  }
}

TEST(Detector, ContourOfADetectorIsTheContourOnItsOwnWorkspace) {
  static aarvis::detector::ContourWorkspace ws;  // ~2.8 MB: static
  auto f = frame();
  synth::sky(f, 180, 180);
  synth::draw_disc(f, 150.3F, 118.7F, 20.0F, 20);
  auto m = clear_mask();
  for (int y = 0; y < kH; ++y)
    for (int x = 155; x < kW; ++x) m.at(x, y) = 255;
  const aarvis::imaging::Rect roi{50, 50, 200, 140};
  ContourPoint a[400];
  ContourPoint b[400];
  const int na = g_det.extract_dark_centre_contour(f, roi, 100, a, 400, m);
  // Another detector's call in between leaves nothing behind in g_det.
  ContourPoint c[400];
  CHECK(g_tm_only.extract_dark_centre_contour(f, aarvis::imaging::Rect{0, 0, 100, 100}, 250, c,
                                              400) >= 0);
  const int nb = aarvis::detector::extract_dark_centre_contour(ws, f, roi, 100, b, 400, m);
  CHECK(na > 20);
  LONGS_EQUAL(nb, na);
  for (int i = 0; i < na; ++i) {
    DOUBLES_EQUAL(b[i].x, a[i].x, 0.0);
    DOUBLES_EQUAL(b[i].y, a[i].y, 0.0);
  }
}

TEST(Detector, ConfigureInPlaceEmptiesTheBankAndAppliesClampedConfig) {
  static Detector det{DetectorConfig{}};
  CHECK(det.add_template(synth::render_template(60.0F)));
  auto m = clear_mask();
  CHECK(det.set_probe_mask(m));
  DetectorConfig c;
  c.cc_thr = 0.6F;
  c.candidates_per_template = 99;  // clamped to the capacity
  det.configure(c);
  LONGS_EQUAL(0, det.template_count());
  DOUBLES_EQUAL(0.6, det.config().cc_thr, 1e-6);
  LONGS_EQUAL(aarvis::detector::kMaxCandidatesPerTemplate, det.config().candidates_per_template);
  const Detection r = det.detect(frame());
  CHECK(r.tm_reason == Reject::NoTemplates);
}
