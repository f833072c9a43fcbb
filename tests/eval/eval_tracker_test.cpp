// Tests 1 and 3, on the tracker in-process (simulator frames, the
// board's tracker configuration, oracle initialisation from the truth).
//
// Test 1: masks M and P. With them the tracker holds on sequences with
//         background change (straight moves over the hangar) and probe
//         occlusion (spiral); without them it fails on them.
// Test 3: switching criteria. Each fires on its own situation (MAE^jmax on an
//         appearance change, the ROI jump on a wrong lock, % pixels on leaving
//         the view), and the tracker is not lost before it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "aarvis/sim/random.hpp"
#include "aarvis/sim/scenario.hpp"
#include "eval_support.hpp"
#include "tracker_eval.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;
using eval::gate;

namespace {

const std::string kSource = AARVIS_SOURCE_DIR;

// Sequences of the paper's test 1: basic motions over a changing background
// and the spiral with probe occlusion.
struct MaskSequence {
  const char* name;
  std::optional<sim::BackgroundKind> background;
};
const MaskSequence kMaskSequences[] = {
    {"y-1000", std::nullopt},  // hangar
    {"y-1000", sim::BackgroundKind::Tanker},
    {"z-1000", std::nullopt},
    {"z-1000", sim::BackgroundKind::Tanker},
    {"wave-10", std::nullopt},  // inclination: the centre is not well perceived
    {"spiral", std::nullopt},   // probe occlusion
};

tracker::Tracker& tracker_instance() {
  static tracker::Tracker t{tracker::TrackerConfig{}};
  return t;
}

}  // namespace

TEST_GROUP(EvalMasks){};

TEST(EvalMasks, WithMasksTheTrackerHoldsWithoutThemItFails) {
  int failures_with = 0;
  int failures_without = 0;
  int sequences_failing_without = 0;
  for (const MaskSequence& seq : kMaskSequences) {
    const eval::MaskRun with = eval::run_masks(kSource, seq.name, true, seq.background);
    const eval::MaskRun without = eval::run_masks(kSource, seq.name, false, seq.background);
    std::printf("%s\n%s\n", eval::format_mask_run(with).c_str(),
                eval::format_mask_run(without).c_str());
    CHECK(with.frames > 100);
    failures_with += with.failures();
    failures_without += without.failures();
    if (without.failures() > 0) ++sequences_failing_without;
    std::printf("GATE|test1.sequence.%s|with %d / without %d failures|report|INFO\n",
                with.scenario.c_str(), with.failures(), without.failures());
  }
  bool ok = gate("test1.with_masks_holds", failures_with == 0,
                 std::to_string(failures_with) + " failures", "0");
  ok &= gate("test1.without_masks_fails", failures_without > 0,
             std::to_string(failures_without) + " failures on " +
                 std::to_string(sequences_failing_without) + " of " +
                 std::to_string(sizeof kMaskSequences / sizeof kMaskSequences[0]) + " sequences",
             "> 0");
  CHECK_TEXT(ok, "a gate failed: see the GATE lines");
}

namespace {

struct CriterionRun {
  int event_frame = -1;  // first frame of the situation
  int lost_frame = -1;   // frame the tracker declared L = 1
  tracker::Criterion first = tracker::Criterion::None;
  std::uint8_t fired = 0;
  double frac_inside_at_loss = 1.0;
  double mae_coarse = 0.0;      // at the loss frame
  double in_image_share = 0.0;  // at the loss frame
  double max_mae_before = 0.0;  // largest MAE^jmax while tracking before the event
  double mae_gain = 1.0;        // gain of thrA's photometric model at the loss frame
  double mae_at_event = 0.0;    // MAE^jmax on the event frame (lost or not)
};

enum class Situation { AppearanceChange, WrongLock, LeavesView };

// The drogue held still at 4 m in the image centre (y-400's first pose, hangar
// background, the camera effects on); from frame 30 on, the situation.
// paper_illumination: the paper's brightness constancy instead of the
// board's gain-bias; band >= 0 overrides TrackerConfig::mae_photometric_band.
CriterionRun run_situation(Situation s, bool paper_illumination = false, float band = -1.0f) {
  sim::Options opt;
  opt.rate_hz = 60.0;
  auto sc = sim::Scenario::make("y-400", opt);
  tracker::Tracker& trk = tracker_instance();
  tracker::TrackerConfig cfg = eval::board_tracker_config(kSource);
  if (paper_illumination) cfg.illumination = tracker::Illumination::None;
  if (band >= 0.0f) cfg.mae_photometric_band = band;
  CHECK(trk.configure(cfg));
  (void)trk.set_probe_mask(sc->probe_mask());
  std::vector<std::uint8_t> px(static_cast<std::size_t>(sc->width()) *
                               static_cast<std::size_t>(sc->height()));
  const imaging::ImageU8 frame(px.data(), sc->width(), sc->height());
  const pose::CameraIntrinsics& k = sc->intrinsics();
  CriterionRun out;
  out.event_frame = 30;
  for (int i = 0; i < 200; ++i) {
    sim::RelativePose p = sc->pose(0);
    p.t_s = i / 60.0;
    if (s == Situation::WrongLock && i >= out.event_frame) {
      // The image jumps by 3 thrB (24 px) to the right between two frames.
      p.drogue_cam.x() += 24.0 * p.drogue_cam.z() / k.fx;
    }
    if (s == Situation::LeavesView && i >= out.event_frame) {
      // Drifts right at 3 px per frame until it has left the image.
      p.drogue_cam.x() += 3.0 * (i - out.event_frame + 1) * p.drogue_cam.z() / k.fx;
    }
    sim::TruthRow t;
    sc->renderer().render(p, nullptr, i, frame, t);
    if (s == Situation::AppearanceChange && i >= out.event_frame) {
      // A sun glint on the metal coupling, from one frame to the next: a
      // saturated bloom over the drogue's centre (255 to 0.45 of the
      // radius, fading out by 0.7), so the black centre is no longer seen
      // (the paper's appearance change, fig. 12 frame 2782) and a third of
      // the drogue shows something the template does not. Not an exposure
      // change: the rest of the drogue keeps its grey levels.
      const tracker::RoiF r = eval::truth_roi(t);
      const double cx = r.x + 0.5 * r.width;
      const double cy = r.y + 0.5 * r.height;
      const double radius = 0.5 * r.width;
      for (int y = static_cast<int>(r.y); y < static_cast<int>(r.y + r.height); ++y) {
        for (int x = static_cast<int>(r.x); x < static_cast<int>(r.x + r.width); ++x) {
          if (x < 0 || y < 0 || x >= frame.width() || y >= frame.height()) continue;
          const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy) / radius;
          const double w = std::clamp((0.7 - d) / 0.25, 0.0, 1.0);
          std::uint8_t& v = frame.row(y)[x];
          v = static_cast<std::uint8_t>(std::lround(v + w * (255.0 - v)));
        }
      }
    }
    if (i == 0) {
      LONGS_EQUAL(static_cast<int>(tracker::InitStatus::Ok),
                  static_cast<int>(trk.init(frame, eval::truth_roi(t))));
      continue;
    }
    const tracker::TrackResult res = trk.step(frame);
    if (i == out.event_frame) out.mae_at_event = static_cast<double>(res.mae_coarse);
    if (res.lost) {
      out.lost_frame = i;
      out.first = res.criterion;
      out.fired = res.fired;
      out.frac_inside_at_loss = t.frac_inside;
      out.mae_coarse = static_cast<double>(res.mae_coarse);
      out.in_image_share = static_cast<double>(res.in_image_share);
      out.mae_gain = static_cast<double>(res.mae_gain);
      break;
    }
    if (i < out.event_frame) {
      out.max_mae_before = std::fmax(out.max_mae_before, static_cast<double>(res.mae_coarse));
    }
  }
  return out;
}

const char* name_of(tracker::Criterion c) {
  switch (c) {
    case tracker::Criterion::None:
      return "none";
    case tracker::Criterion::MaeCoarse:
      return "mae";
    case tracker::Criterion::RoiJump:
      return "jump_xy";
    case tracker::Criterion::RoiScaleJump:
      return "jump_w";
    case tracker::Criterion::InImageShare:
      return "pixels";
    case tracker::Criterion::Diverged:
      return "diverged";
    default:
      return "other";
  }
}

void report(const char* what, const CriterionRun& r) {
  std::printf(
      "CRITERION|%s|event=%d|lost=%d|first=%s|fired=0x%02x|frac_inside=%.2f|mae=%.1f|"
      "share=%.2f|max_mae_before=%.1f|mae_gain=%.2f|mae_at_event=%.1f\n",
      what, r.event_frame, r.lost_frame, name_of(r.first), r.fired, r.frac_inside_at_loss,
      r.mae_coarse, r.in_image_share, r.max_mae_before, r.mae_gain, r.mae_at_event);
}

}  // namespace

TEST_GROUP(EvalCriteria){};

TEST(EvalCriteria, MaeFiresOnAnAppearanceChange) {
  const CriterionRun r = run_situation(Situation::AppearanceChange);
  report("appearance_change", r);

  bool ok =
      gate("test3.lost_only_at_event.appearance", r.lost_frame < 0 || r.lost_frame >= r.event_frame,
           "lost at " + std::to_string(r.lost_frame), ">= " + std::to_string(r.event_frame));
  const bool mae = r.lost_frame >= r.event_frame &&
                   (r.fired & tracker::criterion_bit(tracker::Criterion::MaeCoarse)) != 0;
  ok &= gate("test3.mae_fires_on_appearance_change", mae,
             std::string("lost=") + std::to_string(r.lost_frame) + " first=" + name_of(r.first),
             "MAE^jmax fires at/after frame 30");
  // For the record: the same situation with the free gain-bias fit (no
  // band: the gain collapses to its clamp and explains the glint away) and
  // with the paper's plain brightness constancy (no fit).
  report("appearance_change_free_gain", run_situation(Situation::AppearanceChange, false, 0.0f));
  const CriterionRun paper = run_situation(Situation::AppearanceChange, true);
  report("appearance_change_illumination_none", paper);
  CHECK_TEXT(ok, "a gate failed: see the GATE lines");
}

TEST(EvalCriteria, RoiJumpFiresOnAWrongLock) {
  const CriterionRun r = run_situation(Situation::WrongLock);
  report("wrong_lock", r);
  bool ok = gate("test3.lost_only_at_event.jump", r.lost_frame < 0 || r.lost_frame >= r.event_frame,
                 "lost at " + std::to_string(r.lost_frame), ">= " + std::to_string(r.event_frame));
  const bool jump = r.lost_frame == r.event_frame && r.first == tracker::Criterion::RoiJump;
  ok &= gate("test3.jump_fires_on_wrong_lock", jump,
             std::string("lost=") + std::to_string(r.lost_frame) + " first=" + name_of(r.first),
             "dpos fires first, on frame 30");
  CHECK_TEXT(ok, "a gate failed: see the GATE lines");
}

TEST(EvalCriteria, PixelShareFiresOnLeavingTheView) {
  const CriterionRun r = run_situation(Situation::LeavesView);
  report("leaves_view", r);
  bool ok =
      gate("test3.lost_only_at_event.pixels", r.lost_frame < 0 || r.lost_frame >= r.event_frame,
           "lost at " + std::to_string(r.lost_frame), ">= " + std::to_string(r.event_frame));
  // Lost by the pixel share, and only once most of the drogue is out.
  const bool pixels = r.lost_frame > r.event_frame && r.first == tracker::Criterion::InImageShare &&
                      r.frac_inside_at_loss < 0.5;
  ok &= gate("test3.pixels_fires_on_leaving_view", pixels,
             std::string("first=") + name_of(r.first) +
                 " frac_inside=" + eval::fmt("%.2f", r.frac_inside_at_loss),
             "% pixels fires first, < 50 % inside");
  CHECK_TEXT(ok, "a gate failed: see the GATE lines");
}
