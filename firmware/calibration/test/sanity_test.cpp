// check_intrinsics: each plausibility check fires on a calibration made to
// fail it, named by file and field; real calibrations pass; the loader and
// the writer refuse what it refuses, with its message.
#include <cstdio>
#include <string>

#include "aarvis/calibration/calibration.hpp"

// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

using aarvis::calibration::CalibrationStatus;
using aarvis::calibration::IntrinsicsSanity;
using aarvis::io::ErrorText;
using aarvis::pose::CameraIntrinsics;

namespace {

// The paper's camera (f = 1080 px, 640x480) with the given distortion.
CameraIntrinsics camera(double k1 = 0, double k2 = 0, double p1 = 0, double p2 = 0,
                        double k3 = 0) {
  CameraIntrinsics k;
  k.fx = k.fy = 1080.0;
  k.cx = 319.5;
  k.cy = 239.5;
  k.k1 = k1;
  k.k2 = k2;
  k.p1 = p1;
  k.p2 = p2;
  k.k3 = k3;
  k.width = 640;
  k.height = 480;
  return k;
}

void expect_ok(const CameraIntrinsics& k, IntrinsicsSanity* q = nullptr) {
  ErrorText e;
  CHECK_TEXT(aarvis::calibration::check_intrinsics(k, "cam.yaml", e, q) == CalibrationStatus::Ok,
             e.c_str());
}

// Refused as Implausible, the message naming the file, the field and `what`.
void expect_refused(const CameraIntrinsics& k, const char* field, const char* what) {
  ErrorText e;
  LONGS_EQUAL(static_cast<int>(CalibrationStatus::Implausible),
              static_cast<int>(aarvis::calibration::check_intrinsics(k, "cam.yaml", e)));
  STRCMP_CONTAINS((std::string("cam.yaml: ") + field + ": ").c_str(), e.c_str());
  STRCMP_CONTAINS(what, e.c_str());
}

std::string opencv_text(const CameraIntrinsics& k) {
  char b[600];
  (void)std::snprintf(b, sizeof b,
                      "%%YAML:1.0\n---\nimage_width: %d\nimage_height: %d\n"
                      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                      "   data: [ %.17g, 0., %.17g, 0., %.17g, %.17g, 0., 0., 1. ]\n"
                      "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                      "   dt: d\n   data: [ %.17g, %.17g, %.17g, %.17g, %.17g ]\n",
                      k.width, k.height, k.fx, k.cx, k.fy, k.cy, k.k1, k.k2, k.p1, k.p2, k.k3);
  return b;
}

}  // namespace

TEST_GROUP(CalibrationSanity){};

TEST(CalibrationSanity, RealCalibrationsPass) {
  IntrinsicsSanity q;
  expect_ok(aarvis::pose::default_sim_intrinsics(), &q);  // the boards' default camera
  DOUBLES_EQUAL(33.01, q.hfov_deg, 0.01);
  DOUBLES_EQUAL(25.06, q.vfov_deg, 0.01);
  DOUBLES_EQUAL(0.0, q.roundtrip_max_px, 1e-9);
  expect_ok(camera(-0.05), &q);  // what the simulator renders (sim::default_camera)
  CHECK(q.corner_r > q.corner_rd);  // barrel: the corner's ray is wider than its pixel
  DOUBLES_EQUAL(q.corner_rd, q.corner_r * q.min_scale, 1e-9);  // barrel: smallest there
  CHECK(q.roundtrip_max_px < 1e-9);
  expect_ok(camera(-0.3, 0.1, 0.001, -0.002, 0.01));  // strong barrel, tangential terms
  CameraIntrinsics wide = camera(-0.3, 0.1);          // a 94 deg lens
  wide.fx = wide.fy = 300.0;
  expect_ok(wide, &q);
  DOUBLES_EQUAL(93.7, q.hfov_deg, 0.1);
  CameraIntrinsics ros = camera(0.1, -0.2, 0, 0, 0.05);  // the ROS ost.yaml sample
  ros.fx = 900.0;
  ros.fy = 901.0;
  ros.cx = 640.0;
  ros.cy = 512.0;
  ros.width = 1280;
  ros.height = 1024;
  expect_ok(ros);
}

TEST(CalibrationSanity, PrincipalPointOutsideTheImageIsRefused) {
  CameraIntrinsics k = camera();
  k.cx = 1e5;
  k.cy = -1e5;
  ErrorText e;
  CHECK(aarvis::calibration::check_intrinsics(k, "calib.yaml", e) ==
        CalibrationStatus::Implausible);
  STRCMP_EQUAL("calib.yaml: camera_matrix: principal point (100000, -100000) is outside the "
               "640x480 image",
               e.c_str());
  k = camera();
  k.cx = 639.6;  // just past the right edge of the last pixel
  expect_refused(k, "camera_matrix", "principal point");
  k.cx = -0.5;  // on the left edge: inside
  k.cy = 479.5;
  expect_ok(k);
}

TEST(CalibrationSanity, FieldOfViewAndAspectOutsideTheirRangesAreRefused) {
  CameraIntrinsics k = camera();
  k.fx = k.fy = 8.0;  // the lens's 8 mm written for pixels: 177 deg
  expect_refused(k, "camera_matrix", "fx = 8 gives a horizontal field of view of 177 deg");
  k.fx = k.fy = 1080.0e3;  // a focal length in um: 0.03 deg
  expect_refused(k, "camera_matrix", "horizontal field of view");
  k = camera();
  k.height = 48;  // 2.5 deg high
  k.cy = 23.5;
  expect_refused(k, "camera_matrix", "fy = 1080 gives a vertical field of view of 2.55 deg");
  k = camera();
  k.fx = 320.0;  // cx typed for fx: 90 x 25 deg, fy/fx 3.4
  expect_refused(k, "camera_matrix", "fy/fx = 3.38 is outside the plausible 0.5 to 2");
  k.fx = 560.0;  // fy/fx 1.93: binned rows, accepted
  expect_ok(k);
}

TEST(CalibrationSanity, DistortionThatFoldsInsideTheImageIsRefused) {
  // dr_d/dr = 1 + 3 k1 r^2 = 0 at r = 0.550 (k1 = -1.1), where r_d = 0.367:
  // just short of the farthest corner's r_d = 0.370. At k1 = -1 the fold is
  // at r_d = 0.385, beyond the corner.
  expect_refused(camera(-1.1), "distortion_coefficients",
                 "radial distortion folds over at r = 0.550");
  IntrinsicsSanity q;
  expect_ok(camera(-1.0), &q);
  DOUBLES_EQUAL(0.577, q.fold_r, 1e-3);
  CHECK(q.corner_r < q.fold_r);
  // k3 makes it fold at a larger radius: a wide lens's corner.
  CameraIntrinsics k = camera(-0.35, 0.12, 0, 0, -0.02);
  k.fx = k.fy = 300.0;
  expect_refused(k, "distortion_coefficients", "folds over");
  // No fold before 85 deg off axis, but r_d grows too slowly to reach the
  // corner of a 150 deg image: that corner has no ray at all.
  k = camera(-0.0085, 3.3e-5);
  k.width = k.height = 640;
  k.cx = k.cy = 319.5;
  k.fx = k.fy = 86.0;
  IntrinsicsSanity none;
  ErrorText e;
  CHECK(aarvis::calibration::check_intrinsics(k, "cam.yaml", e, &none) ==
        CalibrationStatus::Implausible);
  STRCMP_CONTAINS("cam.yaml: distortion_coefficients: no ray within 85 deg of the axis reaches",
                  e.c_str());
  DOUBLES_EQUAL(0.0, none.fold_r, 0.0);
}

TEST(CalibrationSanity, ImplausibleRadialScaleIsRefused) {
  // k1 = 1000 is monotonic and invertible, but squeezes the image into 7 deg:
  // the corner's r_d is 5.5 times its ray's r.
  expect_refused(camera(1000.0), "distortion_coefficients", "r_d/r spans 1 to 5.51");
  IntrinsicsSanity q;
  expect_ok(camera(3.0), &q);  // 1.26 at the corner, accepted
  DOUBLES_EQUAL(1.26, q.max_scale, 0.005);
}

TEST(CalibrationSanity, TangentialFoldAndNonConvergenceAreRefused) {
  // p1 = 0.3 folds the map near the top-left corner (radially it is fine).
  expect_refused(camera(0, 0, 0.3), "distortion_coefficients",
                 "the distortion folds (Jacobian determinant");
  expect_ok(camera(0, 0, 0.25));
  // Radially plausible, no fold at any grid pixel, but the model's 10 Newton
  // steps from the distorted point end 133 px away at the top edge.
  expect_refused(camera(-0.65, 0.17, 0.22, 0.18, 0.59), "distortion_coefficients",
                 "undistorting pixel (59.5, -0.5) does not converge");
}

TEST(CalibrationSanity, InvalidIntrinsicsAreABadValue) {
  CameraIntrinsics k = camera();
  k.fx = -1.0;
  ErrorText e;
  CHECK(aarvis::calibration::check_intrinsics(k, "cam.yaml", e) == CalibrationStatus::BadValue);
  STRCMP_CONTAINS("cam.yaml", e.c_str());
}

TEST(CalibrationSanity, TheLoaderAndTheWriterRefuseWithTheSameMessage) {
  CameraIntrinsics bad = camera(1000.0);
  ErrorText expected;
  (void)aarvis::calibration::check_intrinsics(bad, "calib.yaml", expected);
  const std::string text = opencv_text(bad);
  CameraIntrinsics k;
  k.fx = 123.0;
  ErrorText e;
  LONGS_EQUAL(static_cast<int>(CalibrationStatus::Implausible),
              static_cast<int>(aarvis::calibration::load_calibration_text(
                  text.c_str(), text.size(), "calib.yaml", k, e)));
  STRCMP_EQUAL(expected.c_str(), e.c_str());
  DOUBLES_EQUAL(123.0, k.fx, 0.0);  // untouched
  const std::string path = std::string(AARVIS_TEST_TMP) + "/calib.yaml";
  CHECK(aarvis::calibration::write_opencv_calibration(path.c_str(), bad, e) ==
        CalibrationStatus::Implausible);
  STRCMP_CONTAINS("refusing to write ", e.c_str());
  STRCMP_CONTAINS("r_d/r spans", e.c_str());
  const std::string good = opencv_text(camera(-0.05));
  CHECK(aarvis::calibration::load_calibration_text(good.c_str(), good.size(), "calib.yaml", k, e) ==
        CalibrationStatus::Ok);
}
