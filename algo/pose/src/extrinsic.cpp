#include "aarvis/pose/extrinsic.hpp"

namespace aarvis::pose {

CameraToProbe CameraToProbe::paper_default() noexcept {
  // Ry(90) = [0 0 1; 0 1 0; -1 0 0], Rz(90) = [0 -1 0; 1 0 0; 0 0 1];
  // the second rotation is about the rotated Z axis, so it multiplies on the
  // right: R = Ry(90) * Rz(90).
  Eigen::Matrix3d Ry;
  Ry << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  Eigen::Matrix3d Rz;
  Rz << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  CameraToProbe e;
  e.R_probe_cam = Ry * Rz;
  e.t_probe_cam.setZero();
  return e;
}

Eigen::Vector3d CameraToProbe::to_probe(const Eigen::Vector3d& p_cam) const noexcept {
  return R_probe_cam * p_cam + t_probe_cam;
}

Eigen::Matrix3d CameraToProbe::covariance_to_probe(const Eigen::Matrix3d& cov_cam) const noexcept {
  return R_probe_cam * cov_cam * R_probe_cam.transpose();
}

}  // namespace aarvis::pose
