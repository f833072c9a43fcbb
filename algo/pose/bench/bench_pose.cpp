// bench_pose: inclination sweep of both pose estimators (range and lateral
// error, noise-free and with 0.5 px noise) and the time per call.
// Build host-release; figures go to docs/results/pose.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "../test/pose_synth.hpp"
#include "aarvis/pose/pose.hpp"

using namespace aarvis::pose;  // NOLINT(google-build-using-namespace)

namespace {
constexpr double kR = 0.305;
constexpr double kInnerR = 0.11;
constexpr int kTrials = 200;
constexpr int kTimed = 2000;
Eigen::Vector2d g_outer[kMaxEllipsePoints];
Eigen::Vector2d g_inner[kMaxEllipsePoints];
double g_us[kTimed];

struct Err {
  double range_rms = 0, lat_rms = 0, sigma_range = 0;
};

// Range error: |t| - |t_true|; lateral: component of t - t_true normal to the line of sight.
void accumulate(const Eigen::Vector3d& t, const Eigen::Vector3d& truth, double& r2, double& l2) {
  const Eigen::Vector3d u = truth.normalized();
  const Eigen::Vector3d d = t - truth;
  const double r = t.norm() - truth.norm();
  r2 += r * r;
  l2 += (d - d.dot(u) * u).squaredNorm();
}

int contour_points(double z) {
  return std::clamp(static_cast<int>(2 * M_PI * 1080 * kR / z), 16, 2048);
}

}  // namespace

int main() {
  const CameraModel cam(default_sim_intrinsics());
  PoseConfig cfg;
  Eigen::Vector2d* outer = g_outer;
  Eigen::Vector2d* inner = g_inner;
  std::printf(
      "| range | incl | noise | homography range RMS | homography lateral RMS | ellipse range RMS "
      "| ellipse lateral RMS | ellipse normal err |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const double z : {2.0, 6.0, 10.0}) {
    for (const int deg : {0, 10, 20, 30}) {
      for (const double noise : {0.0, 0.5}) {
        const synth::DroguePose p =
            synth::inclined(Eigen::Vector3d(0.15, -0.1, z), deg * M_PI / 180.0, 90.0);
        std::mt19937 rng(
            static_cast<unsigned>(1000 * z + deg));  // NOLINT(cert-msc32-c,cert-msc51-cpp)
        std::normal_distribution<double> g(0.0, noise > 0 ? noise : 1.0);
        const int trials = noise > 0 ? kTrials : 1;
        const RoiBox box = synth::rim_bounding_box(cam, p, kR);
        double hr = 0, hl = 0, er = 0, el = 0, en = 0;
        int ok_h = 0, ok_e = 0;
        const int n = contour_points(z);
        for (int k = 0; k < trials; ++k) {
          RoiBox b = box;
          if (noise > 0)
            b = RoiBox{box.x0 + g(rng), box.y0 + g(rng), box.x1 + g(rng), box.y1 + g(rng)};
          PoseEstimate e;
          cfg.pixel_sigma = 0.0;
          if (homography_pose(cam, cfg, b, e) == PoseStatus::Ok) {
            accumulate(e.t_cam, p.t, hr, hl);
            ++ok_h;
          }
          EllipseInput in;
          in.outer = {outer, synth::circle_contour(cam, p, kR, n, outer, noise, &rng)};
          in.outer_radius_m = kR;
          in.inner = {inner, synth::circle_contour(cam, p, kInnerR, n / 3, inner, noise, &rng)};
          in.inner_radius_m = kInnerR;
          if (ellipse_pose(cam, cfg, in, e) == PoseStatus::Ok) {
            accumulate(e.t_cam, p.t, er, el);
            en += std::pow(
                std::acos(std::clamp(e.normal_cam.dot(p.normal_towards_camera()), -1.0, 1.0)), 2);
            ++ok_e;
          }
        }
        std::printf("| %.0f m | %d° | %.1f px | %.1f mm | %.1f mm | %.1f mm | %.1f mm | %.2f° |\n",
                    z, deg, noise, 1e3 * std::sqrt(hr / ok_h), 1e3 * std::sqrt(hl / ok_h),
                    1e3 * std::sqrt(er / ok_e), 1e3 * std::sqrt(el / ok_e),
                    180.0 / M_PI * std::sqrt(en / ok_e));
      }
    }
  }

  // Predicted sigma (first order, 0.5 px) vs Monte-Carlo spread, probe frame.
  std::printf(
      "\n| estimator | range | incl | predicted sigma x/y/z (mm) | Monte-Carlo sigma x/y/z (mm) "
      "|\n|---|---|---|---|---|\n");
  for (const double z : {2.0, 6.0, 10.0}) {
    const int deg = 20;
    const synth::DroguePose p =
        synth::inclined(Eigen::Vector3d(0.15, -0.1, z), deg * M_PI / 180.0, 90.0);
    const Eigen::Vector3d truth_n = p.normal_towards_camera();
    for (int which = 0; which < 2; ++which) {
      std::mt19937 rng(5);  // NOLINT(cert-msc32-c,cert-msc51-cpp): reproducible figures
      std::normal_distribution<double> g(0.0, 0.5);
      const RoiBox box = synth::rim_bounding_box(cam, p, kR);
      const int n = contour_points(z);
      EllipseInput in;
      in.outer = {outer, synth::circle_contour(cam, p, kR, n, outer)};
      in.outer_radius_m = kR;
      in.previous_normal = &truth_n;
      cfg.pixel_sigma = 0.5;
      PoseEstimate pred;
      if (which == 0) {
        (void)homography_pose(cam, cfg, box, pred);
      } else {
        (void)ellipse_pose(cam, cfg, in, pred);
      }
      cfg.pixel_sigma = 0.0;
      Eigen::Vector3d s1 = Eigen::Vector3d::Zero(), s2 = Eigen::Vector3d::Zero();
      const int trials = 500;
      for (int k = 0; k < trials; ++k) {
        PoseEstimate e;
        if (which == 0) {
          (void)homography_pose(
              cam, cfg, RoiBox{box.x0 + g(rng), box.y0 + g(rng), box.x1 + g(rng), box.y1 + g(rng)},
              e);
        } else {
          in.outer.count = synth::circle_contour(cam, p, kR, n, outer, 0.5, &rng);
          (void)ellipse_pose(cam, cfg, in, e);
        }
        s1 += e.t_probe;
        s2 += e.t_probe.cwiseProduct(e.t_probe);
      }
      const Eigen::Vector3d mean = s1 / trials;
      const Eigen::Vector3d mc =
          ((s2 / trials - mean.cwiseProduct(mean)) * trials / (trials - 1.0)).cwiseSqrt();
      std::printf("| %s | %.0f m | %d° | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f |\n",
                  which == 0 ? "homography" : "ellipse", z, deg, 1e3 * pred.sigma_probe.x(),
                  1e3 * pred.sigma_probe.y(), 1e3 * pred.sigma_probe.z(), 1e3 * mc.x(),
                  1e3 * mc.y(), 1e3 * mc.z());
    }
  }

  // Time per call (median of 2000), covariance on (pixel_sigma = 0.5).
  cfg.pixel_sigma = 0.5;
  const synth::DroguePose p =
      synth::inclined(Eigen::Vector3d(0.15, -0.1, 6.0), 20 * M_PI / 180.0, 90.0);
  const RoiBox box = synth::rim_bounding_box(cam, p, kR);
  CameraIntrinsics kd = default_sim_intrinsics();
  kd.k1 = -0.2;
  kd.k2 = 0.08;
  const CameraModel camd(kd);
  std::printf("\n| call | median time per call |\n|---|---|\n");
  for (int which = 0; which < 4; ++which) {
    const CameraModel& c = which % 2 == 0 ? cam : camd;
    EllipseInput in;
    const int n = contour_points(6.0);
    in.outer = {outer, synth::circle_contour(c, p, kR, n, outer)};
    in.outer_radius_m = kR;
    in.inner = {inner, synth::circle_contour(c, p, kInnerR, n / 3, inner)};
    in.inner_radius_m = kInnerR;
    double* us = g_us;
    for (int k = 0; k < kTimed; ++k) {
      PoseEstimate e;
      const auto t0 = std::chrono::steady_clock::now();
      if (which < 2) {
        (void)homography_pose(c, cfg, box, e);
      } else {
        (void)ellipse_pose(c, cfg, in, e);
      }
      us[k] =
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    }
    std::nth_element(us, us + kTimed / 2, us + kTimed);
    static const char* names[] = {"homography_pose (RoiBox, +cov), no distortion",
                                  "homography_pose (RoiBox, +cov), distortion",
                                  "ellipse_pose (rim 201 + centre 67 points, +cov), no distortion",
                                  "ellipse_pose (rim 201 + centre 67 points, +cov), distortion"};
    std::printf("| %s | %.1f µs |\n", names[which], us[kTimed / 2]);
  }
  return 0;
}
