#include "calib_check.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace aarvis::calib_tool {

namespace {
constexpr double kDrogueDiameterM = 0.61;
constexpr double kOffCentreShare = 0.10;  // of the short side: warn beyond
constexpr double kAspectWarn = 0.05;      // |fy/fx - 1|: warn beyond
}  // namespace

CheckReport check(const std::string& path) {
  CheckReport r;
  io::ErrorText err;
  calibration::CalibrationFormat fmt = calibration::CalibrationFormat::Unknown;
  // The loader runs calibration::check_intrinsics: what it refuses is
  // refused here with the firmware's message.
  if (calibration::load_calibration(path.c_str(), r.k, err, &fmt) !=
      calibration::CalibrationStatus::Ok) {
    r.error = err.c_str();
    return r;
  }
  r.loaded = true;
  r.format = fmt == calibration::CalibrationFormat::RosCameraInfo ? "ROS camera_info"
                                                                  : "OpenCV FileStorage";
  // Passed once in the loader; called again for the figures it measured.
  (void)calibration::check_intrinsics(r.k, path.c_str(), err, &r.sanity);
  const double w = r.k.width;
  const double h = r.k.height;
  r.principal_offset_px = std::hypot(r.k.cx - (0.5 * w - 0.5), r.k.cy - (0.5 * h - 0.5));
  r.drogue_px_at_2_4m = r.k.fx * kDrogueDiameterM / 2.4;
  r.drogue_px_at_7m = r.k.fx * kDrogueDiameterM / 7.0;
  char b[200];
  if (r.principal_offset_px > kOffCentreShare * std::fmin(w, h)) {
    (void)std::snprintf(b, sizeof b,
                        "principal point %.1f px from the image centre (> 10 %% of the short side)",
                        r.principal_offset_px);
    r.warnings.emplace_back(b);
  }
  if (std::fabs(r.sanity.aspect - 1.0) > kAspectWarn) {
    (void)std::snprintf(b, sizeof b, "fy/fx = %.3f: non-square pixels or a bad fit",
                        r.sanity.aspect);
    r.warnings.emplace_back(b);
  }
  return r;
}

std::string format_report(const CheckReport& r) {
  std::ostringstream o;
  if (!r.loaded) {
    o << "refused: " << r.error << "\n";
    return o.str();
  }
  const calibration::IntrinsicsSanity& q = r.sanity;
  char b[256];
  o << "format " << r.format << "\n";
  (void)std::snprintf(b, sizeof b,
                      "image %dx%d\nfx %.3f  fy %.3f  cx %.3f  cy %.3f\n"
                      "k1 %.6g  k2 %.6g  p1 %.6g  p2 %.6g  k3 %.6g\n",
                      r.k.width, r.k.height, r.k.fx, r.k.fy, r.k.cx, r.k.cy, r.k.k1, r.k.k2, r.k.p1,
                      r.k.p2, r.k.k3);
  o << b;
  (void)std::snprintf(b, sizeof b,
                      "field of view (pinhole) %.2f x %.2f deg; principal point %.1f px off "
                      "centre; fy/fx %.4f\n",
                      q.hfov_deg, q.vfov_deg, r.principal_offset_px, q.aspect);
  o << b;
  if (q.fold_r > 0.0) {
    (void)std::snprintf(b, sizeof b, "radial distortion folds at r = %.3f, beyond the image\n",
                        q.fold_r);
  } else {
    (void)std::snprintf(b, sizeof b, "radial distortion monotonic out to r = %.2f (85 deg)\n",
                        calibration::kMaxIdealRadius);
  }
  o << b;
  (void)std::snprintf(b, sizeof b,
                      "farthest corner r_d %.4f (ideal r %.4f); r_d/r %.4f to %.4f\n"
                      "undistort round trip (%dx%d grid): max %.2e px\n",
                      q.corner_rd, q.corner_r, q.min_scale, q.max_scale, calibration::kRoundTripGrid,
                      calibration::kRoundTripGrid, q.roundtrip_max_px);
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
