// Calibration YAML: OpenCV FileStorage and ROS camera_info, errors naming the
// file and the key, the OpenCV writer round trip.
#include <cstdio>
#include <cstring>
#include <string>

#include "aarvis/calibration/calibration.hpp"
#include "alloc_guard.hpp"

// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

using aarvis::calibration::CalibrationFormat;
using aarvis::calibration::CalibrationStatus;
using aarvis::io::ErrorText;
using aarvis::pose::CameraIntrinsics;

namespace {

// As OpenCV's calibration sample writes it (cv::FileStorage).
const char* const kOpenCv = R"(%YAML:1.0
---
calibration_time: "Sun 13 Dec 2026 10:00:00 UTC"
nr_of_frames: 25
image_width: 640
image_height: 480
board_width: 9
board_height: 6
square_size: 2.5e-02
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.0805000000000000e+03, 0., 3.2125000000000000e+02, 0.,
       1.0797500000000000e+03, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -5.0000000000000003e-02, 1.0000000000000000e-02,
       1.0000000000000000e-03, -2.0000000000000000e-03,
       2.9999999999999997e-04 ]
avg_reprojection_error: 2.1e-01
)";

// As ROS camera_calibration writes ost.yaml.
const char* const kRos = R"(image_width: 1280
image_height: 1024
camera_name: probe_cam
camera_matrix:
  rows: 3
  cols: 3
  data: [900.0, 0.0, 640.0, 0.0, 901.0, 512.0, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1, -0.2, 0.0, 0.0, 0.05]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [900.0, 0.0, 640.0, 0.0, 0.0, 901.0, 512.0, 0.0, 0.0, 0.0, 1.0, 0.0]
)";

std::string tmp_path(const char* name) { return std::string(AARVIS_TEST_TMP) + "/" + name; }

CalibrationStatus parse(const std::string& text, CameraIntrinsics& k, ErrorText& e) {
  return aarvis::calibration::load_calibration_text(text.c_str(), text.size(), "cam.yaml", k, e);
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const std::size_t p = s.find(from);
  CHECK(p != std::string::npos);
  return s.replace(p, from.size(), to);
}

// Expects `text` refused with `status`, the message naming the file and `key`.
void expect_error(const std::string& text, CalibrationStatus status, const char* key) {
  CameraIntrinsics k;
  k.fx = 123.0;
  ErrorText e;
  LONGS_EQUAL(static_cast<int>(status), static_cast<int>(parse(text, k, e)));
  STRCMP_CONTAINS("cam.yaml", e.c_str());
  STRCMP_CONTAINS(key, e.c_str());
  DOUBLES_EQUAL(123.0, k.fx, 0.0);  // untouched
}

}  // namespace

TEST_GROUP(Calibration){};

TEST(Calibration, ReadsOpenCvFileStorage) {
  CameraIntrinsics k;
  ErrorText e;
  CalibrationFormat f = CalibrationFormat::Unknown;
  LONGS_EQUAL(static_cast<int>(CalibrationStatus::Ok),
              static_cast<int>(aarvis::calibration::load_calibration_text(
                  kOpenCv, std::strlen(kOpenCv), "cam.yaml", k, e, &f)));
  CHECK(f == CalibrationFormat::OpenCv);
  LONGS_EQUAL(640, k.width);
  LONGS_EQUAL(480, k.height);
  DOUBLES_EQUAL(1080.5, k.fx, 0.0);
  DOUBLES_EQUAL(1079.75, k.fy, 0.0);
  DOUBLES_EQUAL(321.25, k.cx, 0.0);
  DOUBLES_EQUAL(239.5, k.cy, 0.0);
  DOUBLES_EQUAL(-0.05, k.k1, 1e-17);
  DOUBLES_EQUAL(0.01, k.k2, 1e-17);
  DOUBLES_EQUAL(0.001, k.p1, 1e-17);
  DOUBLES_EQUAL(-0.002, k.p2, 1e-17);
  DOUBLES_EQUAL(0.0003, k.k3, 1e-17);
}

TEST(Calibration, ReadsRosCameraInfo) {
  CameraIntrinsics k;
  ErrorText e;
  CalibrationFormat f = CalibrationFormat::Unknown;
  aarvis::test::AllocGuard guard;  // init-time code: libyaml allocates (leaks: CppUTest checks)
  CHECK(aarvis::calibration::load_calibration_text(kRos, std::strlen(kRos), "cam.yaml", k, e, &f) ==
        CalibrationStatus::Ok);
  CHECK(guard.allocations() > 0);
  CHECK(f == CalibrationFormat::RosCameraInfo);
  LONGS_EQUAL(1280, k.width);
  DOUBLES_EQUAL(901.0, k.fy, 0.0);
  DOUBLES_EQUAL(512.0, k.cy, 0.0);
  DOUBLES_EQUAL(0.1, k.k1, 0.0);
  DOUBLES_EQUAL(0.05, k.k3, 0.0);
}

TEST(Calibration, AcceptsFourAndEightCoefficientsWhenTheExtrasAreZero) {
  CameraIntrinsics k;
  ErrorText e;
  const std::string four =
      replace(replace(kRos, "cols: 5", "cols: 4"), "0.0, 0.0, 0.05]", "0.0, 0.0]");
  CHECK(parse(four, k, e) == CalibrationStatus::Ok);
  DOUBLES_EQUAL(0.0, k.k3, 0.0);
  const std::string eight =
      replace(replace(kRos, "cols: 5", "cols: 8"), "0.05]", "0.05, 0.0, 0.0, 0.0]");
  CHECK(parse(eight, k, e) == CalibrationStatus::Ok);
  const std::string rational =
      replace(replace(kRos, "cols: 5", "cols: 8"), "0.05]", "0.05, 0.3, 0.0, 0.0]");
  expect_error(rational, CalibrationStatus::Unsupported, "distortion_coefficients[5]");
}

TEST(Calibration, ScaledCameraMatrixIsNormalised) {
  CameraIntrinsics k;
  ErrorText e;
  CHECK(parse(replace(kRos, "[900.0, 0.0, 640.0, 0.0, 901.0, 512.0, 0.0, 0.0, 1.0]",
                      "[1800.0, 0.0, 1280.0, 0.0, 1802.0, 1024.0, 0.0, 0.0, 2.0]"),
              k, e) == CalibrationStatus::Ok);
  DOUBLES_EQUAL(900.0, k.fx, 0.0);
  DOUBLES_EQUAL(901.0, k.fy, 0.0);
  DOUBLES_EQUAL(512.0, k.cy, 0.0);
}

TEST(Calibration, MissingKeysAreNamed) {
  expect_error(replace(kOpenCv, "image_width: 640\n", ""), CalibrationStatus::MissingKey,
               "'image_width'");
  expect_error(replace(kRos, "distortion_coefficients:", "distortion_coeffs:"),
               CalibrationStatus::MissingKey, "'distortion_coefficients'");
  expect_error(replace(kOpenCv, "   dt: d\n", ""), CalibrationStatus::MissingKey,
               "camera_matrix.dt");
  expect_error(replace(kRos, "  data: [900.0", "  dota: [900.0"), CalibrationStatus::MissingKey,
               "camera_matrix.data");
}

TEST(Calibration, NaNAndMalformedNumbersAreNamed) {
  expect_error(replace(kOpenCv, "1.0797500000000000e+03", ".nan"), CalibrationStatus::BadValue,
               "camera_matrix.data[4]");
  expect_error(replace(kRos, "901.0", "nan"), CalibrationStatus::BadValue, "camera_matrix.data[4]");
  expect_error(replace(kRos, "0.1, -0.2", "0.1, inf"), CalibrationStatus::BadValue,
               "distortion_coefficients.data[1]");
  expect_error(replace(kRos, "image_height: 1024", "image_height: 10x24"),
               CalibrationStatus::BadValue, "image_height");
  expect_error(replace(kRos, "image_height: 1024", "image_height: -3"), CalibrationStatus::BadValue,
               "image_height");
  expect_error(replace(kRos, "0.0, 0.0, 1.0]\ndistortion", "0.0, 1.0]\ndistortion"),
               CalibrationStatus::BadValue, "camera_matrix.data");
}

TEST(Calibration, SingularSkewedAndUnsupportedModelsAreRefused) {
  expect_error(replace(kRos, "[900.0, 0.0, 640.0", "[0.0, 0.0, 640.0"), CalibrationStatus::Singular,
               "camera_matrix");
  expect_error(replace(kRos, "[900.0, 0.0, 640.0", "[900.0, 3.0, 640.0"),
               CalibrationStatus::Unsupported, "camera_matrix");
  expect_error(replace(kRos, "plumb_bob", "equidistant"), CalibrationStatus::Unsupported,
               "distortion_model");
}

TEST(Calibration, NotYamlIsAParseErrorWithTheLine) {
  expect_error("image_width: 640\ncamera_matrix: [1, 2\n  : : :\n", CalibrationStatus::ParseError,
               "line");
  expect_error("just a scalar\n", CalibrationStatus::ParseError, "mapping");
  expect_error("", CalibrationStatus::ParseError, "mapping");
}

TEST(Calibration, MissingFileIsNamed) {
  CameraIntrinsics k;
  ErrorText e;
  const std::string p = tmp_path("no-such-calib.yaml");
  CHECK(aarvis::calibration::load_calibration(p.c_str(), k, e) == CalibrationStatus::OpenFailed);
  STRCMP_CONTAINS("no-such-calib.yaml", e.c_str());
}

TEST(Calibration, WriterRoundTripsBitExactThroughAFile) {
  CameraIntrinsics k = aarvis::pose::default_sim_intrinsics();
  k.fx = 1080.0;  // an integer value must still be written as a real
  k.fy = 1081.123456789012345;
  k.cy = 240.25;
  k.k1 = -0.2345678901234567;
  k.p2 = 1e-5;
  k.k3 = 0.0;
  ErrorText e;
  const std::string p = tmp_path("calib_roundtrip.yaml");
  CHECK(aarvis::calibration::write_opencv_calibration(p.c_str(), k, e) == CalibrationStatus::Ok);
  CameraIntrinsics back;
  CalibrationFormat f = CalibrationFormat::Unknown;
  LONGS_EQUAL(static_cast<int>(CalibrationStatus::Ok),
              static_cast<int>(aarvis::calibration::load_calibration(p.c_str(), back, e, &f)));
  CHECK(f == CalibrationFormat::OpenCv);
  CHECK(std::memcmp(&k, &back, sizeof k) == 0);
  // The file reads as OpenCV writes it: header, tags, real numbers.
  std::FILE* file = std::fopen(p.c_str(), "rb");
  CHECK(file != nullptr);
  char buf[1024] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, file);
  std::fclose(file);
  CHECK(n > 0);
  CHECK(std::strncmp(buf, "%YAML:1.0\n", 10) == 0);
  STRCMP_CONTAINS("camera_matrix: !!opencv-matrix", buf);
  STRCMP_CONTAINS("data: [ 1080., 0., 320.,", buf);
}

TEST(Calibration, WriterRefusesInvalidIntrinsics) {
  ErrorText e;
  const std::string p = tmp_path("calib_bad.yaml");
  CHECK(aarvis::calibration::write_opencv_calibration(p.c_str(), CameraIntrinsics{}, e) ==
        CalibrationStatus::BadValue);
  STRCMP_CONTAINS("calib_bad.yaml", e.c_str());
}
