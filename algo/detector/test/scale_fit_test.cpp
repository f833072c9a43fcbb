// The drogue model measured from templates, and the scale fit on every edge
// of it: a painted rim band as bright as the sky must not move the outer
// radius onto the band's inner edge (issue 17), a partial view must still
// measure it, and a bad model is refused.
#include <cmath>
#include <cstdio>

#include "aarvis/detector/drogue_model.hpp"
#include "aarvis/detector/scale_fit.hpp"
#include "aarvis/imaging/image.hpp"
#include "alloc_guard.hpp"

#include <CppUTest/TestHarness.h>

namespace {
using aarvis::detector::DrogueModel;
using aarvis::detector::EdgePolarity;
using aarvis::detector::ModelError;

aarvis::imaging::FixedImage<std::uint8_t, 640, 480> g_img;
aarvis::imaging::FixedImage<std::uint8_t, 640, 480> g_mask;
aarvis::imaging::FixedImage<std::uint8_t, 512, 512> g_tmpl;
aarvis::detector::ModelBuilder g_builder;
aarvis::detector::ScaleFitter g_fitter;

// The drogue, radially: dark throat (r < 0.158 R), bright metal
// coupling ring to 0.25 R, canopy with 18 dark ribs to 0.909 R, a bright
// painted band with six dark marks to R, then the sky (brighter than the
// canopy, about as bright as the band).
float banded(float r_over_R, float ang) {
  if (r_over_R < 0.158F) return 18.0F;
  if (r_over_R < 0.25F) return 205.0F;
  if (r_over_R < 0.909F) {
    const float rib = std::fabs(std::sin(9.0F * ang));
    return rib < 0.08F ? 60.0F : 105.0F + 20.0F * r_over_R;
  }
  if (r_over_R < 1.0F) {
    const float mark = std::fabs(std::sin(3.0F * ang));
    return mark < 0.1F ? 40.0F : 228.0F;
  }
  return -1.0F;  // background
}

// Anti-aliased (4 x 4) drogue of outer radius R at (cx, cy) over `sky`.
template <typename Img>
void render(Img& img, int w, int h, float cx, float cy, float R, float sky) {
  CHECK(img.resize(w, h));
  auto v = img.view();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float acc = 0.0F;
      for (int sy = 0; sy < 4; ++sy) {
        for (int sx = 0; sx < 4; ++sx) {
          const float px = static_cast<float>(x) + (static_cast<float>(sx) + 0.5F) / 4.0F - 0.5F;
          const float py = static_cast<float>(y) + (static_cast<float>(sy) + 0.5F) / 4.0F - 0.5F;
          const float g = banded(std::hypot(px - cx, py - cy) / R, std::atan2(py - cy, px - cx));
          acc += g < 0.0F ? sky : g;
        }
      }
      v.at(x, y) = static_cast<std::uint8_t>(std::lround(acc / 16.0F));
    }
  }
}

DrogueModel banded_model() {
  DrogueModel m;
  m.inner_count = 3;
  m.inner[0] = {0.909F, EdgePolarity::BrighterOutward};
  m.inner[1] = {0.25F, EdgePolarity::DarkerOutward};
  m.inner[2] = {0.158F, EdgePolarity::BrighterOutward};
  return m;
}
}  // namespace

TEST_GROUP(DrogueModel){};

TEST(DrogueModel, TheBankGivesTheBandTheRingAndTheThroatWithTheirPolarity) {
  g_builder.clear();
  for (const int side : {30, 48, 80, 130, 210, 340}) {
    // The template: the drogue's bounding square, over a bright sky.
    const float R = 0.5F * static_cast<float>(side);
    render(g_tmpl, side, side, R - 0.5F, R - 0.5F, R, 235.0F);
    CHECK(g_builder.add_template(g_tmpl.view()));
  }
  CHECK_EQUAL(4, g_builder.usable_templates());  // radius 15 and 24 < 30
  const DrogueModel m = g_builder.build();
  CHECK(aarvis::detector::check_model(m, nullptr) == ModelError::Ok);
  const DrogueModel want = banded_model();
  CHECK_EQUAL(want.inner_count, m.inner_count);
  for (int i = 0; i < want.inner_count; ++i) {
    DOUBLES_EQUAL(want.inner[i].fraction, m.inner[i].fraction, 0.012);
    CHECK(want.inner[i].polarity == m.inner[i].polarity);
  }
}

TEST(DrogueModel, ALooseCropHasItsOuterEdgeMeasured) {
  // aarvis-sim's crops: the diameter + 4 px, over a dark tanker.
  g_builder.clear();
  for (const int d : {70, 120, 200, 300}) {
    const int side = d + 4;
    const float c = 0.5F * static_cast<float>(side) - 0.5F;
    render(g_tmpl, side, side, c, c, 0.5F * static_cast<float>(d), 60.0F);
    CHECK(g_builder.add_template(g_tmpl.view()));
    DOUBLES_EQUAL(0.5 * d, g_builder.edges_of(g_builder.templates() - 1).outer_px, 0.4);
  }
  const DrogueModel m = g_builder.build();
  CHECK_EQUAL(3, m.inner_count);
  DOUBLES_EQUAL(0.909, m.inner[0].fraction, 0.008);
  DOUBLES_EQUAL(0.158, m.inner[2].fraction, 0.008);
}

TEST(DrogueModel, BadModelsAreRefusedWithTheEdgeNamed) {
  DrogueModel m = banded_model();
  int bad = -1;
  CHECK(aarvis::detector::check_model(m, &bad) == ModelError::Ok);
  m.inner[1].fraction = 0.95F;
  CHECK(aarvis::detector::check_model(m, &bad) == ModelError::NotDescending);
  CHECK_EQUAL(1, bad);
  m = banded_model();
  m.inner[2].fraction = 0.23F;
  CHECK(aarvis::detector::check_model(m, &bad) == ModelError::TooClose);
  CHECK_EQUAL(2, bad);
  m = banded_model();
  m.inner[0].fraction = 0.99F;
  CHECK(aarvis::detector::check_model(m, &bad) == ModelError::FractionOutOfRange);
  m = banded_model();
  m.inner[2].polarity = EdgePolarity::Any;
  CHECK(aarvis::detector::check_model(m, &bad) == ModelError::BadPolarity);
  m.inner_count = 9;
  CHECK(aarvis::detector::check_model(m, &bad) == ModelError::TooManyEdges);
}

TEST_GROUP(ScaleFit){};

TEST(ScaleFit, TheBandAsBrightAsTheSkyDoesNotPullTheRadiusInward) {
  const float R = 71.3F;
  render(g_img, 640, 480, 301.4F, 222.7F, R, 232.0F);
  // One assumed edge (an empty model: the outer edge alone, what the rim
  // fit before the drogue model did) takes the band's inner edge, the step
  // it sees.
  const auto rim = g_fitter.fit(g_img.view(), 301.4F, 222.7F, 0.91F * R, {}, DrogueModel{});
  CHECK(rim.ok);
  DOUBLES_EQUAL(0.909 * R, rim.radius, 0.01 * R);
  // Started from that wrong radius and a centre 1.5 px off, the model fit
  // finds the outer radius and the centre.
  aarvis::test::AllocGuard guard;
  const auto fit = g_fitter.fit(g_img.view(), 302.9F, 221.9F, rim.radius, {}, banded_model());
  CHECK(fit.ok);
  DOUBLES_EQUAL(R, fit.radius, 0.004 * R);
  DOUBLES_EQUAL(301.4, fit.cx, 0.3);
  DOUBLES_EQUAL(222.7, fit.cy, 0.3);
  CHECK(fit.edges_seen >= 3);
  CHECK(fit.rms_px < 0.5F);
  CHECK(fit.ellipticity < 0.01F);
  // The outline seen best, for the ellipse pose: its points lie on a circle
  // of that edge's radius.
  float f = 0.0F;
  const int e = g_fitter.strongest_edge(&f);
  CHECK(e >= 0);
  aarvis::detector::ContourPoint pts[aarvis::detector::kScaleRays];
  const int n = g_fitter.edge_points(e, pts, aarvis::detector::kScaleRays);
  CHECK(n >= 24);
  for (int i = 0; i < n; ++i) {
    DOUBLES_EQUAL(f * R, std::hypot(pts[i].x - 301.4F, pts[i].y - 222.7F), 0.6);
  }
  CHECK_EQUAL(0, guard.allocations());
}

TEST(ScaleFit, AtRangeTheCombSlidByOneEdgeLosesToTheRightScale) {
  // 47 px radius (the banded drogue at 7.6 m): the band is 4 px wide and
  // the throat and ring edges are 7 and 13 px out, within the comb's slack
  // of a comb slid onto the band's inner edge; the located edges decide.
  for (const float start : {1.0F, 0.91F, 1.1F}) {
    const float R = 47.0F;
    render(g_img, 640, 480, 324.2F, 222.1F, R, 232.0F);
    const auto fit =
        g_fitter.fit(g_img.view(), 324.9F, 221.6F, start * R, {}, banded_model());
    CHECK(fit.ok);
    DOUBLES_EQUAL(R, fit.radius, 0.005 * R);
  }
}

TEST(ScaleFit, AHalfHiddenOrHalfOutsideDrogueIsStillMeasured) {
  const float R = 90.0F;
  // Half of it below the frame's bottom edge.
  render(g_img, 640, 480, 320.0F, 470.0F, R, 232.0F);
  auto fit = g_fitter.fit(g_img.view(), 320.0F, 470.0F, 1.08F * R, {}, banded_model());
  CHECK(fit.ok);
  DOUBLES_EQUAL(R, fit.radius, 0.006 * R);
  // Whole in the frame, the probe mask over its lower half.
  render(g_img, 640, 480, 320.0F, 240.0F, R, 232.0F);
  CHECK(g_mask.resize(640, 480));
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) g_mask.view().at(x, y) = y > 250 ? 255 : 0;
  }
  fit = g_fitter.fit(g_img.view(), 320.0F, 240.0F, 0.93F * R, g_mask.view(), banded_model());
  CHECK(fit.ok);
  DOUBLES_EQUAL(R, fit.radius, 0.006 * R);
}

TEST(ScaleFit, AnotherDrogueDoesNotLineUpWithTheModel) {
  // The standard drogue's model (band inner edge at 0.908, collar at 0.387
  // and 0.328) on the banded drogue: the comb lines up poorly, so the
  // ambiguity or the edge bias says so.
  DrogueModel other;
  other.inner_count = 3;
  other.inner[0] = {0.908F, EdgePolarity::BrighterOutward};
  other.inner[1] = {0.387F, EdgePolarity::DarkerOutward};
  other.inner[2] = {0.328F, EdgePolarity::BrighterOutward};
  render(g_img, 640, 480, 320.0F, 240.0F, 80.0F, 232.0F);
  const auto right = g_fitter.fit(g_img.view(), 320.0F, 240.0F, 80.0F, {}, banded_model());
  const auto wrong = g_fitter.fit(g_img.view(), 320.0F, 240.0F, 80.0F, {}, other);
  CHECK(right.ok);
  CHECK(!wrong.ok || wrong.edges_seen < right.edges_seen);
}

TEST(ScaleFit, NoDrogueOrBadInputGivesNoAnswer) {
  CHECK(g_img.resize(640, 480));
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) g_img.view().at(x, y) = 128;
  }
  CHECK_FALSE(g_fitter.fit(g_img.view(), 320.0F, 240.0F, 60.0F, {}, banded_model()).ok);
  CHECK_FALSE(g_fitter.fit(g_img.view(), NAN, 240.0F, 60.0F, {}, banded_model()).ok);
  CHECK_FALSE(g_fitter.fit(g_img.view(), 320.0F, 240.0F, 0.0F, {}, banded_model()).ok);
  DrogueModel bad = banded_model();
  bad.inner[0].fraction = 2.0F;
  render(g_img, 640, 480, 320.0F, 240.0F, 80.0F, 232.0F);
  CHECK_FALSE(g_fitter.fit(g_img.view(), 320.0F, 240.0F, 80.0F, {}, bad).ok);
}
