#pragma once
// Dryden turbulence, MIL-F-8785C forms (the paper's eq. 4; JSBSim FGWinds).
//
// Linear gust velocities along the body axes (u forward, v right, w down):
//   H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + (L_u/V) s)
//   H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) (L_v/V) s) / (1 + (L_v/V) s)^2
//   H_w(s) as H_v with L_w, sigma_w.
// Each filter is sampled exactly: its state-space form is discretised with
// the matrix exponential (zero-order hold is not used: the input is white
// noise), and the discrete driving noise has the covariance of the
// continuous noise integrated over one step (Van Loan), so the output
// variance and spectrum are right for any sample time. The rotational gust
// terms of eq. 5 are not modelled (see docs/simulator.md).
#include <cstdint>

#include <Eigen/Core>

#include "aarvis/sim/random.hpp"

namespace aarvis::sim {

struct DrydenParams {
  double airspeed_mps = 200.0;  // V (U_0)
  double length_u_m = 533.4;    // L_u = L_v = L_w = 1750 ft above 2000 ft
  double length_v_m = 533.4;
  double length_w_m = 533.4;
  double sigma_u_mps = 0.74;
  double sigma_v_mps = 0.74;
  double sigma_w_mps = 0.74;

  // MIL-F-8785C at 8000 m, 200 m/s (docs/simulator.md): light and moderate.
  static DrydenParams light() noexcept;
  static DrydenParams moderate() noexcept;
  static DrydenParams calm() noexcept;  // sigma = 0
};

// One Dryden axis: a first-order (u) or second-order (v, w) shaping filter.
class DrydenAxis {
 public:
  enum class Form : std::uint8_t { Longitudinal, Transverse };

  DrydenAxis(Form form, double sigma, double length_m, double airspeed_mps, double dt_s);

  // Advances one sample time with a unit normal variate per noise input.
  double step(Rng& rng) noexcept;
  // Draws the state from the stationary distribution (no start transient).
  void start_stationary(Rng& rng) noexcept;
  double value() const noexcept { return output_; }
  // Half-power (break) angular frequency of the spectrum, rad/s:
  // V/L (longitudinal), 2.058 V/L (transverse: (1+3x^2)/(1+x^2)^2 = 1/2).
  double break_frequency() const noexcept;
  // Stationary variance of the output (sigma^2 by construction).
  double stationary_variance() const noexcept;

 private:
  Form form_;
  double length_;
  double airspeed_;
  Eigen::Matrix2d phi_ = Eigen::Matrix2d::Zero();         // state transition over dt
  Eigen::Matrix2d noise_chol_ = Eigen::Matrix2d::Zero();  // chol of discrete noise cov
  Eigen::RowVector2d c_ = Eigen::RowVector2d::Zero();     // output row
  Eigen::Matrix2d p_inf_ = Eigen::Matrix2d::Zero();       // stationary state covariance
  Eigen::Matrix2d p_chol_ = Eigen::Matrix2d::Zero();      // its Cholesky factor
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
  double output_ = 0.0;
};

// The three linear gust components, started in their stationary
// distribution so there is no start-up transient.
class DrydenGust {
 public:
  DrydenGust(const DrydenParams& p, double dt_s, std::uint64_t seed);
  // Advances one sample and returns (u_g, v_g, w_g) in m/s.
  Eigen::Vector3d step() noexcept;
  Eigen::Vector3d value() const noexcept;
  const DrydenAxis& axis(int i) const noexcept { return axes_[i]; }

 private:
  Rng rng_;
  DrydenAxis axes_[3];
};

}  // namespace aarvis::sim
