// Approach tests (paper sec. 5.2): the light and moderate approaches
// played through the flight firmware by the replay core (aarvis_replay_core),
// gated on the paper's figures:
//   RMSE per axis at most the paper's (light 5.5 / 1.3 / 1.6 cm, moderate
//   8.6 / 5.7 / 6.1 cm over the whole run, out-of-view spell included);
//   lost only while out of view or more than 80 % occluded;
//   recovery within 10 frames of the centre being back in view and at least
//   half visible (the paper took about 60);
//   no frame valid with an error above 25 cm;
//   no valid frame with an error above its protection level, and at least
//   98 % (light) / 95 % (moderate) of the in-view frames valid (issue 18);
//   range bias |mean(x_est / x_true) - 1| <= 0.5 % over the valid frames
//   (issue 17).
// The same approaches on the simulator's other drogue designs (issue 17:
// banded, plain, dark-band, each on its natural sky with the board file's
// diameters set to the design's and the drogue model measured from the
// design's template bank, as a flight-test engineer would set up a new
// drogue): the same gates but availability, which is printed.
#include <cmath>
#include <cstdio>
#include <string>

#include "eval_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;
using eval::fmt;
using eval::gate;

namespace {

void approach_gates(const char* name, const double paper_cm[3], double min_availability,
                    const char* design = "standard") {
  sim::Options opt;
  opt.rate_hz = 60.0;
  opt.seed = 1;
  opt.design = design;
  const eval::EvalRun r = eval::evaluate(eval::scratch_root(AARVIS_EVAL_SCRATCH_DEFAULT),
                                         AARVIS_SOURCE_DIR, name, opt, "homography");
  std::printf("%s\n", eval::format_run(r).c_str());
  CHECK(r.frames > 1000);
  CHECK(r.summary.rmse_samples > 0);
  const std::string standard = "standard";
  const std::string id =
      std::string("approach.") + (design == standard ? "" : std::string(design) + ".") + name;
  const char* axes[3] = {"x", "y", "z"};
  // Every gate is evaluated and printed before the test fails on any.
  bool ok = true;
  for (int a = 0; a < 3; ++a) {
    const double cm = 100.0 * r.summary.rmse_m[a];
    ok &= gate(id + ".rmse_" + axes[a], cm <= paper_cm[a], fmt("%.2f cm", cm),
               fmt("<= %.1f cm", paper_cm[a]));
  }
  ok &= gate(id + ".lost_only_out_of_view", r.lost_unexcused == 0,
             std::to_string(r.lost_unexcused) + " frames (first " +
                 std::to_string(r.first_unexcused) + ")",
             "0");
  ok &= gate(id + ".recovery_10_frames", r.max_recovery_frames <= 10,
             std::to_string(r.max_recovery_frames) + " frames (at " +
                 std::to_string(r.worst_recovery_frame) + ")",
             "<= 10 frames");
  ok &= gate(id + ".no_wrong_valid", r.wrong_valid == 0,
             std::to_string(r.wrong_valid) + " frames (max error " +
                 fmt("%.1f cm", 100.0 * r.max_error_m) + ")",
             "0 frames > 25 cm");
  // Integrity (docs/integrity.md): no valid frame outside its protection
  // level, and the share of in-view frames that are valid.
  ok &= gate(id + ".no_misleading", r.misleading == 0,
             std::to_string(r.misleading) + " frames (PL x median " +
                 fmt("%.1f cm", 100.0 * r.pl_x_median_m) + ", p99 " +
                 fmt("%.1f cm", 100.0 * r.pl_x_p99_m) + ")",
             "0 frames with error > PL");
  ok &= gate(id + ".range_bias", std::fabs(r.range_bias) <= 0.005 && r.range_bias_samples > 0,
             fmt("%+.3f %%", 100.0 * r.range_bias) + " (" + std::to_string(r.range_bias_samples) +
                 " valid frames)",
             "mean(x_est / x_true) - 1 within 0.5 %");
  // The output the FC steers on (DROGUE_POS: the filtered estimate, its PL
  // and Valid flag) against the truth at its instant: never valid outside
  // its bound or the alert limit, and valid on the in-view frames.
  const replay::IntegrityCounts& out = r.summary.output;
  ok &= gate(id + ".output_no_hazardous", out.hazardous == 0 && out.valid > 0,
             std::to_string(out.hazardous) + " of " + std::to_string(out.valid) + " valid cycles",
             "0 valid DROGUE_POS > 25 cm off");
  ok &= gate(id + ".output_no_misleading", out.misleading == 0,
             std::to_string(out.misleading) + " cycles (PL x median " +
                 fmt("%.1f cm", 100.0 * out.pl_median_m[0]) + ", p99 " +
                 fmt("%.1f cm", 100.0 * out.pl_p99_m[0]) + ")",
             "0 valid DROGUE_POS with error > PL");
  const std::string availability = fmt("%.1f %%", 100.0 * out.availability()) + " (" +
                                   std::to_string(out.available) + " of " +
                                   std::to_string(out.in_view) + " in view)";
  if (min_availability > 0.0) {
    ok &= gate(id + ".availability", out.availability() >= min_availability, availability,
               fmt(">= %.0f %% of in-view frames with DROGUE_POS valid", 100.0 * min_availability));
  } else {
    std::printf("GATE|%s.availability|%s|-|INFO\n", id.c_str(), availability.c_str());
  }
  // The raw measurements' share (DROGUE_RAW valid): reported, not gated.
  std::printf("GATE|%s.measurement_availability|%s|-|INFO\n", id.c_str(),
              (fmt("%.1f %%", 100.0 * r.availability()) + " (" + std::to_string(r.available) +
               " of " + std::to_string(r.in_view) + " in view; " +
               std::to_string(r.over_alert) + " found but not valid)")
                  .c_str());
  CHECK_TEXT(ok, "a gate failed: see the GATE lines (tests/eval, docs/evaluation.md)");
}

}  // namespace

TEST_GROUP(EvalApproach){};

TEST(EvalApproach, LightTurbulence) {
  const double paper[3] = {5.5, 1.3, 1.6};
  approach_gates("light", paper, 0.98);
}

TEST(EvalApproach, ModerateTurbulence) {
  const double paper[3] = {8.6, 5.7, 6.1};
  approach_gates("moderate", paper, 0.95);
}

TEST_GROUP(EvalApproachDesigns){};

TEST(EvalApproachDesigns, BandedLight) {
  const double paper[3] = {5.5, 1.3, 1.6};
  approach_gates("light", paper, 0.0, "banded");
}

TEST(EvalApproachDesigns, BandedModerate) {
  const double paper[3] = {8.6, 5.7, 6.1};
  approach_gates("moderate", paper, 0.0, "banded");
}

TEST(EvalApproachDesigns, PlainLight) {
  const double paper[3] = {5.5, 1.3, 1.6};
  approach_gates("light", paper, 0.0, "plain");
}

TEST(EvalApproachDesigns, PlainModerate) {
  const double paper[3] = {8.6, 5.7, 6.1};
  approach_gates("moderate", paper, 0.0, "plain");
}

TEST(EvalApproachDesigns, DarkBandLight) {
  const double paper[3] = {5.5, 1.3, 1.6};
  approach_gates("light", paper, 0.0, "dark-band");
}

TEST(EvalApproachDesigns, DarkBandModerate) {
  const double paper[3] = {8.6, 5.7, 6.1};
  approach_gates("moderate", paper, 0.0, "dark-band");
}
