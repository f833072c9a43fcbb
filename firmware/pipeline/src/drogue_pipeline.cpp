#include "aarvis/pipeline/drogue_pipeline.hpp"

#include <cmath>

namespace aarvis::pipeline {
namespace {

tracker::RoiF roi_from_rect(const imaging::Rect& r) noexcept {
  return tracker::RoiF{static_cast<float>(r.x), static_cast<float>(r.y),
                       static_cast<float>(r.width), static_cast<float>(r.height)};
}

// Integer rectangle covering a float ROI (for pixel-level work inside it).
imaging::Rect covering_rect(const tracker::RoiF& r) noexcept {
  const int x0 = static_cast<int>(std::floor(r.x));
  const int y0 = static_cast<int>(std::floor(r.y));
  const int x1 = static_cast<int>(std::ceil(r.x + r.width));
  const int y1 = static_cast<int>(std::ceil(r.y + r.height));
  return imaging::Rect{x0, y0, x1 - x0, y1 - y0};
}

}  // namespace

DroguePipeline::DroguePipeline() noexcept
    : detector_(detector::DetectorConfig{}), tracker_(tracker::TrackerConfig{}) {}

bool DroguePipeline::configure(const PipelineConfig& config, const pose::CameraModel& camera,
                               imaging::ConstImageU8 probe_mask) noexcept {
  config_ = config;
  if (config_.ellipse_max_points < pose::kMinEllipsePoints ||
      config_.ellipse_max_points > kMaxContour) {
    return false;
  }
  detector_.configure(config.detector);
  if (!tracker_.configure(config.tracker)) return false;
  probe_mask_ = probe_mask;
  if (!probe_mask.empty()) {
    if (!detector_.set_probe_mask(probe_mask) || !tracker_.set_probe_mask(probe_mask)) return false;
  }
  pose_ = pose::DroguePoseEstimator(camera, config.pose, config.estimator);
  reset();
  return true;
}

bool DroguePipeline::add_template(imaging::ConstImageU8 grey_template) noexcept {
  return detector_.add_template(grey_template);
}

void DroguePipeline::reset() noexcept {
  tracking_ = false;
  have_previous_roi_ = false;
  pose_.reset();
}

imaging::ConstImageU8 DroguePipeline::luma_view(const hal::Frame& frame) noexcept {
  if (frame.luma == nullptr || frame.width <= 0 || frame.height <= 0) return {};
  if (frame.pixel_step == 1) {
    return imaging::ConstImageU8(frame.luma, frame.width, frame.height, frame.stride_bytes);
  }
  // YUYV: copy every second byte into packed grey storage (one pass, bounded
  // by the frame capacity).
  if (frame.pixel_step != 2 || !luma_.resize(frame.width, frame.height)) return {};
  auto out = luma_.view();
  for (int y = 0; y < frame.height; ++y) {
    const std::uint8_t* src = frame.luma + frame.stride_bytes * y;
    std::uint8_t* dst = out.row(y);
    for (int x = 0; x < frame.width; ++x) dst[x] = src[static_cast<std::ptrdiff_t>(2) * x];
  }
  return out;
}

void DroguePipeline::detect_or_track(const executive::CycleInput& in) noexcept {
  report_.processed = false;
  report_.found = false;
  report_.pose_source = PoseSource::None;
  grey_ = {};
  if (in.frame == nullptr || in.condition != executive::FrameCondition::Fresh) return;
  grey_ = luma_view(*in.frame);
  if (grey_.empty()) return;
  exposure_ns_ = in.frame->exposure_ns;
  sequence_ = in.frame->sequence;
  report_.processed = true;
  if (tracking_) {
    run_tracking(grey_);
  } else {
    run_detection(grey_);
  }
}

void DroguePipeline::run_detection(imaging::ConstImageU8 grey) noexcept {
  report_.mode = Mode::Detect;
  report_.detection = detector_.detect(grey);
  if (!report_.detection.found) return;
  report_.found = true;
  ++report_.detections;
  report_.roi = roi_from_rect(report_.detection.roi);
  refine_roi_by_rim(grey);
  // Re-initialise the template from this frame at the detected ROI (paper 4.2): tracking
  // starts on the next frame. A refused ROI (for example mostly outside the
  // image) keeps the pipeline detecting.
  report_.init = tracker_.init(grey, report_.roi);
  tracking_ = report_.init == tracker::InitStatus::Ok;
  previous_roi_ = report_.roi;
  have_previous_roi_ = true;
}

// The pose scales with the ROI side (the drogue diameter): give the tracker
// the rim's measured size rather than the template's or the centre ratio's.
void DroguePipeline::refine_roi_by_rim(imaging::ConstImageU8 grey) noexcept {
  const detector::Detection& d = report_.detection;
  const float expected = 0.5F * static_cast<float>(d.roi.width);
  const detector::RimFit rim =
      detector::fit_rim_radius(grey, d.centre_x, d.centre_y, expected, probe_mask_);
  report_.rim = rim;
  if (!rim.ok) return;
  // Corner convention: pixel i spans [i, i + 1], so its centre is i + 0.5.
  report_.roi = tracker::RoiF{d.centre_x + 0.5F - rim.radius, d.centre_y + 0.5F - rim.radius,
                              2.0F * rim.radius, 2.0F * rim.radius};
}

void DroguePipeline::run_tracking(imaging::ConstImageU8 grey) noexcept {
  report_.mode = Mode::Track;
  report_.track = tracker_.step(grey);
  if (report_.track.lost) {
    tracking_ = false;
    have_previous_roi_ = false;
    ++report_.losses;
    return;
  }
  report_.found = true;
  report_.roi = report_.track.roi;
}

bool DroguePipeline::ellipse_pose(imaging::ConstImageU8 grey) noexcept {
  const int n = detector::extract_dark_centre_contour(grey, covering_rect(report_.roi),
                                                      config_.detector.dark_threshold, contour_,
                                                      config_.ellipse_max_points, probe_mask_);
  if (n < pose::kMinEllipsePoints) return false;
  for (int i = 0; i < n; ++i) {
    contour_px_[i] =
        Eigen::Vector2d(static_cast<double>(contour_[i].x), static_cast<double>(contour_[i].y));
  }
  pose::PoseInput input;
  input.ellipse.outer = pose::Contour{contour_px_, n};
  input.ellipse.outer_radius_m = 0.5 * config_.pose.centre_diameter_m;
  pose_.select(pose::Estimator::Ellipse);
  report_.pose_status = pose_.estimate(input, report_.pose);
  return report_.pose_status == pose::PoseStatus::Ok;
}

void DroguePipeline::estimate_pose(executive::Measurement& out) noexcept {
  out = executive::Measurement{};
  out.state = tracking_ ? executive::VisionState::Tracking : executive::VisionState::Detecting;
  out.exposure_ns = exposure_ns_;
  out.frame_sequence = sequence_;
  if (report_.mode == Mode::Track) {
    const tracker::TrackResult& t = report_.track;
    out.criteria.mae = static_cast<double>(t.mae_coarse);
    out.criteria.inside_percent = 100.0 * static_cast<double>(t.in_image_share);
    if (have_previous_roi_) {
      out.criteria.jump_xy_px = static_cast<double>(
          std::fmax(std::fabs(t.roi.x - previous_roi_.x), std::fabs(t.roi.y - previous_roi_.y)));
      out.criteria.jump_width_px =
          static_cast<double>(std::fabs(t.roi.width - previous_roi_.width));
    }
    if (report_.found) {
      previous_roi_ = t.roi;
      have_previous_roi_ = true;
    }
  }
  if (!report_.processed || !report_.found) return;

  bool ok = false;
  const bool want_ellipse =
      config_.estimator == pose::Estimator::Ellipse && config_.pose.centre_diameter_m > 0.0;
  if (want_ellipse && ellipse_pose(grey_)) {
    report_.pose_source = PoseSource::Ellipse;
    ok = true;
  } else {
    pose::PoseInput input;
    const tracker::RoiF& r = report_.roi;
    input.roi =
        pose::RoiBox{static_cast<double>(r.x), static_cast<double>(r.y),
                     static_cast<double>(r.x + r.width), static_cast<double>(r.y + r.height)};
    pose_.select(pose::Estimator::Homography);
    report_.pose_status = pose_.estimate(input, report_.pose);
    ok = report_.pose_status == pose::PoseStatus::Ok;
    if (ok) report_.pose_source = PoseSource::Homography;
  }
  if (!ok) return;
  out.valid = true;
  out.position_m = report_.pose.t_probe;
  out.sigma_m = report_.pose.sigma_probe;
}

}  // namespace aarvis::pipeline
