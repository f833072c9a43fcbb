// Scenario (host-release only): Monte-Carlo check of the first-order
// position covariance of both estimators (predicted sigma per probe axis
// within 20 % of the spread of 1000 / 400 noisy trials).
#include <cmath>
#include <random>
#include <string>

#include "aarvis/pose/pose.hpp"
#include "alloc_guard.hpp"
#include "pose_synth.hpp"

// clang-format off
#include <CppUTest/TestHarness.h>
// clang-format on

using namespace aarvis::pose;  // NOLINT(google-build-using-namespace)
using synth::DroguePose;

namespace {

constexpr double kD = 0.61;
constexpr double kR = 0.5 * kD;
constexpr double kDeg = M_PI / 180.0;

CameraModel sim_camera() { return CameraModel(default_sim_intrinsics()); }

CameraModel distorted_camera() {
  CameraIntrinsics k = default_sim_intrinsics();
  k.k1 = -0.22;
  k.k2 = 0.09;
  k.p1 = 0.0009;
  k.p2 = -0.0006;
  return CameraModel(k);
}

PoseConfig config(double sigma) {
  PoseConfig c;
  c.drogue_diameter_m = kD;
  c.pixel_sigma = sigma;
  return c;
}

Eigen::Vector2d g_outer[kMaxEllipsePoints];

EllipseInput contours(const CameraModel& cam, const DroguePose& p, int n_outer) {
  EllipseInput in;
  in.outer = {g_outer, synth::circle_contour(cam, p, kR, n_outer, g_outer)};
  in.outer_radius_m = kR;
  return in;
}

}  // namespace

TEST_GROUP(PoseCovariance){};

namespace {

struct Spread {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d m2 = Eigen::Vector3d::Zero();
  int n = 0;
  void add(const Eigen::Vector3d& x) {
    ++n;
    const Eigen::Vector3d d = x - mean;
    mean += d / n;
    m2 += d.cwiseProduct(x - mean);
  }
  Eigen::Vector3d sigma() const { return (m2 / (n - 1)).cwiseSqrt(); }
};

void check_within(const Eigen::Vector3d& predicted, const Eigen::Vector3d& mc, double tol) {
  for (int i = 0; i < 3; ++i) {
    const double r = predicted(i) / mc(i);
    if (!(r > 1.0 - tol && r < 1.0 + tol)) {
      FAIL(("sigma ratio out of range on axis " + std::to_string(i) + ": " + std::to_string(r))
               .c_str());
    }
  }
}

}  // namespace

TEST(PoseCovariance, HomographySigmaMatchesMonteCarloWithin20Percent) {
  const CameraModel cam = sim_camera();
  DroguePose p;
  p.t = Eigen::Vector3d(0.4, -0.3, 6.0);
  const RoiBox box = synth::rim_bounding_box(cam, p, kR);
  PoseEstimate e;
  CHECK(homography_pose(cam, config(0.5), box, e) == PoseStatus::Ok);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 0.5);
  Spread s;
  for (int k = 0; k < 1000; ++k) {
    const RoiBox b{box.x0 + g(rng), box.y0 + g(rng), box.x1 + g(rng), box.y1 + g(rng)};
    PoseEstimate ek;
    aarvis::test::AllocGuard guard;
    const PoseStatus st = homography_pose(cam, config(0.0), b, ek);
    LONGS_EQUAL(0, guard.allocations());
    CHECK(st == PoseStatus::Ok);
    s.add(ek.t_probe);
  }
  check_within(e.sigma_probe, s.sigma(), 0.2);
}

TEST(PoseCovariance, EllipseSigmaMatchesMonteCarloWithin20Percent) {
  const CameraModel cam = distorted_camera();
  const DroguePose p = synth::inclined(Eigen::Vector3d(0.3, 0.2, 6.0), 25 * kDeg, 70.0);
  const Eigen::Vector3d truth = p.normal_towards_camera();
  EllipseInput in = contours(cam, p, 200);
  in.previous_normal = &truth;
  PoseEstimate e;
  CHECK(ellipse_pose(cam, config(0.5), in, e) == PoseStatus::Ok);
  std::mt19937 rng(11);
  Spread s;
  for (int k = 0; k < 400; ++k) {
    in.outer.count = synth::circle_contour(cam, p, kR, 200, g_outer, 0.5, &rng);
    PoseEstimate ek;
    aarvis::test::AllocGuard guard;
    const PoseStatus st = ellipse_pose(cam, config(0.0), in, ek);
    LONGS_EQUAL(0, guard.allocations());
    CHECK(st == PoseStatus::Ok);
    s.add(ek.t_probe);
  }
  check_within(e.sigma_probe, s.sigma(), 0.2);
}
