#include "aarvis/pose/camera_model.hpp"

#include <cmath>

#include <Eigen/LU>

namespace aarvis::pose {

CameraIntrinsics default_sim_intrinsics() noexcept {
  CameraIntrinsics k;
  k.fx = 1080.0;
  k.fy = 1080.0;
  k.cx = 320.0;
  k.cy = 240.0;
  k.width = 640;
  k.height = 480;
  return k;
}

bool intrinsics_valid(const CameraIntrinsics& k) noexcept {
  const double v[] = {k.fx, k.fy, k.cx, k.cy, k.k1, k.k2, k.p1, k.p2, k.k3};
  for (const double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return k.fx > 0.0 && k.fy > 0.0 && k.width > 0 && k.height > 0;
}

CameraModel::CameraModel(const CameraIntrinsics& k) noexcept
    : k_(k),
      valid_(intrinsics_valid(k)),
      distorted_(k.k1 != 0.0 || k.k2 != 0.0 || k.p1 != 0.0 || k.p2 != 0.0 || k.k3 != 0.0) {}

const CameraIntrinsics& CameraModel::intrinsics() const noexcept { return k_; }

Eigen::Vector2d CameraModel::distort_normalized(const Eigen::Vector2d& xn) const noexcept {
  const double x = xn.x();
  const double y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k_.k1 + r2 * (k_.k2 + r2 * k_.k3));
  return {x * radial + 2.0 * k_.p1 * x * y + k_.p2 * (r2 + 2.0 * x * x),
          y * radial + k_.p1 * (r2 + 2.0 * y * y) + 2.0 * k_.p2 * x * y};
}

Eigen::Matrix2d CameraModel::distortion_jacobian(const Eigen::Vector2d& xn) const noexcept {
  const double x = xn.x();
  const double y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k_.k1 + r2 * (k_.k2 + r2 * k_.k3));
  // d radial / d r2
  const double dradial = k_.k1 + r2 * (2.0 * k_.k2 + 3.0 * r2 * k_.k3);
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * k_.p1 * y + 6.0 * k_.p2 * x;
  J(0, 1) = 2.0 * x * y * dradial + 2.0 * k_.p1 * x + 2.0 * k_.p2 * y;
  J(1, 0) = 2.0 * x * y * dradial + 2.0 * k_.p1 * x + 2.0 * k_.p2 * y;
  J(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * k_.p1 * y + 2.0 * k_.p2 * x;
  return J;
}

bool CameraModel::try_project(const Eigen::Vector3d& p_cam, Eigen::Vector2d& px) const noexcept {
  if (!(p_cam.z() > 1e-12) || !p_cam.allFinite()) {
    px = Eigen::Vector2d::Constant(kNoPixel);
    return false;
  }
  const Eigen::Vector2d xd = distort_normalized(p_cam.head<2>() / p_cam.z());
  px = Eigen::Vector2d(k_.fx * xd.x() + k_.cx, k_.fy * xd.y() + k_.cy);
  if (!px.allFinite()) {
    px = Eigen::Vector2d::Constant(kNoPixel);
    return false;
  }
  return true;
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& p_cam) const noexcept {
  Eigen::Vector2d px;
  (void)try_project(p_cam, px);
  return px;
}

Eigen::Vector2d CameraModel::undistort_to_normalized(const Eigen::Vector2d& px) const noexcept {
  if (!valid_) return Eigen::Vector2d::Zero();
  Eigen::Vector2d xd((px.x() - k_.cx) / k_.fx, (px.y() - k_.cy) / k_.fy);
  if (!xd.allFinite()) return Eigen::Vector2d::Zero();
  if (!distorted_) return xd;
  // Newton on distort(x) = xd from x = xd; a fixed number of steps, a step
  // is skipped where the Jacobian is singular (outside the monotonic region).
  Eigen::Vector2d x = xd;
  for (int it = 0; it < kUndistortIterations; ++it) {
    const Eigen::Vector2d r = distort_normalized(x) - xd;
    const Eigen::Matrix2d J = distortion_jacobian(x);
    const double det = J.determinant();
    if (!(std::fabs(det) > 1e-12)) break;
    const Eigen::Vector2d step((J(1, 1) * r.x() - J(0, 1) * r.y()) / det,
                               (-J(1, 0) * r.x() + J(0, 0) * r.y()) / det);
    const Eigen::Vector2d next = x - step;
    if (!next.allFinite()) break;
    x = next;
  }
  return x;
}

Eigen::Vector2d CameraModel::undistort_pixel(const Eigen::Vector2d& px) const noexcept {
  const Eigen::Vector2d x = undistort_to_normalized(px);
  return {k_.fx * x.x() + k_.cx, k_.fy * x.y() + k_.cy};
}

Eigen::Matrix2d CameraModel::undistort_jacobian(const Eigen::Vector2d& px) const noexcept {
  // d xn / d px = (d distort / d xn)^-1 * diag(1/fx, 1/fy)
  Eigen::Matrix2d Ji = Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d J =
      distorted_ ? distortion_jacobian(undistort_to_normalized(px)) : Eigen::Matrix2d::Identity();
  const double det = J.determinant();
  if (distorted_ && std::fabs(det) > 1e-12) {
    Ji << J(1, 1) / det, -J(0, 1) / det, -J(1, 0) / det, J(0, 0) / det;
  }
  if (!valid_) return Eigen::Matrix2d::Zero();
  Ji.col(0) /= k_.fx;
  Ji.col(1) /= k_.fy;
  return Ji;
}

Eigen::Matrix3d CameraModel::K() const noexcept {
  Eigen::Matrix3d K;
  K << k_.fx, 0.0, k_.cx, 0.0, k_.fy, k_.cy, 0.0, 0.0, 1.0;
  return K;
}

Eigen::Matrix3d CameraModel::K_inverse() const noexcept {
  if (!valid_) return Eigen::Matrix3d::Zero();
  Eigen::Matrix3d Ki;
  Ki << 1.0 / k_.fx, 0.0, -k_.cx / k_.fx, 0.0, 1.0 / k_.fy, -k_.cy / k_.fy, 0.0, 0.0, 1.0;
  return Ki;
}

}  // namespace aarvis::pose
