#include "aarvis/topology/topology.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>

#ifndef AARVIS_VERSION
#define AARVIS_VERSION "0.0.0"
#endif

namespace aarvis::topology {

bool Topology::configure_pipeline(const config::Config& c, const pose::CameraIntrinsics& intrinsics,
                                  imaging::ConstImageU8 probe_mask,
                                  const io::TemplateBank& templates,
                                  io::ErrorText& error) noexcept {
  pipeline::PipelineConfig pc;
  pc.tracker.levels = c.tracker.pyramid_levels;
  pc.tracker.thr_mae = static_cast<float>(c.tracker.thr_a);
  pc.tracker.thr_jump_px = static_cast<float>(c.tracker.thr_b_xy_px);
  pc.tracker.thr_jump_width_px = static_cast<float>(c.tracker.thr_b_width_px);
  pc.tracker.thr_in_image = static_cast<float>(c.tracker.thr_c_percent / 100.0);
  pc.tracker.eps = static_cast<float>(c.tracker.epsilon);
  pc.tracker.max_iterations = c.tracker.max_iterations;
  pc.tracker.mae_patience = c.tracker.patience;
  pc.tracker.illumination =
      c.tracker.gain_bias ? tracker::Illumination::GainBias : tracker::Illumination::None;
  pc.tracker.mae_photometric_band = static_cast<float>(c.tracker.mae_photometric_band);
  pc.detector.cc_thr = static_cast<float>(c.detector.ncc_threshold);
  pc.detector.dark_threshold = c.detector.dark_threshold;
  pc.detector.drogue_to_centre_ratio =
      static_cast<float>(c.pose.drogue_diameter_m / c.pose.centre_diameter_m);
  pc.pose.drogue_diameter_m = c.pose.drogue_diameter_m;
  pc.pose.centre_diameter_m = c.pose.centre_diameter_m;
  pc.pose.pixel_sigma = c.pose.pixel_sigma;
  pc.estimator = c.pose.estimator == config::PoseEstimator::Ellipse ? pose::Estimator::Ellipse
                                                                    : pose::Estimator::Homography;
  if (!pipeline_.configure(pc, pose::CameraModel(intrinsics), probe_mask)) {
    error.set(
        "%s: the tracker or detector refused the configuration (check [tracker], "
        "[detector], [pose])",
        c.file);
    return false;
  }
  for (int i = 0; i < templates.count(); ++i) {
    if (!pipeline_.add_template(templates.image(i))) {
      error.set("%s/%s: template refused by the detector (too small, too large or flat)",
                c.paths.templates, templates.name(i));
      return false;
    }
  }
  return true;
}

void Topology::connect(const config::Config& c, const hal::Board& board,
                       executive::CycleWork& work) noexcept {
  app::CanLinkConfig lc;
  lc.base_id = c.can.base_id;
  lc.thr_a = c.tracker.thr_a;
  lc.thr_b_xy_px = c.tracker.thr_b_xy_px;
  lc.thr_b_width_px = c.tracker.thr_b_width_px;
  lc.thr_c_percent = c.tracker.thr_c_percent;
  unsigned v[3] = {0, 0, 0};
  (void)std::sscanf(AARVIS_VERSION, "%u.%u.%u", &v[0], &v[1], &v[2]);  // NOLINT(cert-err34-c)
  for (int i = 0; i < 3; ++i) lc.version[i] = static_cast<std::uint8_t>(v[i] & 0xFFU);
  link_.emplace(lc, board.can);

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
  exec_.emplace(ec, board.clock, board.camera, work, *link_, &board.health);
}

}  // namespace aarvis::topology
