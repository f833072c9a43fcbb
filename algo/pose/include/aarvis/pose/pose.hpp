#pragma once
// Drogue 3D position from one image (paper sec. 4.5, eq. 12-14), and an
// ellipse (conic) estimator that also recovers the drogue plane orientation.
//
// Both estimators are selectable through DroguePoseEstimator, both return a
// PoseStatus (never NaN, never an exception, no heap) and both report the
// first-order covariance of the position for a stated pixel noise sigma.
//
// Drogue frame (world plane of eq. 13): origin at the drogue centre, x_w and
// y_w in the drogue plane (along image x and y when fronto-parallel), the
// plane is z_w = 0. For the homography pose the ROI corners map to the
// square (-D/2, -D/2), (D/2, -D/2), (D/2, D/2), (-D/2, D/2).
#include <cstdint>

#include <Eigen/Core>

#include "aarvis/pose/camera_model.hpp"
#include "aarvis/pose/extrinsic.hpp"

namespace aarvis::pose {

enum class PoseStatus : std::uint8_t {
  Ok,
  InvalidCamera,  // intrinsics not valid
  InvalidConfig,  // diameter / sigma not positive and finite
  InvalidRoi,     // zero or negative width/height
  NonFinite,      // a non-finite input coordinate
  Degenerate,     // collinear corners / singular homography
  TooFewPoints,   // ellipse fit on fewer than kMinEllipsePoints
  TooManyPoints,  // more than kMaxEllipsePoints
  NotAnEllipse,   // the fitted conic is not a real ellipse
  BehindCamera,   // the solution is not in front of the camera
};
const char* to_string(PoseStatus s) noexcept;

enum class Estimator : std::uint8_t { Homography, Ellipse };

// How the ellipse estimator chose between its two (normal, centre) solutions.
enum class Disambiguation : std::uint8_t {
  None,        // homography pose, or a fronto-parallel circle (one solution)
  Concentric,  // the normal common to both concentric circles
  Temporal,    // the normal nearest the previous frame's
  Unresolved,  // no cue: the solution with the smaller inclination is given
};

struct PoseConfig {
  double drogue_diameter_m = 0.61;  // rim diameter D (paper's square side)
  double centre_diameter_m = 0.0;   // dark centre diameter (0: unknown)
  double pixel_sigma = 0.5;         // stated pixel noise, per coordinate [px]
  // The ellipse pose refuses a contour whose RMS distance to the fitted
  // ellipse exceeds this (NotAnEllipse): not a view of a circle.
  double max_ellipse_rms_px = 3.0;
  CameraToProbe extrinsic = CameraToProbe::paper_default();
};

// Axis-aligned ROI in pixel-corner coordinates (the tracker's convention:
// pixel i spans [i, i + 1]), in the distorted image: the box spans
// [x0, x1] x [y0, y1]. The camera model uses OpenCV's pixel-centre
// coordinates (pixel i centred at i), so the corners are shifted by -0.5
// before undistortion. An integer imaging::Rect r covering pixels
// r.x .. r.x + r.width - 1 is roi_from_rect(r.x, r.y, r.width, r.height).
struct RoiBox {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};
RoiBox roi_from_rect(int x, int y, int width, int height) noexcept;

struct PoseEstimate {
  Estimator estimator = Estimator::Homography;
  Eigen::Vector3d t_cam = Eigen::Vector3d::Zero();    // drogue centre, camera frame [m]
  Eigen::Vector3d t_probe = Eigen::Vector3d::Zero();  // drogue centre, probe frame [m]
  Eigen::Matrix3d cov_cam = Eigen::Matrix3d::Zero();  // first order, from pixel_sigma [m^2]
  Eigen::Matrix3d cov_probe = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sigma_probe = Eigen::Vector3d::Zero();  // sqrt(diag(cov_probe)) [m]
  Eigen::Vector3d sigma_cam = Eigen::Vector3d::Zero();
  // Drogue plane normal in the camera frame, unit, pointing from the drogue
  // towards the camera. The homography pose gives r3 of eq. 13 (for the
  // paper's axis-aligned square it is always close to -z).
  Eigen::Vector3d normal_cam = Eigen::Vector3d(0, 0, -1);
  bool has_orientation = false;  // true for the ellipse pose
  double inclination_rad = 0;    // angle between normal_cam and -t_cam
  Disambiguation disambiguation = Disambiguation::None;
  // Ellipse pose: the rejected solution (for diagnostics / next frame).
  Eigen::Vector3d alt_normal_cam = Eigen::Vector3d(0, 0, -1);
  Eigen::Vector3d alt_t_cam = Eigen::Vector3d::Zero();
  // Image of the drogue centre (distorted, pixel-centre coordinates).
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
};

// ---- the paper's pose (eq. 13-14) ------------------------------------------

// Normalised DLT homography from 4 correspondences: world plane (x_w, y_w) ->
// image (ideal normalised or pixel). Points are conditioned (Hartley), the
// 8x9 system is solved by a fixed-size 9x9 JacobiSVD. False if degenerate.
bool homography_dlt4(const Eigen::Vector2d (&world)[4], const Eigen::Vector2d (&image)[4],
                     Eigen::Matrix3d& H) noexcept;

// Paper's pose from 4 distorted pixel corners (order: the images of the plane
// square's (-,-), (+,-), (+,+), (-,+) corners, i.e. TL, TR, BR, BL for an ROI).
// Corners are undistorted, H = DLT(square -> undistorted pixels),
// lambda = sqrt(|K^-1 h1| |K^-1 h2|) (the geometric mean of eq. 14's two
// equal-in-theory norms), t = K^-1 h3 / lambda with the sign giving t_z > 0.
// Covariance: each of the 8 corner coordinates has independent noise sigma.
PoseStatus homography_pose(const CameraModel& cam, const PoseConfig& cfg,
                           const Eigen::Vector2d (&corners_px)[4], PoseEstimate& out) noexcept;
// Same for the tracker's axis-aligned ROI; covariance from independent noise
// sigma on each of the 4 box edges.
PoseStatus homography_pose(const CameraModel& cam, const PoseConfig& cfg, const RoiBox& roi,
                           PoseEstimate& out) noexcept;

// ---- ellipse (conic) pose ----------------------------------------------------

inline constexpr int kMinEllipsePoints = 6;
inline constexpr int kMaxEllipsePoints = 4096;

// A contour of distorted pixel points in pixel-centre (OpenCV) coordinates,
// e.g. from the detector's contour extractor.
struct Contour {
  const Eigen::Vector2d* points = nullptr;
  int count = 0;
};

// Conic x^T C x = 0 in ideal normalised coordinates x = (u, v, 1), fitted to
// the undistorted contour (direct ellipse-specific least squares, Halir and
// Flusser's stable form, on conditioned points). cov6 is the first-order
// covariance of the 6 coefficients (a, b, c, d, e, f) of
// a u^2 + b u v + c v^2 + d u + e v + f (scale-normalised, |theta| = 1) for
// independent pixel noise sigma on each point coordinate.
struct ConicFit {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 6, 1> theta = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> cov6 = Eigen::Matrix<double, 6, 6>::Zero();
  double rms_residual_px = 0;  // approximate geometric residual
  // Conditioning of the fit: C = T^T conic(theta) T.
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
};
PoseStatus fit_conic(const CameraModel& cam, const Contour& contour, double pixel_sigma,
                     ConicFit& fit) noexcept;

// The two closed-form solutions for a circle of radius r seen as the conic C
// (normalised coordinates). normal[i] points from the drogue to the camera;
// centre[i] is the circle centre (its image is the pole of the vanishing
// line, C^-1 n, not the ellipse centre). False if C is not a real ellipse
// cone or a solution lies behind the camera.
struct CircleSolutions {
  Eigen::Vector3d normal[2];
  Eigen::Vector3d centre[2];
};
bool circle_from_conic(const Eigen::Matrix3d& C, double radius, CircleSolutions& s) noexcept;

// Ellipse pose from the rim (or dark-centre) contour of radius outer_radius_m.
// Disambiguation: if an `inner` contour of a concentric circle is given
// (e.g. the dark centre), the solution whose centre image (the pole of its
// vanishing line) is the same for both conics; else if `previous_normal` is
// given, the solution nearest it; else the solution with the smaller
// inclination (Disambiguation::Unresolved). inner_radius_m is informative.
struct EllipseInput {
  Contour outer;
  double outer_radius_m = 0.305;
  Contour inner;  // count 0: not used
  double inner_radius_m = 0.0;
  const Eigen::Vector3d* previous_normal = nullptr;
};
PoseStatus ellipse_pose(const CameraModel& cam, const PoseConfig& cfg, const EllipseInput& in,
                        PoseEstimate& out) noexcept;

// ---- selectable front end ------------------------------------------------------

struct PoseInput {
  RoiBox roi{};            // used by Estimator::Homography
  EllipseInput ellipse{};  // used by Estimator::Ellipse
};

class DroguePoseEstimator {
 public:
  DroguePoseEstimator() noexcept = default;
  DroguePoseEstimator(const CameraModel& cam, const PoseConfig& cfg, Estimator which) noexcept
      : cam_(cam), cfg_(cfg), which_(which) {}
  void select(Estimator which) noexcept { which_ = which; }
  Estimator selected() const noexcept { return which_; }
  const PoseConfig& config() const noexcept { return cfg_; }
  const CameraModel& camera() const noexcept { return cam_; }
  // Runs the selected estimator. For the ellipse pose without an explicit
  // previous_normal, the last good normal is used for temporal continuity.
  PoseStatus estimate(const PoseInput& in, PoseEstimate& out) noexcept;
  void reset() noexcept { have_last_normal_ = false; }

 private:
  CameraModel cam_{};
  PoseConfig cfg_{};
  Estimator which_ = Estimator::Homography;
  Eigen::Vector3d last_normal_ = Eigen::Vector3d(0, 0, -1);
  bool have_last_normal_ = false;
};

}  // namespace aarvis::pose
