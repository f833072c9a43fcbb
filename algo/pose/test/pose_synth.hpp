#pragma once
// Synthetic drogue views for the pose tests and bench_pose: a circle (rim or
// dark centre) or the plane square of eq. 13 at a known pose, projected
// through a CameraModel. Test-only code (heap is fine, none is used).
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "aarvis/pose/camera_model.hpp"
#include "aarvis/pose/pose.hpp"

namespace aarvis::pose::synth {

// Drogue pose: centre t (camera frame) and rotation R (drogue -> camera);
// R = I is fronto-parallel, drogue z pointing away from the camera.
struct DroguePose {
  Eigen::Vector3d t = Eigen::Vector3d(0, 0, 6);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d normal_towards_camera() const { return -R.col(2); }
};

// Drogue inclined by `incl_rad` about an in-plane axis at `axis_deg` from x.
inline DroguePose inclined(const Eigen::Vector3d& t, double incl_rad, double axis_deg = 90.0) {
  DroguePose p;
  p.t = t;
  const double a = axis_deg * M_PI / 180.0;
  p.R = Eigen::AngleAxisd(incl_rad, Eigen::Vector3d(std::cos(a), std::sin(a), 0.0))
            .toRotationMatrix();
  return p;
}

// n points of the circle of radius r, projected (distorted pixel-centre coords),
// optionally with Gaussian noise sigma per coordinate.
inline int circle_contour(const CameraModel& cam, const DroguePose& p, double r, int n,
                          Eigen::Vector2d* out, double sigma = 0.0, std::mt19937* rng = nullptr,
                          double phase = 0.1) {
  std::normal_distribution<double> g(0.0, 1.0);
  int k = 0;
  for (int i = 0; i < n; ++i) {
    const double phi = phase + 2.0 * M_PI * i / n;
    const Eigen::Vector3d X =
        p.t + p.R * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0.0);
    Eigen::Vector2d px = cam.project(X);
    if (sigma > 0.0 && rng != nullptr) px += sigma * Eigen::Vector2d(g(*rng), g(*rng));
    out[k++] = px;
  }
  return k;
}

// Corners of the plane square of side D (TL, TR, BR, BL of eq. 13's plane).
inline void square_corners(const CameraModel& cam, const DroguePose& p, double side,
                           Eigen::Vector2d (&c)[4]) {
  const double h = 0.5 * side;
  const Eigen::Vector2d w[4] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  for (int i = 0; i < 4; ++i)
    c[i] = cam.project(p.t + p.R * Eigen::Vector3d(w[i].x(), w[i].y(), 0.0));
}

// The tracker/detector ROI: the bounding box of the projected rim, in
// pixel-corner coordinates (pixel-centre + 0.5).
inline RoiBox rim_bounding_box(const CameraModel& cam, const DroguePose& p, double r) {
  RoiBox b{1e30, 1e30, -1e30, -1e30};
  for (int i = 0; i < 3600; ++i) {
    const double phi = 2.0 * M_PI * i / 3600.0;
    const Eigen::Vector2d px =
        cam.project(p.t + p.R * Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), 0.0));
    b.x0 = std::fmin(b.x0, px.x() + 0.5);
    b.y0 = std::fmin(b.y0, px.y() + 0.5);
    b.x1 = std::fmax(b.x1, px.x() + 0.5);
    b.y1 = std::fmax(b.y1, px.y() + 0.5);
  }
  return b;
}

inline double rel_err(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a - b).norm() / b.norm();
}

}  // namespace aarvis::pose::synth
