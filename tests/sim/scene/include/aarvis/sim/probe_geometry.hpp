#pragma once
// The refuelling probe as the camera at its base sees it: a tube parallel
// to the optical axis, below and slightly right of the camera, ending in a
// wider nozzle (the probe tip). Fixed in the camera frame.
#include <Eigen/Core>

namespace aarvis::sim {

struct ProbeGeometry {
  double axis_x_m = 0.05;  // tube axis offset from the optical axis (camera frame)
  double axis_y_m = 0.16;  //   (y down: the probe is below the camera)
  double tube_radius_m = 0.045;
  double z_start_m = 0.20;  // tube visible from here (m in front of the camera)
  double nozzle_radius_m = 0.06;
  double nozzle_length_m = 0.10;
  double tip_z_m = 1.60;  // probe tip (contact point) distance ahead of the camera

  // The probe tip (contact point) in the camera frame.
  Eigen::Vector3d tip_cam() const noexcept { return Eigen::Vector3d(axis_x_m, axis_y_m, tip_z_m); }
};

}  // namespace aarvis::sim
