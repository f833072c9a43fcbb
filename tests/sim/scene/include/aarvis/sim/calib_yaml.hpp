#pragma once
// calib.yaml in OpenCV FileStorage format (%YAML:1.0, image_width,
// image_height, camera_matrix and distortion_coefficients as
// !!opencv-matrix), as the pose/calibration loader reads it.
// Local writer until the shared one in firmware/calibration is available.
#include <string>

#include "aarvis/pose/camera_model.hpp"

namespace aarvis::sim {

std::string calib_yaml_text(const pose::CameraIntrinsics& k);
// Throws std::runtime_error naming the file if it cannot be written.
void write_calib_yaml(const std::string& path, const pose::CameraIntrinsics& k);

}  // namespace aarvis::sim
