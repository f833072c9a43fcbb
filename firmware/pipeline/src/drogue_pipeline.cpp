#include "aarvis/pipeline/drogue_pipeline.hpp"

#include <cmath>

#include "aarvis/detector/edge_refine.hpp"
#include "aarvis/integrity/faults.hpp"
#include "aarvis/integrity/protection.hpp"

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
  if (detector::check_model(config.model, nullptr) != detector::ModelError::Ok) return false;
  model_builder_.clear();
  model_ = config.model_from_templates ? detector::DrogueModel{} : config.model;
  if (config_.ellipse_max_points < pose::kMinEllipsePoints ||
      config_.ellipse_max_points > kMaxContour) {
    return false;
  }
  detector_.configure(config.detector);
  if (!tracker_.configure(config.tracker)) return false;
  probe_mask_ = probe_mask;
  probe_outline_.configure(probe_mask, config.probe_outline_check);
  if (!probe_mask.empty()) {
    if (!detector_.set_probe_mask(probe_mask) || !tracker_.set_probe_mask(probe_mask)) return false;
  }
  pose_ = pose::DroguePoseEstimator(camera, config.pose, config.estimator);
  report_ = PipelineReport{};  // counters restart with a new configuration
  reset();
  return true;
}

bool DroguePipeline::add_template(imaging::ConstImageU8 grey_template) noexcept {
  if (!detector_.add_template(grey_template)) return false;
  // The bank's edges: the model when the configuration names no file.
  (void)model_builder_.add_template(grey_template);
  if (config_.model_from_templates) model_ = model_builder_.build();
  return true;
}

void DroguePipeline::reset() noexcept {
  tracking_ = false;
  have_last_position_ = false;
  have_previous_roi_ = false;
  appearance_.clear();
  tilt_age_ = config_.tilt_hold_frames;  // no tilt measured on this track yet
  last_scale_error_ = 0.0;
  scale_bound_ = 0.0;
  scale_age_ = 0;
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
  report_.refreshed = false;
  report_.ellipse_points = 0;
  report_.ellipse_coverage = 0.0F;
  report_.rim_points = 0;
  report_.ellipse_on_rim = false;
  report_.appearance_zncc = std::nanf("");
  report_.rim_scale_error = std::nanf("");
  report_.centre_ratio_error = std::nanf("");
  report_.inclination_deg = std::nanf("");
  report_.probe_outline = probe_outline_.state();
  report_.probe_outline_share = std::nanf("");
  report_.probe_outline_zoom = std::nanf("");
  report_.probe_outline_zoom_score = std::nanf("");
  report_.integrity = 0;
  scale_error_ = config_.unmonitored_scale;
  grey_ = {};
  if (in.frame == nullptr || in.condition != executive::FrameCondition::Fresh) return;
  grey_ = luma_view(*in.frame);
  if (grey_.empty()) return;
  exposure_ns_ = in.frame->exposure_ns;
  sequence_ = in.frame->sequence;
  report_.processed = true;
  if (!check_geometry(grey_)) {
    // Like a frozen frame, not a measurement of anything: the tracker, the
    // template and the scale and tilt bounds learn nothing from it.
    report_.stage = Stage::Detect;
    return;
  }
  if (tracking_) {
    run_tracking(grey_);
  } else {
    run_detection(grey_);
  }
}

// The image's geometry before anything is measured in it: a frame whose
// probe outline moved is no measurement of the drogue wherever the drogue
// appears in it (false: nothing is run on it), and until the outline's
// reference is learned nothing says the image is where the camera put it
// (the work runs, so that a track is ready when the window ends). Both are
// image faults.
bool DroguePipeline::check_geometry(imaging::ConstImageU8 grey) noexcept {
  report_.probe_outline = probe_outline_.observe(grey);
  // The image is verified again after frames that were not: a track built
  // on them (on a shifted start, say) is dropped, and detection starts over.
  if (probe_outline_.accepted_after_refusals()) reset();
  const bool checked = report_.probe_outline == ProbeOutline::InPlace ||
                       report_.probe_outline == ProbeOutline::Moved;
  report_.probe_outline_share = checked ? probe_outline_.last_share() : std::nanf("");
  report_.probe_outline_zoom = checked ? probe_outline_.last_zoom() : std::nanf("");
  report_.probe_outline_zoom_score = checked ? probe_outline_.last_zoom_score() : std::nanf("");
  if (report_.probe_outline == ProbeOutline::Learning ||
      report_.probe_outline == ProbeOutline::Moved) {
    report_.integrity |= integrity::kFaultImage;
  }
  return report_.probe_outline != ProbeOutline::Moved;
}

void DroguePipeline::run_detection(imaging::ConstImageU8 grey) noexcept {
  report_.stage = Stage::Detect;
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
  if (tracking_) appearance_.capture(grey, report_.roi, probe_mask_);
  // The ROI is the rim's measurement itself (no second opinion on this
  // frame), and the template was taken from it: the scale bias is the
  // unmonitored share (the frame only starts a track: it is not confirmed).
  if (!report_.rim.ok) report_.integrity |= integrity::kInfoRimUnmonitored;
  report_.integrity |= integrity::kInfoAppearanceUnmonitored;
  previous_roi_ = report_.roi;
  have_previous_roi_ = true;
}

// The pose scales with the ROI side (the drogue diameter): give the tracker
// the drogue's measured size (every edge of the model, scale_fit.hpp) rather
// than the template's or the centre ratio's, and its fitted centre when it
// stays near the detected one.
void DroguePipeline::refine_roi_by_rim(imaging::ConstImageU8 grey) noexcept {
  const detector::Detection& d = report_.detection;
  const float expected = 0.5F * static_cast<float>(d.roi.width);
  const detector::ScaleFit fit = measure_scale(grey, d.centre_x, d.centre_y, expected);
  report_.rim = fit;
  if (!fit.ok) return;
  const bool near = std::hypot(fit.cx - d.centre_x, fit.cy - d.centre_y) <= 0.05F * fit.radius;
  const float cx = near ? fit.cx : d.centre_x;
  const float cy = near ? fit.cy : d.centre_y;
  // Corner convention: pixel i spans [i, i + 1], so its centre is i + 0.5.
  report_.roi = tracker::RoiF{cx + 0.5F - fit.radius, cy + 0.5F - fit.radius, 2.0F * fit.radius,
                              2.0F * fit.radius};
}

detector::ScaleFit DroguePipeline::measure_scale(imaging::ConstImageU8 grey, float cx, float cy,
                                                 float expected_radius, float min_factor,
                                                 float max_factor) noexcept {
  detector::ScaleFitConfig fc;
  fc.min_factor = min_factor;
  fc.max_factor = max_factor;
  detector::ScaleFit fit = scale_fitter_.fit(grey, cx, cy, expected_radius, probe_mask_, model_, fc);
  // Edges of the model that do not line up with the others: another drogue
  // or the wrong model; the radius is not a measurement of this one.
  if (fit.ok && !(fit.worst_edge_bias_px <= std::fmax(config_.model_max_edge_bias_px,
                                                      config_.model_max_edge_bias * fit.radius))) {
    fit.ok = false;
    report_.integrity |= integrity::kFaultRimMismatch;
  }
  return fit;
}

void DroguePipeline::run_tracking(imaging::ConstImageU8 grey) noexcept {
  report_.stage = Stage::Track;
  report_.track = tracker_.step(grey);
  if (report_.track.lost) {
    tracking_ = false;
    have_previous_roi_ = false;
    ++report_.losses;
    return;
  }
  report_.found = true;
  report_.roi = report_.track.roi;
  maybe_refresh_template(grey);
  check_integrity(grey);
}

void DroguePipeline::check_integrity(imaging::ConstImageU8 grey) noexcept {
  float zncc = 0.0F;
  if (appearance_.score(grey, report_.roi, probe_mask_, &zncc)) {
    report_.appearance_zncc = zncc;
    if (!(zncc >= config_.min_appearance_zncc)) report_.integrity |= integrity::kFaultAppearance;
  } else {
    report_.integrity |= integrity::kInfoAppearanceUnmonitored;
  }
  // Scale: the rim measured around the tracked centre against the ROI side.
  const tracker::RoiF& r = report_.roi;
  const float cx = r.x + 0.5F * r.width - 0.5F;  // corner convention -> pixel centres
  const float cy = r.y + 0.5F * r.height - 0.5F;
  const detector::ScaleFit rim = measure_scale(grey, cx, cy, 0.5F * r.width);
  // A scale the tracker held (too little of the template usable: it is then
  // extrapolated, not measured) was not checked by the single-edge rim seen
  // from the same partial view: light seed 101 read -4 % on the rim while
  // the range was 11 % short. The model fit keeps the usable part of every
  // ray and lines up several edges: with at least two of them seen around
  // half of the outline it measures the scale the tracker could not (light
  // seed 101: 0 misleading either way, 83 more valid frames; with the model
  // fit, the spiral's availability went from 70 % at 3291c87 to 96 %).
  const bool scale_measured = report_.track.scale_estimated ||
                              (rim.ok && rim.edges_seen >= 2 && rim.coverage >= 0.5F);
  if (scale_measured && rim.ok && rim.rays >= config_.rim_check_min_rays && r.width > 0.0F) {
    const float e = 2.0F * rim.radius / r.width - 1.0F;
    report_.rim_scale_error = e;
    // A bound grown while the rim was not measured comes down at the rate it
    // grew, not at once: the rim seen again after a spell may be on the same
    // wrong edge as the ROI (moderate seed 101, exposure x1.3: the saturated
    // sky took the outer edge away, the rim came back on the inner one with
    // e = 0 and 34 frames went out up to 55 cm off).
    scale_error_ = std::fmax(static_cast<double>(std::fabs(e)),
                             scale_bound_ - config_.scale_growth_per_frame);
    scale_bound_ = scale_error_;
    last_scale_error_ = static_cast<double>(std::fabs(e));
    scale_age_ = 0;
    if (!(std::fabs(e) <= config_.rim_check_tolerance)) {
      report_.integrity |= integrity::kFaultRimMismatch;
    }
  } else {
    // Not measured (the drogue overfills the frame, the probe): the scale
    // error last measured, or unmonitored_scale, grown each frame since.
    // Light seed 20 drifted from -0.3 % to -5 % with the rim watching, then
    // the rim left the frame and the error went on to 20 % under a bound
    // that had dropped back to the unmonitored share.
    report_.integrity |= integrity::kInfoRimUnmonitored;
    if (scale_age_ < 100000) ++scale_age_;
    scale_error_ = std::fmax(std::fmax(config_.unmonitored_scale, last_scale_error_) +
                                 config_.scale_growth_per_frame * static_cast<double>(scale_age_),
                             scale_bound_);
    scale_bound_ = scale_error_;
  }
  // The throat-to-rim ratio (a whole centre sets centre_ratio_error).
  const int nc = config_.pose.centre_diameter_m > 0.0 ? centre_contour(grey) : 0;
  if (std::isfinite(report_.centre_ratio_error) &&
      !(std::fabs(report_.centre_ratio_error) <= config_.centre_ratio_tolerance)) {
    report_.integrity |= integrity::kFaultCentreRatio;
  }
  // Tilt: its worst-case range share added to the bias; unmeasured, the
  // unmonitored share stands for it.
  // A tilt measured in the last frames is held, widened by the fastest
  // pitch rate a drogue is taken to have (the centre is often hidden by the
  // probe for a few frames); older than that, unmonitored.
  double theta = 0.0;
  if (inclination(nc, &theta)) {
    report_.inclination_deg = static_cast<float>(theta * 57.29577951308232);
    last_tilt_rad_ = theta;
    tilt_age_ = 0;
  } else if (tilt_age_ < config_.tilt_hold_frames) {
    ++tilt_age_;
    theta = last_tilt_rad_ + static_cast<double>(tilt_age_) * config_.tilt_rate_rad_per_frame;
  } else {
    theta = -1.0;
  }
  scale_error_ += theta >= 0.0 && theta < 1.0471975511965976 ? 1.0 / std::cos(theta) - 1.0
                                                              : config_.unmonitored_scale;
}

// Share of the disc inscribed in the ROI that is inside the image and off
// the probe mask, sampled on a fixed kGrid x kGrid grid (bounded work).
float DroguePipeline::visible_share(const tracker::RoiF& roi, int width,
                                    int height) const noexcept {
  constexpr int kGrid = 32;
  const bool use_mask =
      !probe_mask_.empty() && probe_mask_.width() == width && probe_mask_.height() == height;
  const float radius = 0.5F * roi.width;
  if (!(radius > 0.0F)) return 0.0F;
  const float cx = roi.x + radius;
  const float cy = roi.y + 0.5F * roi.height;
  int in_disc = 0;
  int visible = 0;
  for (int j = 0; j < kGrid; ++j) {
    const float v = (2.0F * static_cast<float>(j) + 1.0F) / static_cast<float>(kGrid) - 1.0F;
    for (int i = 0; i < kGrid; ++i) {
      const float u = (2.0F * static_cast<float>(i) + 1.0F) / static_cast<float>(kGrid) - 1.0F;
      if (u * u + v * v > 1.0F) continue;
      ++in_disc;
      const float x = cx + radius * u;  // corner convention: pixel k spans [k, k + 1]
      const float y = cy + radius * v;
      if (!(x >= 0.0F && y >= 0.0F && x < static_cast<float>(width) &&
            y < static_cast<float>(height))) {
        continue;
      }
      if (use_mask && probe_mask_.at(static_cast<int>(x), static_cast<int>(y)) != 0) continue;
      ++visible;
    }
  }
  return in_disc > 0 ? static_cast<float>(visible) / static_cast<float>(in_disc) : 0.0F;
}

void DroguePipeline::maybe_refresh_template(imaging::ConstImageU8 grey) noexcept {
  const tracker::TrackResult& t = report_.track;
  const float s = 1.0F + t.p[0];
  const float r = config_.refresh_scale;
  const bool moved = s > r || s * r < 1.0F;
  const bool forced = s > config_.refresh_force_scale || s * config_.refresh_force_scale < 1.0F;
  const bool by_scale = moved && (t.in_image_share >= config_.refresh_min_share || forced);
  // Incomplete template: the drogue is back in (nearly) full view, the
  // template still lacks what the probe hid when it was taken.
  const float margin = config_.incomplete_refresh_margin;
  const bool incomplete = margin > 0.0F && t.in_image_share + margin <= 1.0F &&
                          visible_share(report_.roi, grey.width(), grey.height()) >=
                              std::fmax(config_.refresh_min_share, t.in_image_share + margin);
  if (!by_scale && !incomplete) return;
  // Re-measure the side on the rim (as at a detection) when nearly every ray
  // sees it and it agrees with the tracked width: the tracker's scale error
  // is not carried into the new template.
  const tracker::RoiF tr = report_.roi;
  const float cx = tr.x + 0.5F * tr.width - 0.5F;
  const float cy = tr.y + 0.5F * tr.height - 0.5F;
  const detector::ScaleFit rim = measure_scale(grey, cx, cy, 0.5F * tr.width, 0.9F, 1.1F);
  const bool side_measured =
      rim.ok && rim.rays >= config_.refresh_rim_min_rays &&
      std::fabs(2.0F * rim.radius - tr.width) <= config_.refresh_rim_tolerance * tr.width;
  if (side_measured) {
    report_.roi = tracker::RoiF{cx + 0.5F - rim.radius, cy + 0.5F - rim.radius, 2.0F * rim.radius,
                                2.0F * rim.radius};
  } else if (!by_scale) {
    return;  // incomplete only: retaken with a measured side, on a later frame
  }
  report_.init = tracker_.refresh(grey, report_.roi);
  if (report_.init == tracker::InitStatus::Ok) {
    appearance_.capture(grey, report_.roi, probe_mask_);
    report_.refreshed = true;
    ++report_.refreshes;
    return;
  }
  // The tracked ROI was refused as a template (e.g. mostly outside the
  // image): this frame's position stands, the next frame detects.
  tracking_ = false;
  ++report_.losses;
}

// The dark centre's refined contour, checked for coverage and size; its
// point count (0: not usable).
int DroguePipeline::centre_contour(imaging::ConstImageU8 grey) noexcept {
  int n = detector_.extract_dark_centre_contour(grey, covering_rect(report_.roi),
                                                config_.detector.dark_threshold, contour_,
                                                config_.ellipse_max_points, probe_mask_);
  if (n < pose::kMinEllipsePoints) return 0;
  // Centre estimate: the centroid of the boundary points.
  float cx = 0.0F;
  float cy = 0.0F;
  for (int i = 0; i < n; ++i) {
    cx += contour_[i].x;
    cy += contour_[i].y;
  }
  cx /= static_cast<float>(n);
  cy /= static_cast<float>(n);
  // The drogue's centre is concentric with the drogue: a dark blob whose
  // centroid is off the ROI's centre by more than a quarter of the expected
  // centre radius (at least 2 px) is not it, or not all of it (dark-band
  // design, light approach at 3.9 m: the probe's nozzle over a 24 px centre
  // left a sliver whose outline, bounded by the mask, looked whole and read
  // the centre ratio 64 % large; the track was refused until it ended).
  const float r_centre_px = 0.5F * report_.roi.width *
                            static_cast<float>(config_.pose.centre_diameter_m /
                                               config_.pose.drogue_diameter_m);
  const float roi_cx = report_.roi.x + 0.5F * report_.roi.width - 0.5F;
  const float roi_cy = report_.roi.y + 0.5F * report_.roi.height - 0.5F;
  if (std::hypot(cx - roi_cx, cy - roi_cy) > std::fmax(2.0F, 0.25F * r_centre_px)) return 0;
  // Sub-pixel edge (the thresholded boundary lies inside the true edge).
  n = detector::refine_contour_subpixel(grey, cx, cy, contour_, n, probe_mask_);
  report_.ellipse_points = n;
  if (n < pose::kMinEllipsePoints) return 0;
  report_.ellipse_coverage = detector::angular_coverage(contour_, n, cx, cy);
  if (report_.ellipse_coverage < config_.ellipse_min_coverage) return 0;
  // Size check against the tracked ROI.
  double rsum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double dx = static_cast<double>(contour_[i].x - cx);
    const double dy = static_cast<double>(contour_[i].y - cy);
    rsum += std::sqrt(dx * dx + dy * dy);
  }
  const double r_mean = rsum / static_cast<double>(n);
  const double r_expected = 0.5 * static_cast<double>(report_.roi.width) *
                            config_.pose.centre_diameter_m / config_.pose.drogue_diameter_m;
  // The throat-to-rim ratio against the drogue's (integrity): on a whole
  // centre only (a partial arc's mean radius about its centroid is biased).
  if (report_.ellipse_coverage >= config_.centre_whole_coverage && r_expected > 0.0) {
    report_.centre_ratio_error = static_cast<float>(r_mean / r_expected - 1.0);
  }
  const double tol = static_cast<double>(config_.ellipse_size_tolerance);
  if (!(r_mean >= (1.0 - tol) * r_expected && r_mean <= (1.0 + tol) * r_expected)) return 0;
  for (int i = 0; i < n; ++i) {
    contour_px_[i] =
        Eigen::Vector2d(static_cast<double>(contour_[i].x), static_cast<double>(contour_[i].y));
  }
  return n;
}

// The outline the drogue model's scale fit saw best on this frame (the
// fit the integrity check or the detection hand-off just ran around the
// ROI's centre): one concentric edge of known metric radius, which need not
// be the outer edge (a band as bright as the sky hides that one). At least
// rim_min_points points covering enough of 24 sectors, else 0.
int DroguePipeline::rim_contour() noexcept {
  float fraction = 1.0F;
  const int edge = scale_fitter_.strongest_edge(&fraction);
  const int n = edge < 0 ? 0 : scale_fitter_.edge_points(edge, rim_, detector::kScaleRays);
  rim_fraction_ = fraction;
  report_.rim_points = n;
  if (n < config_.rim_min_points) return 0;
  const tracker::RoiF& r = report_.roi;
  // Corner convention -> pixel centres.
  const float cx = r.x + 0.5F * r.width - 0.5F;
  const float cy = r.y + 0.5F * r.height - 0.5F;
  if (detector::angular_coverage(rim_, n, cx, cy, 24) < config_.ellipse_min_coverage) return 0;
  for (int i = 0; i < n; ++i) {
    rim_px_[i] = Eigen::Vector2d(static_cast<double>(rim_[i].x), static_cast<double>(rim_[i].y));
  }
  return n;
}

bool DroguePipeline::inclination(int centre_points, double* theta_rad) noexcept {
  // The dark centre's edge when it is whole (crisp against the collar, and
  // sub-pixel refined: within 1 deg of the truth on light and wave-20); else
  // the rim's edge points. The rim's outline is scalloped by the ribs and
  // read 5-10 deg on a face-on drogue: noise on an ellipse fit raises its
  // eccentricity, so the rim over-estimates the tilt, which is the safe side
  // for a bound (light seed 102 over the hangar: 20 frames range 6 % short,
  // misleading, with the centre hidden and the tilt taken as 3 %).
  const bool whole = centre_points > 0 && report_.ellipse_coverage >= config_.centre_whole_coverage;
  const int n = whole ? centre_points : rim_contour();
  if (n == 0) return false;
  const Eigen::Vector2d* pts = whole ? contour_px_ : rim_px_;
  const double radius =
      0.5 * (whole ? config_.pose.centre_diameter_m
                   : config_.pose.drogue_diameter_m * static_cast<double>(rim_fraction_));
  pose::ConicFit fit;
  if (pose::fit_conic(pose_.camera(), pose::Contour{pts, n}, config_.pose.pixel_sigma, fit) !=
      pose::PoseStatus::Ok) {
    return false;
  }
  pose::CircleSolutions sol;
  if (!pose::circle_from_conic(fit.C, radius, sol)) return false;
  double worst = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double tn = sol.centre[i].norm();
    if (!(tn > 0.0)) return false;
    const double c = std::fabs(sol.normal[i].dot(sol.centre[i])) / tn;
    worst = std::fmax(worst, std::acos(std::fmin(1.0, c)));
  }
  // Beyond 60 deg the bound (1 / cos - 1 = 100 %) says nothing useful:
  // treat as not measured.
  if (!(worst < 1.0471975511965976)) return false;
  *theta_rad = worst;
  return true;
}

bool DroguePipeline::ellipse_pose(imaging::ConstImageU8 grey) noexcept {
  const int nc = centre_contour(grey);
  // A whole dark centre has a clean edge (bright collar around it); the rim's
  // outer edge is against whatever the background is. The rim is fitted
  // when the centre is partly hidden.
  const bool centre_whole = nc > 0 && report_.ellipse_coverage >= config_.centre_whole_coverage;
  const int nr = config_.ellipse_on_rim && !centre_whole ? rim_contour() : 0;
  pose::PoseInput input;
  if (nr > 0) {
    // The rim (3x the centre's size) as the fitted circle; the dark centre,
    // when usable, disambiguates the two solutions (concentric circles).
    input.ellipse.outer = pose::Contour{rim_px_, nr};
    input.ellipse.outer_radius_m =
        0.5 * config_.pose.drogue_diameter_m * static_cast<double>(rim_fraction_);
    if (nc > 0) {
      input.ellipse.inner = pose::Contour{contour_px_, nc};
      input.ellipse.inner_radius_m = 0.5 * config_.pose.centre_diameter_m;
    }
    report_.ellipse_on_rim = true;
  } else if (nc > 0) {
    input.ellipse.outer = pose::Contour{contour_px_, nc};
    input.ellipse.outer_radius_m = 0.5 * config_.pose.centre_diameter_m;
  } else {
    return false;
  }
  pose_.select(pose::Estimator::Ellipse);
  report_.pose_status = pose_.estimate(input, report_.pose);
  return report_.pose_status == pose::PoseStatus::Ok;
}

void DroguePipeline::estimate_pose(executive::Measurement& out) noexcept {
  out = executive::Measurement{};
  out.state = state();
  out.exposure_ns = exposure_ns_;
  out.frame_sequence = sequence_;
  out.image_moved = report_.processed && report_.probe_outline == ProbeOutline::Moved;
  if (report_.stage == Stage::Track) {
    const tracker::TrackResult& t = report_.track;
    out.criteria.mae = static_cast<double>(t.mae_coarse);
    out.criteria.inside_percent = 100.0 * static_cast<double>(t.in_image_share);
    if (have_previous_roi_) {
      // As the tracker measured them for thrB (against its prediction).
      out.criteria.jump_xy_px = static_cast<double>(t.jump_xy_px);
      out.criteria.jump_width_px = static_cast<double>(t.jump_width_px);
    }
    if (report_.found) {
      previous_roi_ = t.roi;
      have_previous_roi_ = true;
    }
  }
  if (!report_.processed || !report_.found) {
    have_last_position_ = false;
    out.integrity = report_.integrity;  // why, when a check refused the frame itself
    return;
  }

  // The homography pose first: it is the fallback, and the ellipse pose's
  // range is checked against it.
  pose::PoseInput input;
  const tracker::RoiF& r = report_.roi;
  input.roi = pose::RoiBox{static_cast<double>(r.x), static_cast<double>(r.y),
                           static_cast<double>(r.x + r.width), static_cast<double>(r.y + r.height)};
  pose_.select(pose::Estimator::Homography);
  pose::PoseEstimate homography{};
  const pose::PoseStatus hs = pose_.estimate(input, homography);
  bool ok = hs == pose::PoseStatus::Ok;
  report_.pose_status = hs;
  report_.pose = homography;
  if (ok) report_.pose_source = PoseSource::Homography;
  const bool want_ellipse =
      config_.estimator == pose::Estimator::Ellipse && config_.pose.centre_diameter_m > 0.0;
  if (want_ellipse && ok && ellipse_pose(grey_)) {
    const double rh = homography.t_cam.norm();
    const double d = (report_.pose.t_cam - homography.t_cam).norm();
    // Nor may it jump from the last frame's position (the drogue moves a
    // few cm per frame at 60 Hz).
    const bool jump = have_last_position_ &&
                      (report_.pose.t_cam - last_position_).norm() > config_.ellipse_max_step * rh;
    if (d <= config_.ellipse_max_disagreement * rh && !jump) {
      report_.pose_source = PoseSource::Ellipse;
    } else {
      report_.pose_status = hs;
      report_.pose = homography;
    }
  } else if (want_ellipse) {
    report_.pose_status = hs;
    report_.pose = homography;
  }
  // The step test compares ellipse positions only: after a homography frame
  // (biased by inclination) it would hold the estimate on the homography.
  have_last_position_ = ok && report_.pose_source == PoseSource::Ellipse;
  if (!ok) report_.integrity |= integrity::kFaultPose;
  out.integrity = report_.integrity;
  if (!ok) return;
  last_position_ = report_.pose.t_cam;
  out.position_m = report_.pose.t_probe;
  out.sigma_m = report_.pose.sigma_probe;
  out.bias_m =
      integrity::scale_bias(scale_error_, report_.pose.t_cam, config_.pose.extrinsic.R_probe_cam);
  out.valid = !integrity::has_fault(report_.integrity);
}

}  // namespace aarvis::pipeline
