#pragma once
// aarvis-calib: validate a calibration file (OpenCV FileStorage or ROS
// camera_info YAML) through aarvis::calibration, the firmware's own reader
// and sanity checks (so it refuses exactly what aarvis-fw refuses, with the
// same message), print its parameters and what the checks measured, convert
// camera_info to OpenCV YAML. Host only.
#include <string>
#include <vector>

#include "aarvis/calibration/calibration.hpp"
#include "aarvis/pose/camera_model.hpp"

namespace aarvis::calib_tool {

struct CheckReport {
  bool loaded = false;
  std::string error;   // the loader's message (names file and field) if !loaded
  std::string format;  // "OpenCV FileStorage" | "ROS camera_info"
  pose::CameraIntrinsics k{};
  calibration::IntrinsicsSanity sanity{};  // what calibration::check_intrinsics measured
  double principal_offset_px = 0;          // |(cx, cy) - image centre|
  double drogue_px_at_2_4m = 0, drogue_px_at_7m = 0;  // 0.61 m drogue, on axis
  std::vector<std::string> warnings;  // advisory, stricter than the refusals
};

CheckReport check(const std::string& path);
std::string format_report(const CheckReport& r);
// Reads any supported format and writes OpenCV FileStorage YAML. Returns
// an empty string on success, else the error message.
std::string convert_to_opencv(const std::string& in, const std::string& out);

// The command line (main() is only this): `args` without the program name.
// Returns the exit code: 0 ok (warnings printed) or help, 1 refused / I-O
// error, 2 usage (unknown or extra argument), 3 warnings with --strict.
int run(const std::vector<std::string>& args, std::string& out, std::string& err);

}  // namespace aarvis::calib_tool
