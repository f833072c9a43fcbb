#include "aarvis/config/mapping.hpp"

#include <cmath>
#include <cstdio>

namespace aarvis::config {

tracker::TrackerConfig to_tracker_config(const Config& c) noexcept {
  tracker::TrackerConfig t;
  t.levels = c.tracker.pyramid_levels;
  t.thr_mae = static_cast<float>(c.tracker.thr_a);
  t.thr_jump_px = static_cast<float>(c.tracker.thr_b_xy_px);
  t.thr_jump_width_px = static_cast<float>(c.tracker.thr_b_width_px);
  t.thr_in_image = static_cast<float>(c.tracker.thr_c_percent / 100.0);
  t.eps = static_cast<float>(c.tracker.epsilon);
  t.max_iterations = c.tracker.max_iterations;
  t.finest_max_iterations = c.tracker.finest_max_iterations;
  t.mae_patience = c.tracker.patience;
  t.illumination =
      c.tracker.gain_bias ? tracker::Illumination::GainBias : tracker::Illumination::None;
  t.mae_photometric_band = static_cast<float>(c.tracker.mae_photometric_band);
  return t;
}

detector::DetectorConfig to_detector_config(const Config& c) noexcept {
  detector::DetectorConfig d;
  d.cc_thr = static_cast<float>(c.detector.ncc_threshold);
  d.dark_threshold = c.detector.dark_threshold;
  d.drogue_to_centre_ratio =
      static_cast<float>(c.pose.drogue_diameter_m / c.pose.centre_diameter_m);
  return d;
}

pose::PoseConfig to_pose_config(const Config& c) noexcept {
  pose::PoseConfig p;
  p.drogue_diameter_m = c.pose.drogue_diameter_m;
  p.centre_diameter_m = c.pose.centre_diameter_m;
  p.pixel_sigma = c.pose.pixel_sigma;
  return p;
}

pose::Estimator to_estimator(const Config& c) noexcept {
  return c.pose.estimator == PoseEstimator::Ellipse ? pose::Estimator::Ellipse
                                                    : pose::Estimator::Homography;
}

pipeline::PipelineConfig to_pipeline_config(const Config& c) noexcept {
  pipeline::PipelineConfig pc;
  pc.tracker = to_tracker_config(c);
  pc.detector = to_detector_config(c);
  pc.pose = to_pose_config(c);
  pc.estimator = to_estimator(c);
  pc.min_appearance_zncc = static_cast<float>(c.integrity.min_appearance_zncc);
  pc.probe_outline_check = c.integrity.probe_outline_check;
  pc.rim_check_tolerance = static_cast<float>(c.integrity.rim_tolerance);
  pc.centre_ratio_tolerance = static_cast<float>(c.integrity.centre_tolerance);
  pc.unmonitored_scale = c.integrity.unmonitored_scale;
  pc.model_from_templates = c.paths.drogue_model_from_templates;
  return pc;
}

detector::ModelError to_drogue_model(const DrogueModelFile& f, detector::DrogueModel& out,
                                     int* bad_edge) noexcept {
  out = detector::DrogueModel{};
  if (f.edge_count < 0 || f.edge_count > detector::kMaxModelEdges) {
    return detector::ModelError::TooManyEdges;
  }
  const double outer_r = 0.5 * f.outer_diameter_m;
  out.inner_count = f.edge_count;
  for (int i = 0; i < f.edge_count; ++i) {
    out.inner[i].fraction = outer_r > 0.0 ? static_cast<float>(f.edge_radius_m[i] / outer_r) : 0.0F;
    out.inner[i].polarity = f.edge_polarity[i] == EdgeStep::BrighterOutward
                                ? detector::EdgePolarity::BrighterOutward
                                : detector::EdgePolarity::DarkerOutward;
  }
  return detector::check_model(out, bad_edge);
}

executive::ExecutiveConfig to_executive_config(const Config& c) noexcept {
  executive::ExecutiveConfig ec;
  ec.period_ns = c.loop.period_ns;
  ec.late_wakeup_ns = c.loop.late_wakeup_ns;
  ec.stage_budget_ns[executive::kAcquire] = c.loop.acquire_budget_ns;
  ec.stage_budget_ns[executive::kDetectTrack] = c.loop.detect_track_budget_ns;
  ec.stage_budget_ns[executive::kPose] = c.loop.pose_budget_ns;
  ec.stage_budget_ns[executive::kPublish] = c.loop.publish_budget_ns;
  ec.acquire_timeout_ns = c.loop.acquire_timeout_ns;
  ec.stale_frame_age_ns = c.loop.stale_frame_age_ns;
  ec.frame_width = c.camera.width;  // the executive refuses frames of another size
  ec.frame_height = c.camera.height;
  const double rate = 1e9 / static_cast<double>(c.loop.period_ns);
  ec.status_period_cycles = static_cast<int>(std::lround(rate / c.loop.status_rate_hz));
  ec.filter.accel_noise = c.filter.accel_noise;
  ec.filter.initial_velocity_sigma = c.filter.initial_velocity_sigma;
  ec.filter.coast_time_ns = c.filter.coast_time_ns;
  integrity::IntegrityConfig& ic = ec.integrity;
  ic.alert_limit_m = c.integrity.alert_limit_m;
  ic.k = c.integrity.k;
  for (int i = 0; i < 3; ++i) ic.floor_m[i] = c.integrity.floor_m[i];
  ic.gate_sigma = c.integrity.gate_sigma;
  ic.confirm_measurements = c.integrity.confirm_measurements;
  ic.max_rejections = c.integrity.max_rejections;
  ic.max_accel_mps2 = c.integrity.max_accel_mps2;
  return ec;
}

can_link::CanLinkConfig to_can_link_config(const Config& c) noexcept {
  can_link::CanLinkConfig lc;
  lc.base_id = c.can.base_id;
  lc.node_id = c.can.node_id;
  lc.thr_a = c.tracker.thr_a;
  lc.thr_b_xy_px = c.tracker.thr_b_xy_px;
  lc.thr_b_width_px = c.tracker.thr_b_width_px;
  lc.thr_c_percent = c.tracker.thr_c_percent;
  lc.has_recorder = c.recorder.enabled;  // without one, a record-start is rejected
  return lc;
}

recorder::RecorderConfig to_recorder_config(const Config& c) noexcept {
  recorder::RecorderConfig rc;
  rc.enabled = c.recorder.enabled;
  rc.record_at_start = c.recorder.record_at_start;
  (void)std::snprintf(rc.dir, sizeof rc.dir, "%s", c.recorder.dir);
  rc.mode = c.recorder.mode == RecorderMode::Roi ? recorder::Mode::Roi : recorder::Mode::Full;
  rc.decimation = c.recorder.decimation;
  rc.segment_mb = c.recorder.segment_mb;
  rc.total_mb = c.recorder.total_mb;
  rc.ring_slots = c.recorder.ring_slots;
  return rc;
}

}  // namespace aarvis::config
