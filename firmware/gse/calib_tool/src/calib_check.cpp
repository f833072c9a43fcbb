#include "calib_check.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "aarvis/calibration/calibration.hpp"

namespace aarvis::calib_tool {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDrogueDiameterM = 0.61;

double deg(double rad) { return rad * 180.0 / kPi; }
}  // namespace

CheckReport check(const std::string& path) {
  CheckReport r;
  io::ErrorText err;
  calibration::CalibrationFormat fmt = calibration::CalibrationFormat::Unknown;
  if (calibration::load_calibration(path.c_str(), r.k, err, &fmt) !=
      calibration::CalibrationStatus::Ok) {
    r.error = err.c_str();
    return r;
  }
  r.loaded = true;
  r.format = fmt == calibration::CalibrationFormat::RosCameraInfo ? "ROS camera_info"
                                                                  : "OpenCV FileStorage";
  const pose::CameraModel cam(r.k);
  const double w = r.k.width;
  const double h = r.k.height;
  // Field of view through the (undistorted) left/right and top/bottom edge midpoints.
  const Eigen::Vector2d l = cam.undistort_to_normalized({-0.5, 0.5 * h - 0.5});
  const Eigen::Vector2d rr = cam.undistort_to_normalized({w - 0.5, 0.5 * h - 0.5});
  const Eigen::Vector2d t = cam.undistort_to_normalized({0.5 * w - 0.5, -0.5});
  const Eigen::Vector2d b = cam.undistort_to_normalized({0.5 * w - 0.5, h - 0.5});
  r.hfov_deg = deg(std::atan(rr.x()) - std::atan(l.x()));
  r.vfov_deg = deg(std::atan(b.y()) - std::atan(t.y()));
  r.principal_offset_px = std::hypot(r.k.cx - (0.5 * w - 0.5), r.k.cy - (0.5 * h - 0.5));
  r.aspect = r.k.fy / r.k.fx;
  // Round trip over a 9x9 grid of pixels, rays at 3 m.
  for (int j = 0; j <= 8; ++j) {
    for (int i = 0; i <= 8; ++i) {
      const Eigen::Vector2d px((w - 1) * i / 8.0, (h - 1) * j / 8.0);
      const Eigen::Vector2d n = cam.undistort_to_normalized(px);
      const Eigen::Vector2d back = cam.project(Eigen::Vector3d(3 * n.x(), 3 * n.y(), 3));
      r.roundtrip_max_px = std::fmax(r.roundtrip_max_px, (back - px).norm());
    }
  }
  // Distortion must not fold back inside the image: the distorted radius
  // grows along the diagonal up to the corner's ideal radius.
  const Eigen::Vector2d corner = cam.undistort_to_normalized({-0.5, -0.5});
  const double rmax = 1.5 * corner.norm();
  double prev = 0;
  for (int s = 1; s <= 200; ++s) {
    const double rad = rmax * s / 200.0;
    const Eigen::Vector2d d = cam.distort_normalized({rad / std::sqrt(2.0), rad / std::sqrt(2.0)});
    if (d.norm() <= prev) r.monotonic = false;
    prev = d.norm();
  }
  r.drogue_px_at_2_4m = r.k.fx * kDrogueDiameterM / 2.4;
  r.drogue_px_at_7m = r.k.fx * kDrogueDiameterM / 7.0;
  char b2[200];
  if (r.principal_offset_px > 0.1 * std::fmin(w, h)) {
    (void)std::snprintf(b2, sizeof b2,
                        "principal point %.1f px from the image centre (> 10 %% of the short side)",
                        r.principal_offset_px);
    r.warnings.emplace_back(b2);
  }
  if (std::fabs(r.aspect - 1.0) > 0.05) {
    (void)std::snprintf(b2, sizeof b2, "fy/fx = %.3f: non-square pixels or a bad fit", r.aspect);
    r.warnings.emplace_back(b2);
  }
  if (r.roundtrip_max_px > 0.05) {
    (void)std::snprintf(b2, sizeof b2,
                        "undistort/project round trip off by %.3f px: distortion too strong for "
                        "the %d-iteration undistortion",
                        r.roundtrip_max_px, pose::CameraModel::kUndistortIterations);
    r.warnings.emplace_back(b2);
  }
  if (!r.monotonic) {
    r.warnings.emplace_back(
        "distortion folds over inside the image (radius not increasing along the diagonal)");
  }
  if (r.hfov_deg < 5 || r.hfov_deg > 150) {
    (void)std::snprintf(b2, sizeof b2, "horizontal field of view %.1f deg is implausible",
                        r.hfov_deg);
    r.warnings.emplace_back(b2);
  }
  return r;
}

std::string format_report(const CheckReport& r) {
  std::ostringstream o;
  if (!r.loaded) {
    o << "refused: " << r.error << "\n";
    return o.str();
  }
  char b[256];
  o << "format " << r.format << "\n";
  (void)std::snprintf(b, sizeof b,
                      "image %dx%d\nfx %.3f  fy %.3f  cx %.3f  cy %.3f\n"
                      "k1 %.6g  k2 %.6g  p1 %.6g  p2 %.6g  k3 %.6g\n",
                      r.k.width, r.k.height, r.k.fx, r.k.fy, r.k.cx, r.k.cy, r.k.k1, r.k.k2, r.k.p1,
                      r.k.p2, r.k.k3);
  o << b;
  (void)std::snprintf(b, sizeof b,
                      "field of view %.2f x %.2f deg; principal point %.1f px off centre; "
                      "fy/fx %.4f\n",
                      r.hfov_deg, r.vfov_deg, r.principal_offset_px, r.aspect);
  o << b;
  (void)std::snprintf(b, sizeof b,
                      "reprojection round trip (9x9 grid): max %.2e px; distortion %s\n",
                      r.roundtrip_max_px, r.monotonic ? "monotonic to the corners" : "FOLDS OVER");
  o << b;
  (void)std::snprintf(b, sizeof b, "0.61 m drogue on axis: %.0f px at 2.4 m, %.0f px at 7 m\n",
                      r.drogue_px_at_2_4m, r.drogue_px_at_7m);
  o << b;
  for (const std::string& w : r.warnings) o << "warning: " << w << "\n";
  o << (r.warnings.empty() ? "ok\n" : "ok, with warnings\n");
  return o.str();
}

std::string convert_to_opencv(const std::string& in, const std::string& out) {
  pose::CameraIntrinsics k;
  io::ErrorText err;
  if (calibration::load_calibration(in.c_str(), k, err) != calibration::CalibrationStatus::Ok) {
    return err.c_str();
  }
  if (calibration::write_opencv_calibration(out.c_str(), k, err) !=
      calibration::CalibrationStatus::Ok) {
    return err.c_str();
  }
  return {};
}

}  // namespace aarvis::calib_tool
