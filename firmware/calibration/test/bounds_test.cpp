// The loader's input bounds: duplicate keys, nesting depth, size, one
// document, keys per mapping; a directory or a FIFO is named, not read.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "aarvis/calibration/calibration.hpp"

// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

using aarvis::calibration::CalibrationStatus;
using aarvis::io::ErrorText;
using aarvis::pose::CameraIntrinsics;

namespace {

// As ROS camera_calibration writes ost.yaml (the paper's camera).
const char* const kRos = R"(image_width: 640
image_height: 480
camera_name: probe_cam
camera_matrix:
  rows: 3
  cols: 3
  data: [1080.0, 0.0, 319.5, 0.0, 1080.0, 239.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.05, 0.0, 0.0, 0.0, 0.0]
)";

const char* const kMatrix = R"(camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1080., 0., 319.5, 0., 1080., 239.5, 0., 0., 1. ]
)";

std::string tmp_path(const char* name) { return std::string(AARVIS_TEST_TMP) + "/" + name; }

CalibrationStatus parse(const std::string& text, ErrorText& e) {
  CameraIntrinsics k;
  return aarvis::calibration::load_calibration_text(text.c_str(), text.size(), "cam.yaml", k, e);
}

void expect(const std::string& text, CalibrationStatus status, const char* message) {
  ErrorText e;
  LONGS_EQUAL(static_cast<int>(status), static_cast<int>(parse(text, e)));
  STRCMP_CONTAINS(message, e.c_str());
}

CalibrationStatus load_file(const std::string& path, ErrorText& e) {
  CameraIntrinsics k;
  return aarvis::calibration::load_calibration(path.c_str(), k, e);
}

}  // namespace

TEST_GROUP(CalibrationBounds){};

TEST(CalibrationBounds, TheSampleLoads) {
  ErrorText e;
  CHECK_TEXT(parse(kRos, e) == CalibrationStatus::Ok, e.c_str());
  const std::string opencv = std::string("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n") +
                             kMatrix +
                             "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                             "   dt: d\n   data: [ -0.05, 0., 0., 0., 0. ]\n";
  CHECK_TEXT(parse(opencv, e) == CalibrationStatus::Ok, e.c_str());
}

TEST(CalibrationBounds, DuplicateKeysAreRefusedInEveryMapping) {
  // OpenCV: a second camera_matrix at the end (the first used to win).
  const std::string opencv = std::string("%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n") +
                             kMatrix +
                             "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n"
                             "   dt: d\n   data: [ -0.05, 0., 0., 0., 0. ]\n" +
                             kMatrix;
  expect(opencv, CalibrationStatus::DuplicateKey,
         "cam.yaml:15: duplicate key 'camera_matrix' (first at line 5)");
  // Read from a file, the lines are the same (the %YAML:1.0 line counts).
  const std::string path = tmp_path("dup_calib.yaml");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  CHECK(f != nullptr);
  CHECK(std::fputs(opencv.c_str(), f) >= 0);
  CHECK(std::fclose(f) == 0);
  ErrorText e;
  CHECK(load_file(path, e) == CalibrationStatus::DuplicateKey);
  STRCMP_EQUAL((path + ":15: duplicate key 'camera_matrix' (first at line 5)").c_str(), e.c_str());
  CHECK(std::remove(path.c_str()) == 0);
  // ROS, top level, quoted: the same key.
  expect(std::string(kRos) + "\"image_width\": 1280\n", CalibrationStatus::DuplicateKey,
         "cam.yaml:13: duplicate key 'image_width' (first at line 1)");
  // Inside a matrix.
  std::string nested = kRos;
  nested.replace(nested.find("  cols: 3\n"), 10, "  cols: 3\n  rows: 3\n");
  expect(nested, CalibrationStatus::DuplicateKey, "cam.yaml:7: duplicate key 'rows' (first at line 5)");
  // In a key the loader ignores: still ambiguous.
  expect(std::string(kRos) + "camera_name: other\n", CalibrationStatus::DuplicateKey,
         "duplicate key 'camera_name'");
}

TEST(CalibrationBounds, DeepNestingIsRefusedAtTheLimit) {
  std::string deep = std::string(kRos) + "extra: ";
  deep += std::string(static_cast<std::size_t>(aarvis::calibration::kMaxDepth) - 1, '[') +
          std::string(static_cast<std::size_t>(aarvis::calibration::kMaxDepth) - 1, ']') + "\n";
  ErrorText e;
  CHECK_TEXT(parse(deep, e) == CalibrationStatus::Ok, e.c_str());  // 32 levels with the root
  // 100 000 levels (200 KB) took 20.7 s in libyaml's scanner; now refused at 33.
  const std::string hostile(100000, '[');
  expect(hostile, CalibrationStatus::TooLarge, "cam.yaml:1: nested deeper than 32 levels");
  std::string lines;
  for (int i = 0; i < 1000; ++i) lines += "[\n";
  expect(lines, CalibrationStatus::TooLarge, "cam.yaml:33: nested deeper than 32 levels");
}

TEST(CalibrationBounds, SizeDocumentsAndKeyCountAreBounded) {
  const std::string big(aarvis::calibration::kMaxFileBytes + 1, ' ');
  expect(big, CalibrationStatus::TooLarge, "over the 1048576-byte limit");
  expect(std::string(kRos) + "---\nimage_width: 320\n", CalibrationStatus::ParseError,
         "cam.yaml:13: a second YAML document");
  std::string many = kRos;
  for (int i = 0; i < aarvis::calibration::kMaxKeys; ++i) many += "k" + std::to_string(i) + ": 0\n";
  expect(many, CalibrationStatus::TooLarge, "cam.yaml:1: a mapping of 262 keys (at most 256)");
  // A file over the limit is refused from its size, before it is read.
  const std::string path = tmp_path("big_calib.yaml");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  CHECK(f != nullptr);
  CHECK(std::fwrite(big.data(), 1, big.size(), f) == big.size());
  CHECK(std::fclose(f) == 0);
  ErrorText e;
  CHECK(load_file(path, e) == CalibrationStatus::TooLarge);
  STRCMP_CONTAINS("big_calib.yaml: 1048577 bytes, over the 1048576-byte limit", e.c_str());
  CHECK(std::remove(path.c_str()) == 0);
}

TEST(CalibrationBounds, ADirectoryOrAFifoIsNamedNotRead) {
  const std::string dir = tmp_path("dir_calib.yaml");
  (void)::rmdir(dir.c_str());
  CHECK(::mkdir(dir.c_str(), 0700) == 0);
  ErrorText e;
  CHECK(load_file(dir, e) == CalibrationStatus::OpenFailed);
  STRCMP_EQUAL((dir + ": is a directory, not a file").c_str(), e.c_str());
  CHECK(::rmdir(dir.c_str()) == 0);
  // A FIFO with no writer: opening it used to block forever.
  const std::string fifo = tmp_path("fifo_calib.yaml");
  (void)std::remove(fifo.c_str());
  CHECK(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(load_file(fifo, e) == CalibrationStatus::OpenFailed);
  STRCMP_EQUAL((fifo + ": is not a regular file (a FIFO, socket or device)").c_str(), e.c_str());
  CHECK(std::remove(fifo.c_str()) == 0);
}
