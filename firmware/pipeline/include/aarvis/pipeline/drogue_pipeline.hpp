#pragma once
// The vision pipeline of the paper's fig. 5, as one cycle's work for the
// executive: detection while the drogue is lost (L = 1), template
// initialisation on every fresh detection, HMPMR-ICIA tracking until one of the
// switching criteria fires, and the 3D position of what was found.
//
//   Detecting --(detector found + tracker init ok)--> Tracking
//   Tracking  --(tracker lost: thrA, thrB, thrC, diverged)--> Detecting
//   any       --(reset())--> Detecting
//
// A detection is itself a measurement (its ROI gives a pose), so the frame
// that finds the drogue is published as valid; tracking starts on the next
// frame, as in the paper. After a loss the next frame runs detection.
//
// All buffers are members (several MB): create one static instance at init.
// No heap, no exceptions; every stage bounded by its component's bound.
#include <cstdint>

#include "aarvis/detector/detector.hpp"
#include "aarvis/detector/drogue_model.hpp"
#include "aarvis/detector/scale_fit.hpp"
#include "aarvis/executive/cycle_work.hpp"
#include "aarvis/imaging/image.hpp"
#include "aarvis/pipeline/appearance_monitor.hpp"
#include "aarvis/pipeline/probe_outline_monitor.hpp"
#include "aarvis/pose/pose.hpp"
#include "aarvis/tracker/tracker.hpp"

namespace aarvis::pipeline {

struct PipelineConfig {
  tracker::TrackerConfig tracker{};
  detector::DetectorConfig detector{};
  pose::PoseConfig pose{};
  pose::Estimator estimator = pose::Estimator::Homography;
  // Ellipse pose: at most this many dark-centre contour points are fitted.
  int ellipse_max_points = 512;
  // Ellipse pose checks (beyond the paper; the pose falls back to the
  // homography when one fails): the refined contour must cover at least this
  // share of the 36 angular sectors around its centroid (a short arc, e.g.
  // the probe over the centre, fits an ellipse poorly), and its mean radius
  // must agree with the tracked ROI (centre/drogue diameter ratio) within
  // +- ellipse_size_tolerance.
  float ellipse_min_coverage = 0.6F;
  float ellipse_size_tolerance = 0.2F;
  // ... and its position must be within this share of the range from the
  // homography pose's (whose own error is ~8 % of range at 20 deg).
  double ellipse_max_disagreement = 0.10;
  // ... and within this share of the range from the last frame's position
  // (when the last frame's came from the ellipse pose).
  double ellipse_max_step = 0.04;
  // When the dark centre's contour covers less than centre_whole_coverage of
  // its sectors, fit the drogue model's best-seen edge instead (the scale
  // fit's points on one concentric outline, at least rim_min_points, covering
  // ellipse_min_coverage of 24 sectors); the partial centre, if usable, then
  // disambiguates. The probe hides the centre at the bottom of the wave
  // motion, the rim only on a few rays; a whole centre is preferred because
  // the rim's edge is against the background (tanker clutter).
  bool ellipse_on_rim = true;
  float centre_whole_coverage = 0.9F;
  int rim_min_points = 20;
  // Template refresh (beyond the paper): when the tracked scale has moved by
  // this factor from the template's, the template is taken again from the
  // frame at the tracked ROI, provided at least refresh_min_share of it is
  // in view and off the probe; at refresh_force_scale it is taken whatever
  // the share. The tracker's scale bound (4x) and its 512 px image region
  // would otherwise end a track whose drogue grows from 87 to 350 px.
  float refresh_scale = 1.4F;
  float refresh_min_share = 0.8F;
  float refresh_force_scale = 2.5F;
  // At a refresh the ROI side is re-measured on the drogue model's edges
  // when at least this many of its 48 rays see the edge and the result is
  // within this share of the tracked width.
  int refresh_rim_min_rays = 40;
  float refresh_rim_tolerance = 0.05F;
  // Incomplete-template refresh (found on the spiral at 91 % occlusion): a
  // template taken while the probe hid half of the drogue (a re-detection as
  // it comes out from behind the probe) keeps those pixels unused after the
  // drogue is back in full view: the tracker's share (thrC) stays near 50 %,
  // its scale is held (min_share_for_scale) and the range drifts (1 m at
  // 2.3 m); thrC then ends the next pass behind the probe at 41 % occlusion.
  // When the share of the tracked disc in the image and off the probe is at
  // least refresh_min_share and exceeds the tracker's share by this margin,
  // the template is retaken, only with the side re-measured on the rim (the
  // half-hidden detection measured it +3.5 %). 0 disables.
  float incomplete_refresh_margin = 0.15F;
  // The drogue's concentric edges (docs/drogue-model.md): every scale
  // measurement (detection hand-off, refresh, the integrity check's rim)
  // fits them together. model_from_templates: measured from the template
  // bank as it is added (add_template), else `model` (a model file).
  bool model_from_templates = true;
  detector::DrogueModel model{};
  // A fit whose edges do not line up (the largest per-edge mean residual
  // above max(px, share x radius)) is a rim fault, not a measurement.
  float model_max_edge_bias_px = 1.5F;
  float model_max_edge_bias = 0.03F;
  // Integrity monitors on every tracked frame (docs/integrity.md):
  // - appearance: the ZNCC of the tracked region's cells against the
  //   template's (AppearanceMonitor) below min_appearance_zncc is a fault;
  // - rim: the outer radius measured on the model's edges around the
  //   tracked centre (ScaleFitter) with
  //   at least rim_check_min_rays rays: |2 r / side - 1| above
  //   rim_check_tolerance is a fault, below it the scale error whose
  //   position bias the protection level carries; unmeasured, the bias is
  //   unmonitored_scale of the position.
  // - centre: on a whole dark centre, (its mean radius / the ROI's) against
  //   centre_diameter_m / drogue_diameter_m beyond centre_ratio_tolerance is
  //   a fault (the ROI is on another edge, or the centre is not the drogue's).
  // - tilt: the homography pose takes the drogue as seen face-on; an
  //   inclination theta shrinks one axis by cos(theta), so the tracked side
  //   lies between D f cos(theta) / X and D f / X and the range is up to
  //   1 / cos(theta) - 1 long (6.4 % at 20 deg; wave-20 showed 8 % with the
  //   other errors). theta is measured on the whole dark centre's contour,
  //   else on the rim's edge points (an over-estimate), by a conic fit, the
  //   larger of its two circle solutions; that share is added to the scale
  //   bias. Each of scale and tilt that cannot be measured adds
  //   unmonitored_scale instead.
  //   A measured tilt is held for tilt_hold_frames, widened by
  //   tilt_rate_rad_per_frame each (1 deg per frame: 60 deg/s, wave-20's
  //   fastest is ~25 deg/s).
  float min_appearance_zncc = 0.5F;
  float centre_ratio_tolerance = 0.05F;
  int tilt_hold_frames = 15;
  double tilt_rate_rad_per_frame = 0.017453292519943295;
  int rim_check_min_rays = 24;
  float rim_check_tolerance = 0.05F;
  double unmonitored_scale = 0.03;
  // While the rim cannot be measured, the scale share grows by this each
  // frame from the last measured one (or unmonitored_scale): 0.25 % per
  // frame, 15 % per second, several times the drift the tracker showed
  // with the drogue overfilling the frame (5 % in a second).
  double scale_growth_per_frame = 0.0025;
  // Image geometry (ProbeOutlineMonitor): the probe mask's outline must show
  // the probe's edges where they were learned at power-up. A frame whose
  // outline moved is an image fault and nothing runs on it; the frames
  // before the reference is learned are image faults too (the work runs).
  bool probe_outline_check = true;
};

// Which stage ran on a frame (the state after it is executive::VisionState:
// a successful detection runs Detect and leaves the pipeline Tracking).
enum class Stage : std::uint8_t { Detect, Track };

// Pose source actually used this frame (the ellipse pose falls back to the
// homography pose when its contour does not give an ellipse).
enum class PoseSource : std::uint8_t { None, Homography, Ellipse };

// Everything the pipeline knows about its last frame: for the replay tool,
// the ground reports and tests.
struct PipelineReport {
  Stage stage = Stage::Detect;      // what ran on this frame
  bool processed = false;           // a fresh frame was processed
  bool found = false;               // detector found / tracker kept the drogue
  tracker::RoiF roi{};              // drogue ROI (frame pixels, corner convention)
  detector::Detection detection{};  // valid when mode == Detect
  detector::ScaleFit rim{};         // the model's edges measured around a detection's centre
  tracker::TrackResult track{};     // valid when mode == Track
  tracker::InitStatus init = tracker::InitStatus::Ok;  // last template init
  pose::PoseStatus pose_status = pose::PoseStatus::InvalidRoi;
  PoseSource pose_source = PoseSource::None;
  pose::PoseEstimate pose{};
  std::uint32_t detections = 0;  // frames on which detection found the drogue
  std::uint32_t losses = 0;      // Tracking -> Detecting transitions
  std::uint32_t refreshes = 0;   // template refreshes while tracking
  bool refreshed = false;        // the template was refreshed on this frame
  int ellipse_points = 0;        // refined contour points (ellipse pose)
  float ellipse_coverage = 0;    // their angular coverage
  int rim_points = 0;            // rim edge points found (ellipse pose)
  bool ellipse_on_rim = false;   // the ellipse pose fitted the rim (else the centre)
  // Integrity monitors of this frame (tracked frames; NaN when not measured).
  float appearance_zncc = 0.0F;
  float rim_scale_error = 0.0F;  // 2 r_rim / ROI side - 1
  float centre_ratio_error = 0.0F;  // (centre radius / ROI radius) / model ratio - 1
  float inclination_deg = 0.0F;     // drogue tilt from the rim's conic (larger solution)
  // The image's geometry (fresh frames): the probe outline's state, and the
  // share of its learned points in place on this frame (NaN when not
  // checked; Moved under ProbeOutlineMonitor::kMinShare).
  ProbeOutline probe_outline = ProbeOutline::Off;
  float probe_outline_share = 0.0F;
  // and the zoom test's best zoom about the image centre (fraction; 0 if
  // none scores above 0, or the test is still learning) with its score
  // (Moved from ProbeZoomCheck::kMinScore); NaN when not checked.
  float probe_outline_zoom = 0.0F;
  float probe_outline_zoom_score = 0.0F;
  std::uint16_t integrity = 0;   // integrity::Fault bits
};

class DroguePipeline final : public executive::CycleWork {
 public:
  DroguePipeline() noexcept;

  // Init: configuration, camera and probe mask (frame-sized, nonzero = probe;
  // may be empty). Returns false for a configuration a component refuses.
  bool configure(const PipelineConfig& config, const pose::CameraModel& camera,
                 imaging::ConstImageU8 probe_mask) noexcept;
  // Init: one reference template (grey crop of the drogue's bounding square).
  bool add_template(imaging::ConstImageU8 grey_template) noexcept;
  int template_count() const noexcept { return detector_.template_count(); }
  // The drogue model in use (from the configuration or the bank so far).
  const detector::DrogueModel& model() const noexcept { return model_; }
  const detector::ModelBuilder& model_builder() const noexcept { return model_builder_; }

  void detect_or_track(const executive::CycleInput& in) noexcept override;
  void estimate_pose(executive::Measurement& out) noexcept override;
  void reset() noexcept override;

  executive::VisionState state() const noexcept {
    return tracking_ ? executive::VisionState::Tracking : executive::VisionState::Detecting;
  }
  const PipelineReport& report() const noexcept { return report_; }

 private:
  // Returns a grey view of the frame: the frame itself, or its luma copied
  // out of a YUYV buffer. Empty if the frame does not fit.
  imaging::ConstImageU8 luma_view(const hal::Frame& frame) noexcept;
  bool check_geometry(imaging::ConstImageU8 grey) noexcept;
  void run_detection(imaging::ConstImageU8 grey) noexcept;
  void run_tracking(imaging::ConstImageU8 grey) noexcept;
  void refine_roi_by_rim(imaging::ConstImageU8 grey) noexcept;
  // The model fit around (cx, cy); a fit whose edges disagree is not ok
  // and raises the rim fault.
  detector::ScaleFit measure_scale(imaging::ConstImageU8 grey, float cx, float cy,
                                   float expected_radius, float min_factor = 0.8F,
                                   float max_factor = 1.25F) noexcept;
  void maybe_refresh_template(imaging::ConstImageU8 grey) noexcept;
  void check_integrity(imaging::ConstImageU8 grey) noexcept;
  // The drogue's inclination from the whole dark centre's contour (the
  // centre_contour() just run, centre_points of it), else from the rim's
  // edge points (an over-estimate); false if neither gives one.
  bool inclination(int centre_points, double* theta_rad) noexcept;
  float visible_share(const tracker::RoiF& roi, int width, int height) const noexcept;
  bool ellipse_pose(imaging::ConstImageU8 grey) noexcept;
  int centre_contour(imaging::ConstImageU8 grey) noexcept;
  int rim_contour() noexcept;

  PipelineConfig config_{};
  detector::Detector detector_;
  tracker::Tracker tracker_;
  pose::DroguePoseEstimator pose_{};
  bool tracking_ = false;
  bool have_previous_roi_ = false;
  tracker::RoiF previous_roi_{};
  bool have_last_position_ = false;
  Eigen::Vector3d last_position_ = Eigen::Vector3d::Zero();  // camera frame, last valid frame
  imaging::ConstImageU8 grey_{};        // this cycle's frame, valid until the pose stage
  imaging::ConstImageU8 probe_mask_{};  // caller-owned, lives as long as the pipeline
  std::int64_t exposure_ns_ = 0;
  std::uint32_t sequence_ = 0;
  PipelineReport report_{};
  AppearanceMonitor appearance_{};
  ProbeOutlineMonitor probe_outline_{};
  detector::DrogueModel model_{};
  detector::ModelBuilder model_builder_{};
  detector::ScaleFitter scale_fitter_{};
  double scale_error_ = 0.0;  // this frame's scale error bound for the bias (share)
  double last_tilt_rad_ = 0.0;  // the last measured inclination of this track
  int tilt_age_ = 0;            // frames since (tilt_hold_frames: none to hold)
  double last_scale_error_ = 0.0;  // the rim's last measured |2 r / side - 1|
  double scale_bound_ = 0.0;       // the scale share the last frame's bias used
  int scale_age_ = 0;              // frames since
  imaging::FixedImage<std::uint8_t, imaging::kMaxFrameWidth, imaging::kMaxFrameHeight> luma_;
  static constexpr int kMaxContour = 1024;
  detector::ContourPoint contour_[kMaxContour] = {};
  Eigen::Vector2d contour_px_[kMaxContour];
  detector::ContourPoint rim_[detector::kScaleRays] = {};
  Eigen::Vector2d rim_px_[detector::kScaleRays];
  float rim_fraction_ = 1.0F;  // rim_'s edge, share of the outer radius
};

}  // namespace aarvis::pipeline
