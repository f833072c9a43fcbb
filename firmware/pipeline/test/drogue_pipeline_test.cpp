#include <cstdio>
// The joined pipeline on simulator frames: it must find the drogue, hold it
// with the tracker, put the position near the truth, and allocate nothing
// per cycle.
#include <cmath>
#include <memory>

#include "aarvis/pipeline/drogue_pipeline.hpp"
#include "aarvis/sim/scenario.hpp"
#include "alloc_guard.hpp"

// Last: CppUTest redefines `new` for leak detection.
#include <CppUTest/TestHarness.h>

using aarvis::executive::CycleInput;
using aarvis::executive::FrameCondition;
using aarvis::executive::Measurement;
using aarvis::pipeline::DroguePipeline;
using aarvis::executive::VisionState;
using aarvis::pipeline::Stage;
using aarvis::pipeline::PipelineConfig;

namespace {

DroguePipeline g_pipeline;  // several MB: static, as on the target
aarvis::imaging::FixedImage<std::uint8_t, 640, 480> g_frame;

struct RunStats {
  int frames = 0;
  int valid = 0;
  int tracked = 0;
  int first_found = -1;
  int visible_lost = 0;  // centre visible and inside, but no valid output
  double worst_error_m = 0;
  double sum_sq[3] = {0, 0, 0};
  std::size_t allocations = 0;
  int ellipse_frames = 0;  // positions from the ellipse pose
  std::uint32_t refreshes = 0;
  std::uint32_t losses = 0;
};

PipelineConfig sim_config(const aarvis::sim::Scenario& s) {
  PipelineConfig c;
  c.pose.drogue_diameter_m = 0.61;
  c.pose.centre_diameter_m = 0.20;
  c.detector.drogue_to_centre_ratio = 0.61F / 0.20F;
  (void)s;
  return c;
}

RunStats fly(const char* name, double duration_s, aarvis::pose::Estimator estimator,
             float refresh_scale = PipelineConfig{}.refresh_scale) {
  aarvis::sim::Options opt;
  opt.duration_s = duration_s;
  auto scenario = aarvis::sim::Scenario::make(name, opt);
  PipelineConfig config = sim_config(*scenario);
  config.estimator = estimator;
  config.refresh_scale = refresh_scale;
  config.refresh_force_scale =
      refresh_scale > config.refresh_force_scale ? refresh_scale : config.refresh_force_scale;
  const aarvis::pose::CameraModel camera(scenario->intrinsics());
  CHECK(g_pipeline.configure(config, camera, scenario->probe_mask()));
  auto templates = scenario->make_templates(10);
  for (const auto& t : templates) CHECK(g_pipeline.add_template(t.view()));

  RunStats st;
  CHECK(g_frame.resize(scenario->width(), scenario->height()));
  for (int i = 0; i < scenario->frame_count(); ++i) {
    aarvis::sim::TruthRow truth;
    scenario->render(i, g_frame.view(), truth);
    aarvis::hal::Frame frame;
    frame.luma = g_frame.view().data();
    frame.width = g_frame.width();
    frame.height = g_frame.height();
    frame.stride_bytes = g_frame.view().stride_bytes();
    frame.sequence = static_cast<std::uint32_t>(i);
    CycleInput in;
    in.frame = &frame;
    in.condition = FrameCondition::Fresh;
    Measurement m;
    aarvis::test::AllocGuard guard;
    g_pipeline.detect_or_track(in);
    g_pipeline.estimate_pose(m);
    st.allocations += guard.allocations();
    ++st.frames;
    if (g_pipeline.report().stage == Stage::Track && g_pipeline.report().found) ++st.tracked;
    const bool in_view = truth.centre_visible && truth.frac_inside > 0.99;
    if (m.valid) {
      ++st.valid;
      if (g_pipeline.report().pose_source == aarvis::pipeline::PoseSource::Ellipse)
        ++st.ellipse_frames;
      if (st.first_found < 0) st.first_found = i;
      double e2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double e = m.position_m[a] - truth.drogue_probe[a];
        st.sum_sq[a] += e * e;
        e2 += e * e;
      }
      st.worst_error_m = std::fmax(st.worst_error_m, std::sqrt(e2));
    } else if (in_view && st.first_found >= 0) {
      ++st.visible_lost;
    }
  }
  st.refreshes = g_pipeline.report().refreshes;
  st.losses = g_pipeline.report().losses;
  return st;
}

}  // namespace

TEST_GROUP(DroguePipeline){};

TEST(DroguePipeline, FindsTracksAndLocatesTheDrogueOnAStraightMove) {
  const RunStats st = fly("x-400", 3.0, aarvis::pose::Estimator::Homography);
  // Nothing is valid before the probe outline is learned (the power-up
  // window), then promptly.
  constexpr int kLearn = aarvis::pipeline::ProbeOutlineMonitor::kLearnFrames;
  CHECK(st.first_found >= kLearn - 1);
  CHECK(st.first_found <= kLearn + 1);
  // After the first detection every frame is tracked or re-detected.
  CHECK(st.valid >= st.frames - st.first_found - 1);
  CHECK(st.tracked >= st.frames / 2);
  LONGS_EQUAL(0, st.visible_lost);
  CHECK(st.worst_error_m < 0.25);
  LONGS_EQUAL(0, st.allocations);
}

TEST(DroguePipeline, TemplateRefreshHoldsTheTrackAsTheDrogueGrowsThreefold) {
  // x-2000: 6.5 m -> 2 m in 2.25 s, the drogue grows from 101 to ~330 px.
  const RunStats st = fly("x-2000", 2.3, aarvis::pose::Estimator::Homography);
  LONGS_EQUAL(aarvis::pipeline::ProbeOutlineMonitor::kLearnFrames - 1, st.first_found);
  LONGS_EQUAL(0, st.losses);
  LONGS_EQUAL(0, st.visible_lost);
  CHECK(st.refreshes >= 2);  // 1.4x steps over a 3.3x growth
  CHECK(st.worst_error_m < 0.05);
  LONGS_EQUAL(0, st.allocations);
  // With the template kept (no refresh): since the detection hand-off
  // measures the side on every edge of the drogue model (issue 17), the
  // kept template follows this 3.3x growth too (it ended the track when the
  // side came from the rim's outer edge alone); the refreshes must cost
  // nothing in accuracy.
  const RunStats kept = fly("x-2000", 2.3, aarvis::pose::Estimator::Homography, 100.0F);
  LONGS_EQUAL(0, kept.refreshes);
  std::printf("\nrefreshed: worst %.4f m; template kept: worst %.4f m, %u losses\n",
              st.worst_error_m, kept.worst_error_m, kept.losses);
  CHECK(st.worst_error_m <= kept.worst_error_m + 0.002);
}

TEST(DroguePipeline, EllipsePoseOnTheRefinedContourIsAsAccurateAsTheHomography) {
  const RunStats e = fly("x-400", 1.5, aarvis::pose::Estimator::Ellipse);
  CHECK(e.ellipse_frames >= e.valid * 9 / 10);
  const double rmse_x = std::sqrt(e.sum_sq[0] / e.valid);
  // 6.5 m: the unrefined contour gave ~13 cm (2 % of range).
  CHECK(rmse_x < 0.03);
  CHECK(e.worst_error_m < 0.08);
  LONGS_EQUAL(0, e.allocations);
}

TEST(DroguePipeline, ResetReturnsToDetection) {
  (void)fly("x-400", 0.5, aarvis::pose::Estimator::Homography);
  CHECK(g_pipeline.state() == VisionState::Tracking);
  g_pipeline.reset();
  CHECK(g_pipeline.state() == VisionState::Detecting);
}

TEST(DroguePipeline, FrameThatIsNotFreshIsNotProcessed) {
  CycleInput in;
  in.condition = FrameCondition::Stale;
  Measurement m;
  g_pipeline.detect_or_track(in);
  g_pipeline.estimate_pose(m);
  CHECK_FALSE(g_pipeline.report().processed);
  CHECK_FALSE(m.valid);
}
