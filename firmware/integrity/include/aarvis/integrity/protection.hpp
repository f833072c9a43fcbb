#pragma once
// Protection levels: a per-axis bound on the position error that holds
// except with the stated integrity risk, and the alert limit that decides
// "valid" (docs/integrity.md derives it and lists what it assumes).
//
//   sigma_eff_i = sqrt(sigma_i^2 + floor_i^2)      error-model overbound (H0)
//   PL_i        = k * sigma_eff_i + bias_i          bias: measured by a monitor
//   valid       = no fault, and max_i PL_i <= alert_limit
//
// sigma_i is the pose's first-order 1-sigma (pixel noise only); the floor
// covers what that model leaves out (the edge model, calibration, the
// tracker's convergence), and k is the two-sided Gaussian quantile of the
// integrity risk per sample. bias_i is the scale disagreement between the
// tracked ROI and the rim measured in the image, carried into position, or
// the unmonitored share when the rim could not be measured.
// Plain functions of fixed-size values: no heap, no exceptions.
#include <Eigen/Core>

namespace aarvis::integrity {

struct IntegrityConfig {
  double alert_limit_m = 0.25;  // largest tolerable error on any axis
  double k = 5.33;              // two-sided N(0,1) quantile of 1e-7 per sample
  double floor_m[3] = {0.015, 0.003, 0.003};  // x, y, z probe frame, in quadrature
  // Innovation gate: a measurement further than gate_sigma innovation
  // sigmas from the filter's prediction on any axis is not fused.
  double gate_sigma = 5.0;
  // A new track publishes after this many consecutive measurements that
  // agree (the first one initialises the filter, the others pass the gate).
  int confirm_measurements = 3;
  // This many consecutive gate rejections end the track (back to detection).
  int max_rejections = 6;
  // Reacquisition: a new track (after an earlier one was published valid)
  // must lie where the drogue can have gone since the last valid estimate:
  // within k sigma of its prediction, plus its bias, the measurement's PL
  // and max_accel_mps2 * dt^2 / 2 on every axis. The largest relative
  // acceleration the drogue is taken to have (the simulator's moderate
  // turbulence peaks at 39 m/s^2 on one axis); 0 switches the check off.
  double max_accel_mps2 = 40.0;
};

// Checks the ranges (init): false names nothing; the config loader names the key.
bool valid_config(const IntegrityConfig& c) noexcept;

Eigen::Vector3d effective_sigma(const Eigen::Vector3d& sigma, const IntegrityConfig& c) noexcept;

Eigen::Vector3d protection_level(const Eigen::Vector3d& sigma, const Eigen::Vector3d& bias,
                                 const IntegrityConfig& c) noexcept;

// True if every axis' PL is finite and at most the alert limit.
bool within_alert_limit(const Eigen::Vector3d& pl, const IntegrityConfig& c) noexcept;

// Position bias per probe axis of a relative scale error `scale_error`
// (|ROI side / true side - 1|) on a drogue at camera-frame position t_cam,
// rotated into the probe frame by r_probe_cam (absolute values: a bound).
Eigen::Vector3d scale_bias(double scale_error, const Eigen::Vector3d& t_cam,
                           const Eigen::Matrix3d& r_probe_cam) noexcept;

}  // namespace aarvis::integrity
