#pragma once
// Camera calibration files: read at init (may allocate, inside libyaml),
// never on the flight path.
//
// Two formats are read, the ones the usual tools write:
//  - OpenCV FileStorage YAML (`%YAML:1.0` header; calibrateCamera samples,
//    camera_calibration_parsers): keys image_width, image_height and the
//    `!!opencv-matrix` maps camera_matrix and distortion_coefficients
//    {rows, cols, dt, data};
//  - ROS camera_info YAML (camera_calibration, camera_info_manager): keys
//    image_width, image_height, camera_matrix {rows, cols, data},
//    distortion_model (plumb_bob), distortion_coefficients {rows, cols, data}.
// A file that cannot be opened or parsed, a missing key, a malformed or
// non-finite number, a wrong matrix size, a singular or skewed K, or a
// distortion model other than (k1, k2, p1, p2, k3) is refused with a
// message naming the file and the key. Extra keys (rectification and
// projection matrices, calibration time, ...) are ignored.
#include <cstddef>
#include <cstdint>

#include "aarvis/io/error_text.hpp"
#include "aarvis/pose/camera_model.hpp"

namespace aarvis::calibration {

enum class CalibrationStatus : std::uint8_t {
  Ok,
  OpenFailed,   // the file cannot be opened
  ParseError,   // not YAML, or not a mapping at the top
  MissingKey,   // a required key is absent
  BadValue,     // malformed, non-finite, out of range or wrongly sized
  Unsupported,  // a distortion model or skew this camera model lacks
  Singular,     // K is singular (fx, fy or K[2][2] zero)
  WriteFailed,
};
const char* to_string(CalibrationStatus s) noexcept;

enum class CalibrationFormat : std::uint8_t { Unknown, OpenCv, RosCameraInfo };

// Reads `path` into `out` (untouched on failure).
CalibrationStatus load_calibration(const char* path, pose::CameraIntrinsics& out,
                                   io::ErrorText& error,
                                   CalibrationFormat* format = nullptr) noexcept;

// Same from text in memory; `name` stands for the file in messages.
CalibrationStatus load_calibration_text(const char* text, std::size_t length, const char* name,
                                        pose::CameraIntrinsics& out, io::ErrorText& error,
                                        CalibrationFormat* format = nullptr) noexcept;

// Writes `k` in OpenCV FileStorage format (readable by cv::FileStorage and
// by load_calibration). The simulator and the ground tools write calib.yaml
// with it.
CalibrationStatus write_opencv_calibration(const char* path, const pose::CameraIntrinsics& k,
                                           io::ErrorText& error) noexcept;

}  // namespace aarvis::calibration
