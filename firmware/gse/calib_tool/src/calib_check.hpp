#pragma once
// aarvis-calib: validate a calibration file (OpenCV FileStorage or ROS
// camera_info YAML, through aarvis::calibration, the firmware's own reader),
// print its parameters and reprojection sanity checks, convert camera_info
// to OpenCV YAML. Host only.
#include <string>
#include <vector>

#include "aarvis/pose/camera_model.hpp"

namespace aarvis::calib_tool {

struct CheckReport {
  bool loaded = false;
  std::string error;   // the loader's message (names file and key) if !loaded
  std::string format;  // "OpenCV FileStorage" | "ROS camera_info"
  pose::CameraIntrinsics k{};
  double hfov_deg = 0, vfov_deg = 0;  // through the undistorted edge midpoints
  double principal_offset_px = 0;     // |(cx, cy) - image centre|
  double aspect = 0;                  // fy / fx
  double roundtrip_max_px = 0;        // pixel -> undistort -> ray -> project, over a grid
  bool monotonic = true;              // distortion radius increases up to the corners
  double drogue_px_at_2_4m = 0, drogue_px_at_7m = 0;  // 0.61 m drogue, on axis
  std::vector<std::string> warnings;
};

CheckReport check(const std::string& path);
std::string format_report(const CheckReport& r);
// Reads any supported format and writes OpenCV FileStorage YAML. Returns
// an empty string on success, else the error message.
std::string convert_to_opencv(const std::string& in, const std::string& out);

}  // namespace aarvis::calib_tool
