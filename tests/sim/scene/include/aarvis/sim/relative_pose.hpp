#pragma once
// The drogue as the camera sees it at one instant.
//
// Frames: camera x right, y down, z forward (aarvis/pose/camera_model.hpp);
// drogue frame: origin at the centre of the coupling, x/y in the plane of
// the canopy rim, z along the drogue's axis pointing away from the receiver
// (face-on to the camera, R_cam_drogue = I).
#include <Eigen/Core>

namespace aarvis::sim {

struct RelativePose {
  double t_s = 0.0;
  Eigen::Vector3d drogue_cam = Eigen::Vector3d(0.0, 0.0, 5.0);  // coupling centre, camera frame (m)
  Eigen::Matrix3d R_cam_drogue = Eigen::Matrix3d::Identity();
  // Camera attitude relative to its start (rad): moves the far background.
  double camera_yaw_rad = 0.0;
  double camera_pitch_rad = 0.0;
};

}  // namespace aarvis::sim
