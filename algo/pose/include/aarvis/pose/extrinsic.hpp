#pragma once
// Camera-to-probe extrinsic: p_probe = R_probe_cam * p_cam + t_probe_cam.
//
// The paper (sec. 5.2.1) defines pR_c as a rotation of 90 deg about Y_c
// followed by 90 deg about the rotated Z_c. Composing the second rotation
// about the rotated axis on the right: R_probe_cam = Ry(90) * Rz(90) =
//   [0 0 1]
//   [1 0 0]
//   [0 1 0]
// so probe X = camera Z (forward, along the probe), probe Y = camera X
// (right), probe Z = camera Y (down): the aircraft body convention.
#include <Eigen/Core>

namespace aarvis::pose {

struct CameraToProbe {
  Eigen::Matrix3d R_probe_cam = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_probe_cam = Eigen::Vector3d::Zero();

  // 90 deg about Y_c, then 90 deg about the rotated Z_c (paper sec. 5.2.1)
  static CameraToProbe paper_default() noexcept;

  Eigen::Vector3d to_probe(const Eigen::Vector3d& p_cam) const noexcept;  // R * p + t
  // Rotates a covariance given in the camera frame: R C R^T.
  Eigen::Matrix3d covariance_to_probe(const Eigen::Matrix3d& cov_cam) const noexcept;
};

}  // namespace aarvis::pose
