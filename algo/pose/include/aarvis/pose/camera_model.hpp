#pragma once
// Pinhole camera with the OpenCV distortion model (k1, k2, p1, p2, k3).
//
// Frames: camera x right, y down, z forward (optical axis); pixel (0, 0) is
// the centre of the top-left pixel (OpenCV convention).
//
// Distortion of an ideal normalised point (x, y), r^2 = x^2 + y^2:
//   radial = 1 + k1 r^2 + k2 r^4 + k3 r^6
//   xd = x radial + 2 p1 x y + p2 (r^2 + 2 x^2)
//   yd = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y
// Undistortion inverts this with a fixed number (kUndistortIterations) of
// Newton steps from the distorted point. Inside the region where the
// distortion map is monotonic (any calibrated field of view) the result is
// within 1e-9 px of the exact inverse; the tests check the round trip over
// the whole image below 1e-6 px.
#include <Eigen/Core>

namespace aarvis::pose {

struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  int width = 0, height = 0;
};  // OpenCV pinhole + (k1,k2,p1,p2,k3) model

// The default simulated camera (paper sec. 5: Sony XCD-V60, 8 mm lens,
// 7.4 um pixels -> f = 1080 px, 640x480, no distortion).
CameraIntrinsics default_sim_intrinsics() noexcept;

// True if fx, fy > 0, all fields finite, width, height > 0.
bool intrinsics_valid(const CameraIntrinsics& k) noexcept;

class CameraModel {
 public:
  static constexpr int kUndistortIterations = 10;

  CameraModel() noexcept = default;
  explicit CameraModel(const CameraIntrinsics& k) noexcept;

  const CameraIntrinsics& intrinsics() const noexcept;
  bool valid() const noexcept { return valid_; }

  // ideal normalised -> distorted normalised
  Eigen::Vector2d distort_normalized(const Eigen::Vector2d& xn) const noexcept;
  // d(distorted)/d(ideal) at xn (2x2 Jacobian of distort_normalized).
  Eigen::Matrix2d distortion_jacobian(const Eigen::Vector2d& xn) const noexcept;
  // camera frame (x right, y down, z fwd) -> pixel, with distortion. A point
  // with z <= 0 (behind the camera) has no image: the result is kNoPixel
  // (finite, far outside any image); use try_project to know.
  Eigen::Vector2d project(const Eigen::Vector3d& p_cam) const noexcept;
  bool try_project(const Eigen::Vector3d& p_cam, Eigen::Vector2d& px) const noexcept;
  // distorted pixel -> ideal normalised (fixed iteration count, see above)
  Eigen::Vector2d undistort_to_normalized(const Eigen::Vector2d& px) const noexcept;
  // distorted pixel -> ideal pinhole pixel
  Eigen::Vector2d undistort_pixel(const Eigen::Vector2d& px) const noexcept;
  // d(ideal normalised)/d(distorted pixel) at a distorted pixel.
  Eigen::Matrix2d undistort_jacobian(const Eigen::Vector2d& px) const noexcept;

  // K and K^-1 of the pinhole part.
  Eigen::Matrix3d K() const noexcept;
  Eigen::Matrix3d K_inverse() const noexcept;

  static constexpr double kNoPixel = -1.0e9;

 private:
  CameraIntrinsics k_{};
  bool valid_ = false;
  bool distorted_ = false;  // any distortion coefficient non-zero
};

}  // namespace aarvis::pose
