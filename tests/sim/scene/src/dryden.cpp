#include "aarvis/sim/dryden.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

namespace aarvis::sim {

DrydenParams DrydenParams::light() noexcept { return DrydenParams{}; }

DrydenParams DrydenParams::moderate() noexcept {
  DrydenParams p;
  p.sigma_u_mps = p.sigma_v_mps = p.sigma_w_mps = 1.95;
  return p;
}

DrydenParams DrydenParams::calm() noexcept {
  DrydenParams p;
  p.sigma_u_mps = p.sigma_v_mps = p.sigma_w_mps = 0.0;
  return p;
}

DrydenAxis::DrydenAxis(Form form, double sigma, double length_m, double airspeed_mps, double dt_s)
    : form_(form), length_(length_m), airspeed_(airspeed_mps) {
  if (!(length_m > 0.0) || !(airspeed_mps > 0.0) || !(dt_s > 0.0) || !(sigma >= 0.0)) {
    throw std::invalid_argument("DrydenAxis: L, V, dt must be > 0 and sigma >= 0");
  }
  const double tau = length_m / airspeed_mps;  // T = L / V
  // Continuous state space x' = A x + B n, y = C x, n white of unit
  // intensity. Controllable canonical form of the (un-normalised) filter;
  // the gain is then set so that the stationary output variance is sigma^2,
  // which is the Dryden normalisation (integral of the PSD = sigma^2).
  Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  if (form == Form::Longitudinal) {
    // 1 / (1 + T s): a single state (second state unused, kept at 0).
    // The second state is an undriven, decaying dummy (keeps Phi regular).
    a(0, 0) = -1.0 / tau;
    a(1, 1) = -1.0 / tau;
    b(0) = 1.0 / tau;
    c_ << 1.0, 0.0;
  } else {
    // (1 + sqrt3 T s) / (1 + T s)^2 = (sqrt3/T s + 1/T^2) / (s^2 + 2/T s + 1/T^2)
    a << 0.0, 1.0, -1.0 / (tau * tau), -2.0 / tau;
    b << 0.0, 1.0;
    c_ << 1.0 / (tau * tau), std::sqrt(3.0) / tau;
  }
  // Van Loan: exp([[-A, B B^T], [0, A^T]] dt) = [[., Phi^-1 Qd], [0, Phi^T]].
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<2, 2>() = -a;
  m.topRightCorner<2, 2>() = b * b.transpose();
  m.bottomRightCorner<2, 2>() = a.transpose();
  const Eigen::Matrix4d e = (m * dt_s).exp();
  phi_ = e.bottomRightCorner<2, 2>().transpose();
  Eigen::Matrix2d qd = phi_ * e.topRightCorner<2, 2>();
  qd = 0.5 * (qd + qd.transpose());
  // Stationary covariance: P = Phi P Phi^T + Qd (fixed point, solved exactly
  // through the Kronecker form).
  Eigen::Matrix4d kron;
  for (Eigen::Index i = 0; i < 2; ++i) {
    for (Eigen::Index j = 0; j < 2; ++j) kron.block<2, 2>(2 * i, 2 * j) = phi_(i, j) * phi_;
  }
  const Eigen::Vector4d q_vec(qd(0, 0), qd(1, 0), qd(0, 1), qd(1, 1));
  const Eigen::Vector4d p_vec = (Eigen::Matrix4d::Identity() - kron).fullPivLu().solve(q_vec);
  Eigen::Matrix2d p;
  p << p_vec(0), p_vec(2), p_vec(1), p_vec(3);
  const double var_unit = (c_ * p * c_.transpose())(0, 0);
  const double gain = sigma > 0.0 ? sigma / std::sqrt(var_unit) : 0.0;
  c_ *= gain;
  p_inf_ = p;
  if (form == Form::Longitudinal) {
    noise_chol_(0, 0) = std::sqrt(qd(0, 0));
    p_chol_(0, 0) = std::sqrt(p(0, 0));
  } else {
    noise_chol_ = qd.llt().matrixL();
    p_chol_ = p.llt().matrixL();
  }
  output_ = 0.0;
}

void DrydenAxis::start_stationary(Rng& rng) noexcept {
  const Eigen::Vector2d n(rng.normal(), rng.normal());
  x_ = p_chol_ * n;
  output_ = (c_ * x_)(0, 0);
}

double DrydenAxis::step(Rng& rng) noexcept {
  const Eigen::Vector2d n(rng.normal(), rng.normal());
  x_ = phi_ * x_ + noise_chol_ * n;
  output_ = (c_ * x_)(0, 0);
  return output_;
}

double DrydenAxis::break_frequency() const noexcept {
  const double w0 = airspeed_ / length_;
  return form_ == Form::Longitudinal ? w0 : std::sqrt(2.0 + std::sqrt(5.0)) * w0;
}

double DrydenAxis::stationary_variance() const noexcept {
  return (c_ * p_inf_ * c_.transpose())(0, 0);
}

DrydenGust::DrydenGust(const DrydenParams& p, double dt_s, std::uint64_t seed)
    : rng_(seed),
      axes_{DrydenAxis(DrydenAxis::Form::Longitudinal, p.sigma_u_mps, p.length_u_m, p.airspeed_mps,
                       dt_s),
            DrydenAxis(DrydenAxis::Form::Transverse, p.sigma_v_mps, p.length_v_m, p.airspeed_mps,
                       dt_s),
            DrydenAxis(DrydenAxis::Form::Transverse, p.sigma_w_mps, p.length_w_m, p.airspeed_mps,
                       dt_s)} {
  for (DrydenAxis& a : axes_) a.start_stationary(rng_);
}

Eigen::Vector3d DrydenGust::step() noexcept {
  Eigen::Vector3d g;
  for (int i = 0; i < 3; ++i) g(i) = axes_[i].step(rng_);
  return g;
}

Eigen::Vector3d DrydenGust::value() const noexcept {
  return Eigen::Vector3d(axes_[0].value(), axes_[1].value(), axes_[2].value());
}

}  // namespace aarvis::sim
