#include "aarvis/executive/kalman.hpp"

#include <cmath>

namespace aarvis::executive {

DroguePositionFilter::DroguePositionFilter(const FilterConfig& config) noexcept : config_(config) {
  for (int a = 0; a < 3; ++a) {
    x_[a].setZero();
    p_[a].setZero();
    b_[a].setZero();
  }
}

DroguePositionFilter::Mat2 DroguePositionFilter::transition(double dt) const noexcept {
  Mat2 f;
  f << 1.0, dt, 0.0, 1.0;
  return f;
}

DroguePositionFilter::Mat2 DroguePositionFilter::process_noise(double dt) const noexcept {
  const double q = config_.accel_noise * config_.accel_noise;
  Mat2 m;
  m << q * dt * dt * dt / 3.0, q * dt * dt / 2.0, q * dt * dt / 2.0, q * dt;
  return m;
}

bool DroguePositionFilter::update(std::int64_t t_ns, const Eigen::Vector3d& z,
                                  const Eigen::Vector3d& sigma,
                                  const Eigen::Vector3d& bias) noexcept {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(z[a]) || !std::isfinite(sigma[a]) || !(sigma[a] > 0.0) ||
        !std::isfinite(bias[a]) || !(bias[a] >= 0.0)) {
      ++rejected_;
      return false;
    }
  }
  if (!initialized_) {
    const double sv = config_.initial_velocity_sigma;
    for (int a = 0; a < 3; ++a) {
      x_[a] << z[a], 0.0;
      p_[a] << sigma[a] * sigma[a], 0.0, 0.0, sv * sv;
      b_[a] << bias[a], 0.0;
    }
    t_ns_ = t_ns;
    initialized_ = true;
    return true;
  }
  if (t_ns <= t_ns_) {  // repeated or out-of-order exposure
    ++rejected_;
    return false;
  }
  const double dt = static_cast<double>(t_ns - t_ns_) * 1e-9;
  const Mat2 f = transition(dt);
  const Mat2 q = process_noise(dt);
  for (int a = 0; a < 3; ++a) {
    const Vec2 xp = f * x_[a];
    const Mat2 pp = f * p_[a] * f.transpose() + q;
    const double r = sigma[a] * sigma[a];
    const double s = pp(0, 0) + r;
    const Vec2 k = pp.col(0) / s;
    x_[a] = xp + k * (z[a] - xp[0]);
    const Vec2 bp = f * b_[a];  // the bias runs through the same prediction and gain
    b_[a] = bp + k * (bias[a] - bp[0]);
    // Joseph form: stays symmetric positive definite.
    Mat2 ikh = Mat2::Identity();
    ikh.col(0) -= k;
    p_[a] = ikh * pp * ikh.transpose() + (k * k.transpose()) * r;
  }
  t_ns_ = t_ns;
  return true;
}

bool DroguePositionFilter::innovation(std::int64_t t_ns, const Eigen::Vector3d& z,
                                      const Eigen::Vector3d& sigma,
                                      Eigen::Vector3d& normalised,
                                      std::int64_t cov_horizon_ns) const noexcept {
  if (!initialized_ || t_ns <= t_ns_) return false;
  const double dt = static_cast<double>(t_ns - t_ns_) * 1e-9;
  const std::int64_t grow_ns = t_ns - t_ns_ < cov_horizon_ns ? t_ns - t_ns_ : cov_horizon_ns;
  const double dt_cov = grow_ns > 0 ? static_cast<double>(grow_ns) * 1e-9 : 0.0;
  const Mat2 f = transition(dt);
  const Mat2 fc = transition(dt_cov);
  const Mat2 q = process_noise(dt_cov);
  Eigen::Vector3d out;
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(z[a]) || !std::isfinite(sigma[a])) return false;
    const Vec2 xp = f * x_[a];
    const Mat2 pp = fc * p_[a] * fc.transpose() + q;
    const double s = pp(0, 0) + sigma[a] * sigma[a];
    if (!(s > 0.0)) return false;
    out[a] = std::fabs(z[a] - xp[0]) / std::sqrt(s);
  }
  normalised = out;
  return true;
}

FilterEstimate DroguePositionFilter::evaluate(std::int64_t t_ns, bool measured_now) noexcept {
  FilterEstimate e;
  if (!initialized_) return e;
  e.age_ns = t_ns - t_ns_;
  if (e.age_ns > config_.coast_time_ns) {
    initialized_ = false;
    ++expired_;
    return e;
  }
  const double dt = e.age_ns > 0 ? static_cast<double>(e.age_ns) * 1e-9 : 0.0;
  const Mat2 f = transition(dt);
  const Mat2 q = process_noise(dt);
  for (int a = 0; a < 3; ++a) {
    const Vec2 xp = f * x_[a];
    const Mat2 pp = f * p_[a] * f.transpose() + q;
    e.position[a] = xp[0];
    e.velocity[a] = xp[1];
    e.sigma[a] = std::sqrt(pp(0, 0));
    e.velocity_sigma[a] = std::sqrt(pp(1, 1));
    e.bias[a] = std::fabs((f * b_[a])[0]);
  }
  e.valid = true;
  e.coasting = !measured_now;
  return e;
}

}  // namespace aarvis::executive
