#include "aarvis/integrity/protection.hpp"

#include <cmath>

namespace aarvis::integrity {

bool valid_config(const IntegrityConfig& c) noexcept {
  bool ok = c.alert_limit_m > 0.0 && std::isfinite(c.alert_limit_m) && c.k >= 1.0 && c.k <= 10.0 &&
            c.gate_sigma >= 1.0 &&
            c.gate_sigma <= 100.0 && c.confirm_measurements >= 1 &&
            c.confirm_measurements <= 60 && c.max_rejections >= 1 && c.max_rejections <= 600 &&
            c.max_accel_mps2 >= 0.0 && c.max_accel_mps2 <= 1000.0;
  for (const double f : c.floor_m) ok = ok && f >= 0.0 && f <= 10.0;
  return ok;
}

Eigen::Vector3d effective_sigma(const Eigen::Vector3d& sigma, const IntegrityConfig& c) noexcept {
  Eigen::Vector3d s;
  for (int i = 0; i < 3; ++i) s[i] = std::sqrt(sigma[i] * sigma[i] + c.floor_m[i] * c.floor_m[i]);
  return s;
}

Eigen::Vector3d protection_level(const Eigen::Vector3d& sigma, const Eigen::Vector3d& bias,
                                 const IntegrityConfig& c) noexcept {
  return c.k * effective_sigma(sigma, c) + bias.cwiseAbs();
}

bool within_alert_limit(const Eigen::Vector3d& pl, const IntegrityConfig& c) noexcept {
  for (int i = 0; i < 3; ++i) {
    if (!(pl[i] <= c.alert_limit_m)) return false;  // NaN fails too
  }
  return true;
}

Eigen::Vector3d scale_bias(double scale_error, const Eigen::Vector3d& t_cam,
                           const Eigen::Matrix3d& r_probe_cam) noexcept {
  // The pose scales with the ROI side: every camera-frame coordinate is off
  // by the same share (to first order).
  const Eigen::Vector3d cam = std::fabs(scale_error) * t_cam.cwiseAbs();
  return r_probe_cam.cwiseAbs() * cam;
}

}  // namespace aarvis::integrity
