// aarvis-calib: a ROS camera_info file converts to OpenCV YAML that reads back
// equal; the sanity checks pass a good calibration and flag bad ones; a
// refused file is named.
#include <fstream>
#include <string>

#include "aarvis/calibration/calibration.hpp"
#include "calib_check.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;

namespace {
std::string tmp(const char* n) { return std::string(AARVIS_TEST_TMP) + "/" + n; }
void write_file(const std::string& p, const std::string& t) { std::ofstream(p) << t; }
std::string ros(const char* k, const char* d) {
  return std::string(
             "image_width: 640\nimage_height: 480\ncamera_name: probe_cam\n"
             "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [") +
         k +
         "]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
         "  data: [" +
         d + "]\n";
}
}  // namespace

TEST_GROUP(CalibTool){};

TEST(CalibTool, RosCameraInfoConvertsToOpenCvThatReadsBackEqual) {
  const std::string in = tmp("ros.yaml");
  const std::string out = tmp("opencv.yaml");
  write_file(in, ros("1080, 0, 319.5, 0, 1081, 239.5, 0, 0, 1", "-0.1, 0.02, 0.001, -0.001, 0"));
  STRCMP_EQUAL("", calib_tool::convert_to_opencv(in, out).c_str());
  const calib_tool::CheckReport a = calib_tool::check(in);
  const calib_tool::CheckReport b = calib_tool::check(out);
  CHECK(a.loaded && b.loaded);
  STRCMP_EQUAL("ROS camera_info", a.format.c_str());
  STRCMP_EQUAL("OpenCV FileStorage", b.format.c_str());
  DOUBLES_EQUAL(a.k.fx, b.k.fx, 1e-9);
  DOUBLES_EQUAL(a.k.fy, b.k.fy, 1e-9);
  DOUBLES_EQUAL(a.k.cy, b.k.cy, 1e-9);
  DOUBLES_EQUAL(a.k.k1, b.k.k1, 1e-12);
  DOUBLES_EQUAL(a.k.p2, b.k.p2, 1e-12);
  LONGS_EQUAL(640, b.k.width);
  // The paper's camera: 8 mm lens, 7.4 um pixels: ~33 x 25 deg.
  DOUBLES_EQUAL(33.0, b.hfov_deg, 1.0);
  CHECK(b.roundtrip_max_px < 1e-3);
  CHECK(b.monotonic);
  CHECK_TEXT(b.warnings.empty(), calib_tool::format_report(b).c_str());
  DOUBLES_EQUAL(1080 * 0.61 / 2.4, b.drogue_px_at_2_4m, 1e-9);
}

TEST(CalibTool, SanityChecksFlagAnOffCentrePrincipalPointAndFoldingDistortion) {
  const std::string in = tmp("bad.yaml");
  write_file(in, ros("500, 0, 100, 0, 600, 239.5, 0, 0, 1", "-0.9, 0, 0, 0, 0"));
  const calib_tool::CheckReport r = calib_tool::check(in);
  CHECK(r.loaded);
  const std::string text = calib_tool::format_report(r);
  CHECK_TEXT(text.find("principal point") != std::string::npos, text.c_str());
  CHECK_TEXT(text.find("fy/fx") != std::string::npos, text.c_str());
  CHECK_FALSE(r.monotonic);
}

TEST(CalibTool, ARefusedFileIsNamed) {
  const std::string in = tmp("refused.yaml");
  write_file(in, "image_width: 640\nimage_height: 480\n");
  const calib_tool::CheckReport r = calib_tool::check(in);
  CHECK_FALSE(r.loaded);
  CHECK_TEXT(r.error.find("refused.yaml") != std::string::npos, r.error.c_str());
  const std::string e = calib_tool::convert_to_opencv(tmp("no_such.yaml"), tmp("x.yaml"));
  CHECK_TEXT(e.find("no_such.yaml") != std::string::npos, e.c_str());
}
