// Test 2 (paper sec. 5.1.2): the limits of tracking and of each pose
// estimator, played through the flight firmware by the replay core.
//   Straight moves at 400 / 1000 / 2000 mm/s along each axis: tracking holds
//   (lost only while out of view or > 80 % occluded, nothing wrong flagged
//   valid) at every speed.
//   Waves at +-5 / 10 / 20 deg: accuracy holds (RMSE per axis within the
//   paper's light-approach figures 5.5 / 1.3 / 1.6 cm, tracking holds) to at
//   least +-10 deg with the homography pose and to +-20 deg with the ellipse.
//   Spiral: tracking holds to at least 80 % occlusion, never a wrong position
//   flagged valid.
// Both estimators run on every scenario; every run prints a RUN line.
#include <cstdio>
#include <string>

#include "eval_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;
using eval::fmt;
using eval::gate;

namespace {

eval::EvalRun play(const char* name, const char* estimator) {
  sim::Options opt;
  opt.rate_hz = 60.0;
  eval::EvalRun r = eval::evaluate(eval::scratch_root(AARVIS_EVAL_SCRATCH_DEFAULT),
                                   AARVIS_SOURCE_DIR, name, opt, estimator);
  std::printf("%s\n", eval::format_run(r).c_str());
  CHECK(r.frames > 100);
  return r;
}

bool tracking_holds(const eval::EvalRun& r) { return r.lost_unexcused == 0 && r.wrong_valid == 0; }

std::string tracking_figure(const eval::EvalRun& r) {
  return std::to_string(r.lost_unexcused) + " lost in view, " + std::to_string(r.wrong_valid) +
         " wrong valid";
}

// Light-approach paper figures: the accuracy the paper calls "robust and accurate".
constexpr double kAccuracyCm[3] = {5.5, 1.3, 1.6};

bool accurate(const eval::EvalRun& r) {
  for (int a = 0; a < 3; ++a) {
    if (100.0 * r.summary.rmse_m[a] > kAccuracyCm[a]) return false;
  }
  return tracking_holds(r) && r.summary.rmse_samples > 0;
}

std::string accuracy_figure(const eval::EvalRun& r) {
  char b[160];
  (void)std::snprintf(b, sizeof b, "RMSE %.2f / %.2f / %.2f cm, %d lost in view, %d wrong valid",
                      100 * r.summary.rmse_m[0], 100 * r.summary.rmse_m[1],
                      100 * r.summary.rmse_m[2], r.lost_unexcused, r.wrong_valid);
  return b;
}

}  // namespace

TEST_GROUP(EvalLimits){};

TEST(EvalLimits, TrackingHoldsAtAllSpeeds) {
  bool ok = true;  // every gate is evaluated and printed before the test fails on any
  for (const char* axis : {"x", "y", "z"}) {
    for (const char* speed : {"400", "1000", "2000"}) {
      const std::string name = std::string(axis) + "-" + speed;
      const eval::EvalRun h = play(name.c_str(), "homography");
      const eval::EvalRun e = play(name.c_str(), "ellipse");
      ok &= gate("test2.speed_tracking_holds." + name, tracking_holds(h), tracking_figure(h),
                 "0, 0");
      // Reported, not gated: where the ellipse pose loses accuracy on the same frames.
      std::printf("GATE|test2.speed_ellipse.%s|%s|report|INFO\n", name.c_str(),
                  accuracy_figure(e).c_str());
    }
  }
  CHECK_TEXT(ok, "a gate failed: see the GATE lines");
}

TEST(EvalLimits, HomographyAccurateToTenDegreesEllipseToTwenty) {
  bool ok = true;
  for (const int deg : {5, 10, 20}) {
    const std::string name = "wave-" + std::to_string(deg);
    const eval::EvalRun h = play(name.c_str(), "homography");
    const eval::EvalRun e = play(name.c_str(), "ellipse");
    if (deg <= 10) {
      ok &= gate("test2.wave_homography_accurate." + name, accurate(h), accuracy_figure(h),
                 "RMSE <= 5.5/1.3/1.6 cm, 0, 0");
    } else {
      std::printf("GATE|test2.wave_homography.%s|%s|report|INFO\n", name.c_str(),
                  accuracy_figure(h).c_str());
    }
    ok &= gate("test2.wave_ellipse_accurate." + name, accurate(e), accuracy_figure(e),
               "RMSE <= 5.5/1.3/1.6 cm, 0, 0");
  }
  CHECK_TEXT(ok, "a gate failed: see the GATE lines");
}

TEST(EvalLimits, TrackingHoldsToEightyPercentOcclusion) {
  bool ok = true;
  for (const char* est : {"homography", "ellipse"}) {
    const eval::EvalRun r = play("spiral", est);
    // The claim needs a run that reaches 80 % occlusion with the centre in the image.
    ok &= gate(std::string("test2.spiral_reaches_80.") + est, r.max_occlusion >= 0.8,
               fmt("max %.0f %% occluded", 100 * r.max_occlusion), ">= 80 %");
    ok &= gate(std::string("test2.spiral_occlusion_80.") + est, r.lost_unexcused == 0,
               std::to_string(r.lost_unexcused) + " frames lost below 80 % occlusion (max " +
                   fmt("%.0f %%", 100 * r.max_occlusion_valid) + " occluded while tracked)",
               "0");
    ok &= gate(std::string("test2.spiral_no_wrong_valid.") + est, r.wrong_valid == 0,
               std::to_string(r.wrong_valid) + " frames (max " +
                   fmt("%.1f cm", 100 * r.max_error_m) + ")",
               "0 frames > 25 cm");
  }
  CHECK_TEXT(ok, "a gate failed: see the GATE lines");
}
