// aarvis-calib: a ROS camera_info file converts to OpenCV YAML that reads back
// equal; the simulator's calibrations pass; what the firmware's loader
// refuses is refused with its message; warnings flag what is only unusual;
// the command line refuses what it does not understand.
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <vector>

#include "aarvis/calibration/calibration.hpp"
#include "aarvis/sim/calib_yaml.hpp"
#include "aarvis/sim/scene_renderer.hpp"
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
  DOUBLES_EQUAL(33.0, b.sanity.hfov_deg, 1.0);
  CHECK(b.sanity.roundtrip_max_px < 1e-3);
  CHECK_TEXT(b.warnings.empty(), calib_tool::format_report(b).c_str());
  DOUBLES_EQUAL(1080 * 0.61 / 2.4, b.drogue_px_at_2_4m, 1e-9);
}

TEST(CalibTool, TheSimulatorsCalibrationsPass) {
  // What aarvis-sim writes as calib.yaml, at the scenarios' size and the
  // render tests' 160x120.
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{640, 480}, {160, 120}}) {
    const std::string in = tmp("sim_calib.yaml");
    write_file(in, sim::calib_yaml_text(sim::default_camera(w, h)));
    const calib_tool::CheckReport r = calib_tool::check(in);
    CHECK_TEXT(r.loaded, r.error.c_str());
    CHECK_TEXT(r.warnings.empty(), calib_tool::format_report(r).c_str());
  }
}

TEST(CalibTool, RefusesWhatTheFirmwareRefusesWithItsMessage) {
  // The cases: a principal point far outside, k1 = 1000 (it used to
  // print "ok"), a folding distortion, a duplicated camera_matrix.
  const std::string pp = ros("1080, 0, 1e5, 0, 1080, -1e5, 0, 0, 1", "0, 0, 0, 0, 0");
  const std::string k1 = ros("1080, 0, 319.5, 0, 1080, 239.5, 0, 0, 1", "1000, 0, 0, 0, 0");
  const std::string fold = ros("500, 0, 100, 0, 600, 239.5, 0, 0, 1", "-0.9, 0, 0, 0, 0");
  const std::string dup = ros("1080, 0, 319.5, 0, 1080, 239.5, 0, 0, 1", "0, 0, 0, 0, 0") +
                          "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 1, 0, 1, 1, 0, 0, 1]\n";
  for (const std::string& text : {pp, k1, fold, dup}) {
    const std::string in = tmp("calib.yaml");
    write_file(in, text);
    pose::CameraIntrinsics k;
    io::ErrorText firmware;
    CHECK(calibration::load_calibration(in.c_str(), k, firmware) !=
          calibration::CalibrationStatus::Ok);
    const calib_tool::CheckReport r = calib_tool::check(in);
    CHECK_FALSE(r.loaded);
    STRCMP_EQUAL(firmware.c_str(), r.error.c_str());
    STRCMP_EQUAL(("refused: " + r.error + "\n").c_str(), calib_tool::format_report(r).c_str());
  }
  write_file(tmp("calib.yaml"), pp);
  STRCMP_EQUAL((tmp("calib.yaml") +
                ": camera_matrix: principal point (100000, -100000) is outside the 640x480 image")
                   .c_str(),
               calib_tool::check(tmp("calib.yaml")).error.c_str());
}

TEST(CalibTool, WarningsFlagAnOffCentrePrincipalPointAndNonSquarePixels) {
  const std::string in = tmp("odd.yaml");
  write_file(in, ros("1000, 0, 200, 0, 1100, 239.5, 0, 0, 1", "-0.1, 0, 0, 0, 0"));
  const calib_tool::CheckReport r = calib_tool::check(in);
  CHECK_TEXT(r.loaded, r.error.c_str());
  LONGS_EQUAL(2, static_cast<long>(r.warnings.size()));
  const std::string text = calib_tool::format_report(r);
  STRCMP_CONTAINS("warning: principal point 119.5 px from the image centre", text.c_str());
  STRCMP_CONTAINS("warning: fy/fx = 1.100", text.c_str());
  STRCMP_CONTAINS("ok, with warnings", text.c_str());
  std::string out;
  std::string err;
  LONGS_EQUAL(3, calib_tool::run({"check", in, "--strict"}, out, err));
  LONGS_EQUAL(0, calib_tool::run({"check", in}, out, err));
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

TEST(CalibTool, ADirectoryOrAFifoIsNamed) {
  const std::string dir = tmp("calib_dir.yaml");
  (void)::rmdir(dir.c_str());
  CHECK(::mkdir(dir.c_str(), 0700) == 0);
  STRCMP_EQUAL((dir + ": is a directory, not a file").c_str(), calib_tool::check(dir).error.c_str());
  CHECK(::rmdir(dir.c_str()) == 0);
  const std::string fifo = tmp("calib_fifo.yaml");
  (void)::unlink(fifo.c_str());
  CHECK(::mkfifo(fifo.c_str(), 0600) == 0);
  STRCMP_CONTAINS("calib_fifo.yaml: is not a regular file", calib_tool::check(fifo).error.c_str());
  CHECK(::unlink(fifo.c_str()) == 0);
}

TEST(CalibTool, TheCommandLineRefusesUnknownAndExtraArguments) {
  const std::string good = tmp("good.yaml");
  write_file(good, ros("1080, 0, 319.5, 0, 1080, 239.5, 0, 0, 1", "-0.05, 0, 0, 0, 0"));
  std::string out;
  std::string err;
  LONGS_EQUAL(0, calib_tool::run({"check", good}, out, err));
  STRCMP_CONTAINS("ok\n", out.c_str());
  const std::vector<std::vector<std::string>> bad = {
      {"check", good, "--strcit"}, {"check", good, good}, {"check"},  {"convert", good},
      {"convert", good, tmp("o.yaml"), "x"}, {"chek", good},     {}};
  const char* const why[] = {"unknown option '--strcit' for check",
                             "extra argument '" ,
                             "check needs one FILE",
                             "convert needs IN and OUT",
                             "extra argument 'x'",
                             "unknown command 'chek'",
                             "no command"};
  for (std::size_t i = 0; i < bad.size(); ++i) {
    out.clear();
    err.clear();
    LONGS_EQUAL(2, calib_tool::run(bad[i], out, err));
    STRCMP_CONTAINS(why[i], err.c_str());
    STRCMP_CONTAINS("usage: aarvis-calib check FILE", err.c_str());
    STRCMP_EQUAL("", out.c_str());
  }
  for (const char* help : {"-h", "--help"}) {
    out.clear();
    err.clear();
    LONGS_EQUAL(0, calib_tool::run({help}, out, err));
    STRCMP_CONTAINS("usage: aarvis-calib check FILE", out.c_str());
    STRCMP_EQUAL("", err.c_str());
  }
}
