// The board configuration -> component mapping: every key it maps reaches
// its component field (unit conversions included), the rest keep defaults.
#include "aarvis/config/mapping.hpp"

#include <string>

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;

namespace {
// A Config with every mapped value distinct from the component defaults.
config::Config board() {
  config::Config c;
  c.tracker.pyramid_levels = 4;
  c.tracker.thr_a = 42.5;
  c.tracker.thr_b_xy_px = 7.0;
  c.tracker.thr_b_width_px = 3.5;
  c.tracker.thr_c_percent = 25.0;
  c.tracker.epsilon = 2e-4;
  c.tracker.max_iterations = 77;
  c.tracker.finest_max_iterations = 9;
  c.tracker.patience = 6;
  c.tracker.gain_bias = false;
  c.tracker.mae_photometric_band = 1.5;
  c.detector.ncc_threshold = 0.45;
  c.detector.dark_threshold = 33;
  c.pose.estimator = config::PoseEstimator::Ellipse;
  c.pose.drogue_diameter_m = 0.64;
  c.pose.centre_diameter_m = 0.16;
  c.pose.pixel_sigma = 0.7;
  c.loop.period_ns = 33'333'333;  // 30 Hz
  c.loop.late_wakeup_ns = 400'000;
  c.loop.acquire_budget_ns = 3'000'000;
  c.loop.detect_track_budget_ns = 20'000'000;
  c.loop.pose_budget_ns = 1'500'000;
  c.loop.publish_budget_ns = 700'000;
  c.loop.acquire_timeout_ns = 2'500'000;
  c.loop.stale_frame_age_ns = 90'000'000;
  c.loop.status_rate_hz = 2;
  c.camera.width = 800;
  c.camera.height = 600;
  c.filter.accel_noise = 3.0;
  c.filter.initial_velocity_sigma = 1.5;
  c.filter.coast_time_ns = 250'000'000;
  c.can.base_id = 0x420;
  c.can.node_id = 17;
  return c;
}
}  // namespace

TEST_GROUP(Mapping){};

TEST(Mapping, TrackerThresholdsAndUnits) {
  const tracker::TrackerConfig t = config::to_tracker_config(board());
  LONGS_EQUAL(4, t.levels);
  DOUBLES_EQUAL(42.5, t.thr_mae, 0.0);
  DOUBLES_EQUAL(7.0, t.thr_jump_px, 0.0);
  DOUBLES_EQUAL(3.5, t.thr_jump_width_px, 0.0);
  DOUBLES_EQUAL(0.25, t.thr_in_image, 1e-7);  // percent -> share
  DOUBLES_EQUAL(2e-4, t.eps, 1e-10);
  LONGS_EQUAL(77, t.max_iterations);
  LONGS_EQUAL(9, t.finest_max_iterations);
  LONGS_EQUAL(6, t.mae_patience);
  CHECK(t.illumination == tracker::Illumination::None);
  DOUBLES_EQUAL(1.5, t.mae_photometric_band, 0.0);
  config::Config c = board();
  c.tracker.gain_bias = true;
  CHECK(config::to_tracker_config(c).illumination == tracker::Illumination::GainBias);
}

TEST(Mapping, PipelineDetectorAndPose) {
  const pipeline::PipelineConfig pc = config::to_pipeline_config(board());
  DOUBLES_EQUAL(0.45, pc.detector.cc_thr, 1e-7);
  LONGS_EQUAL(33, pc.detector.dark_threshold);
  DOUBLES_EQUAL(4.0, pc.detector.drogue_to_centre_ratio, 1e-6);  // 0.64 / 0.16
  DOUBLES_EQUAL(0.64, pc.pose.drogue_diameter_m, 0.0);
  DOUBLES_EQUAL(0.16, pc.pose.centre_diameter_m, 0.0);
  DOUBLES_EQUAL(0.7, pc.pose.pixel_sigma, 0.0);
  CHECK(pc.estimator == pose::Estimator::Ellipse);
  LONGS_EQUAL(4, pc.tracker.levels);
  // What the file does not name keeps the pipeline's default.
  const pipeline::PipelineConfig d{};
  LONGS_EQUAL(d.ellipse_max_points, pc.ellipse_max_points);
  DOUBLES_EQUAL(d.pose.max_ellipse_rms_px, pc.pose.max_ellipse_rms_px, 0.0);
  config::Config c = board();
  c.pose.estimator = config::PoseEstimator::Homography;
  CHECK(config::to_estimator(c) == pose::Estimator::Homography);
  CHECK_TRUE(pc.probe_outline_check);
  c.integrity.probe_outline_check = false;
  CHECK_FALSE(config::to_pipeline_config(c).probe_outline_check);
}

TEST(Mapping, ExecutiveLoopCameraAndFilter) {
  const executive::ExecutiveConfig ec = config::to_executive_config(board());
  CHECK(ec.period_ns == 33'333'333);
  CHECK(ec.late_wakeup_ns == 400'000);
  CHECK(ec.stage_budget_ns[executive::kAcquire] == 3'000'000);
  CHECK(ec.stage_budget_ns[executive::kDetectTrack] == 20'000'000);
  CHECK(ec.stage_budget_ns[executive::kPose] == 1'500'000);
  CHECK(ec.stage_budget_ns[executive::kPublish] == 700'000);
  CHECK(ec.acquire_timeout_ns == 2'500'000);
  CHECK(ec.stale_frame_age_ns == 90'000'000);
  LONGS_EQUAL(15, ec.status_period_cycles);  // 30 Hz / 2 Hz
  LONGS_EQUAL(800, ec.frame_width);
  LONGS_EQUAL(600, ec.frame_height);
  DOUBLES_EQUAL(3.0, ec.filter.accel_noise, 0.0);
  DOUBLES_EQUAL(1.5, ec.filter.initial_velocity_sigma, 0.0);
  CHECK(ec.filter.coast_time_ns == 250'000'000);
  // The board file's 60 Hz loop with STATUS at 5 Hz: every 12th cycle.
  config::Config c = board();
  c.loop.period_ns = 16'666'667;
  c.loop.status_rate_hz = 5;
  LONGS_EQUAL(12, config::to_executive_config(c).status_period_cycles);
}

TEST(Mapping, CanLinkBaseIdAndCriteriaThresholds) {
  const can_link::CanLinkConfig lc = config::to_can_link_config(board());
  LONGS_EQUAL(0x420, lc.base_id);
  LONGS_EQUAL(17, lc.node_id);  // NODE_STATUS NodeId (ICD 2)
  DOUBLES_EQUAL(42.5, lc.thr_a, 0.0);
  DOUBLES_EQUAL(7.0, lc.thr_b_xy_px, 0.0);
  DOUBLES_EQUAL(3.5, lc.thr_b_width_px, 0.0);
  DOUBLES_EQUAL(25.0, lc.thr_c_percent, 0.0);
}

// [recorder]: enabled is also whether the link takes a record-start COMMAND;
// record_at_start whether the recorder records from the first cycle.
TEST(Mapping, RecorderEnabledAndRecordAtStart) {
  config::Config c = board();
  c.recorder.enabled = false;
  c.recorder.record_at_start = true;
  CHECK_FALSE(config::to_can_link_config(c).has_recorder);
  CHECK_FALSE(config::to_recorder_config(c).enabled);
  c.recorder.enabled = true;
  c.recorder.record_at_start = false;
  CHECK_TRUE(config::to_can_link_config(c).has_recorder);
  CHECK_TRUE(config::to_recorder_config(c).enabled);
  CHECK_FALSE(config::to_recorder_config(c).record_at_start);
}
