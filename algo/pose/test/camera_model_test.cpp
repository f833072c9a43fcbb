// Camera model and camera-to-probe extrinsic.
// Eigen headers come before CppUTest's, whose new-macros break placement new.
#include <cmath>

#include <Eigen/LU>
#include "aarvis/pose/camera_model.hpp"
#include "aarvis/pose/extrinsic.hpp"

#include "alloc_guard.hpp"

// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

using aarvis::pose::CameraIntrinsics;
using aarvis::pose::CameraModel;
using aarvis::pose::CameraToProbe;

namespace {

CameraIntrinsics distorted_camera() {
  CameraIntrinsics k = aarvis::pose::default_sim_intrinsics();
  k.fx = 1080.0;
  k.fy = 1075.0;
  k.cx = 322.5;
  k.cy = 238.0;
  k.k1 = -0.25;
  k.k2 = 0.12;
  k.p1 = 0.0012;
  k.p2 = -0.0008;
  k.k3 = -0.02;
  return k;
}

CameraIntrinsics wide_camera() {
  CameraIntrinsics k;
  k.fx = 420.0;
  k.fy = 420.0;
  k.cx = 320.0;
  k.cy = 240.0;
  k.k1 = -0.28;
  k.k2 = 0.08;
  k.p1 = 0.0005;
  k.p2 = 0.0003;
  k.k3 = -0.01;
  k.width = 640;
  k.height = 480;
  return k;
}

// Max round-trip error (px) of undistort -> distort over a grid covering the image.
double round_trip_error(const CameraModel& cam) {
  const CameraIntrinsics& k = cam.intrinsics();
  double worst = 0.0;
  for (int gy = 0; gy <= 24; ++gy) {
    for (int gx = 0; gx <= 32; ++gx) {
      const Eigen::Vector2d px(-0.5 + (k.width) * gx / 32.0, -0.5 + (k.height) * gy / 24.0);
      const Eigen::Vector2d xn = cam.undistort_to_normalized(px);
      const Eigen::Vector2d xd = cam.distort_normalized(xn);
      const Eigen::Vector2d back(k.fx * xd.x() + k.cx, k.fy * xd.y() + k.cy);
      worst = std::fmax(worst, (back - px).norm());
    }
  }
  return worst;
}

}  // namespace

TEST_GROUP(CameraModel){};

TEST(CameraModel, DefaultSimCameraIsThePapers) {
  const CameraIntrinsics k = aarvis::pose::default_sim_intrinsics();
  DOUBLES_EQUAL(1080.0, k.fx, 0.0);
  DOUBLES_EQUAL(320.0, k.cx, 0.0);
  LONGS_EQUAL(640, k.width);
  CHECK(CameraModel(k).valid());
  CHECK_FALSE(CameraModel().valid());
  CameraIntrinsics bad = k;
  bad.fx = 0.0;
  CHECK_FALSE(CameraModel(bad).valid());
  bad = k;
  bad.k1 = std::nan("");
  CHECK_FALSE(CameraModel(bad).valid());
}

TEST(CameraModel, ProjectsPinholeWithoutDistortion) {
  const CameraModel cam(aarvis::pose::default_sim_intrinsics());
  const Eigen::Vector2d px = cam.project(Eigen::Vector3d(0.5, -0.25, 5.0));
  DOUBLES_EQUAL(320.0 + 1080.0 * 0.1, px.x(), 1e-12);
  DOUBLES_EQUAL(240.0 - 1080.0 * 0.05, px.y(), 1e-12);
}

TEST(CameraModel, BehindCameraHasNoPixel) {
  const CameraModel cam(aarvis::pose::default_sim_intrinsics());
  Eigen::Vector2d px;
  CHECK_FALSE(cam.try_project(Eigen::Vector3d(0.1, 0.1, -2.0), px));
  CHECK_FALSE(cam.try_project(Eigen::Vector3d(0.1, 0.1, 0.0), px));
  CHECK(px.allFinite());
  CHECK(cam.try_project(Eigen::Vector3d(0.1, 0.1, 2.0), px));
}

TEST(CameraModel, DistortionMatchesTheOpenCvFormula) {
  const CameraModel cam(distorted_camera());
  const CameraIntrinsics& k = cam.intrinsics();
  const double x = 0.21;
  const double y = -0.13;
  const double r2 = x * x + y * y;
  const double rad = 1 + k.k1 * r2 + k.k2 * r2 * r2 + k.k3 * r2 * r2 * r2;
  const Eigen::Vector2d d = cam.distort_normalized(Eigen::Vector2d(x, y));
  DOUBLES_EQUAL(x * rad + 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x), d.x(), 1e-15);
  DOUBLES_EQUAL(y * rad + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y, d.y(), 1e-15);
}

TEST(CameraModel, DistortionJacobianMatchesFiniteDifferences) {
  const CameraModel cam(wide_camera());
  const Eigen::Vector2d x0(0.4, -0.3);
  const Eigen::Matrix2d J = cam.distortion_jacobian(x0);
  const double h = 1e-6;
  for (int c = 0; c < 2; ++c) {
    Eigen::Vector2d dx = Eigen::Vector2d::Zero();
    dx(c) = h;
    const Eigen::Vector2d fd =
        (cam.distort_normalized(x0 + dx) - cam.distort_normalized(x0 - dx)) / (2 * h);
    DOUBLES_EQUAL(fd.x(), J(0, c), 1e-8);
    DOUBLES_EQUAL(fd.y(), J(1, c), 1e-8);
  }
}

TEST(CameraModel, UndistortRoundTripBelowAMicroPixelOverTheImage) {
  DOUBLES_EQUAL(0.0, round_trip_error(CameraModel(distorted_camera())), 1e-6);
  DOUBLES_EQUAL(0.0, round_trip_error(CameraModel(wide_camera())), 1e-6);
}

TEST(CameraModel, UndistortPixelInvertsProjection) {
  const CameraModel cam(wide_camera());
  const Eigen::Vector3d p(-0.7, 0.45, 1.3);
  const Eigen::Vector2d ideal = cam.undistort_pixel(cam.project(p));
  DOUBLES_EQUAL(420.0 * p.x() / p.z() + 320.0, ideal.x(), 1e-7);
  DOUBLES_EQUAL(420.0 * p.y() / p.z() + 240.0, ideal.y(), 1e-7);
}

TEST(CameraModel, UndistortAllocatesNothing) {
  const CameraModel cam(distorted_camera());
  aarvis::test::AllocGuard guard;
  Eigen::Vector2d acc = Eigen::Vector2d::Zero();
  for (int i = 0; i < 50; ++i) acc += cam.undistort_pixel(Eigen::Vector2d(10.0 * i, 5.0 * i));
  LONGS_EQUAL(0, guard.allocations());
  CHECK(acc.allFinite());
}

TEST_GROUP(Extrinsic){};

TEST(Extrinsic, PaperDefaultMapsCameraAxesToBodyAxes) {
  // Hand-computed: Ry(90) * Rz(90) = [0 0 1; 1 0 0; 0 1 0].
  const CameraToProbe e = CameraToProbe::paper_default();
  Eigen::Matrix3d expected;
  expected << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  CHECK((e.R_probe_cam - expected).norm() < 1e-15);
  // Camera forward (z) -> probe X; camera right (x) -> probe Y; down (y) -> probe Z.
  CHECK((e.to_probe(Eigen::Vector3d(0, 0, 6)) - Eigen::Vector3d(6, 0, 0)).norm() < 1e-15);
  CHECK((e.to_probe(Eigen::Vector3d(0.3, 0, 0)) - Eigen::Vector3d(0, 0.3, 0)).norm() < 1e-15);
  CHECK((e.to_probe(Eigen::Vector3d(0, -0.2, 0)) - Eigen::Vector3d(0, 0, -0.2)).norm() < 1e-15);
  DOUBLES_EQUAL(1.0, e.R_probe_cam.determinant(), 1e-15);
}

TEST(Extrinsic, OffsetAndCovarianceRotation) {
  CameraToProbe e = CameraToProbe::paper_default();
  e.t_probe_cam = Eigen::Vector3d(0.5, -0.1, 0.2);
  // p_cam = (1, 2, 3): R p = (3, 1, 2), plus t = (3.5, 0.9, 2.2).
  const Eigen::Vector3d p = e.to_probe(Eigen::Vector3d(1, 2, 3));
  CHECK((p - Eigen::Vector3d(3.5, 0.9, 2.2)).norm() < 1e-15);
  // Variances follow the axes: cam (1, 4, 9) -> probe (9, 1, 4).
  const Eigen::Matrix3d c = e.covariance_to_probe(Eigen::Vector3d(1, 4, 9).asDiagonal());
  CHECK((c.diagonal() - Eigen::Vector3d(9, 1, 4)).norm() < 1e-15);
}
