#include "aarvis/executive/kalman.hpp"

#include <cmath>

namespace aarvis::executive {

DroguePositionFilter::DroguePositionFilter(const FilterConfig& config) noexcept : config_(config) {
  for (int a = 0; a < 3; ++a) {
    x_[a].setZero();
    p_[a].setZero();
    tail_[a].setZero();
    for (int j = 0; j < kBiasWindow; ++j) response_[a][j].setZero();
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
      tail_[a].setZero();
      response_[a][0] << 1.0, 0.0;  // the state is this measurement
      bound_[a][0] = bias[a];
    }
    bias_count_ = 1;
    bias_head_ = 1;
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
  // The slot the new measurement takes; a full window hands its oldest
  // response to the tail first.
  const int slot = bias_head_;
  const bool full = bias_count_ == kBiasWindow;
  for (int a = 0; a < 3; ++a) {
    const Vec2 xp = f * x_[a];
    const Mat2 pp = f * p_[a] * f.transpose() + q;
    const double r = sigma[a] * sigma[a];
    const double s = pp(0, 0) + r;
    const Vec2 k = pp.col(0) / s;
    x_[a] = xp + k * (z[a] - xp[0]);
    // Joseph form: stays symmetric positive definite.
    Mat2 ikh = Mat2::Identity();
    ikh.col(0) -= k;
    // Every earlier measurement's weight goes through the prediction and
    // this gain: the state is (I - k H) F x + k z.
    const Mat2 m = ikh * f;
    if (full) tail_[a] += response_[a][slot] * bound_[a][slot];
    tail_[a] = m * tail_[a];
    for (int j = 0; j < bias_count_; ++j) {
      if (j != slot || !full) response_[a][j] = m * response_[a][j];
    }
    response_[a][slot] = k;
    bound_[a][slot] = bias[a];
    p_[a] = ikh * pp * ikh.transpose() + (k * k.transpose()) * r;
  }
  if (!full) ++bias_count_;
  bias_head_ = (slot + 1) % kBiasWindow;
  t_ns_ = t_ns;
  return true;
}

double DroguePositionFilter::bias_bound(int a, const Mat2& f) const noexcept {
  double long_side = 0.0;   // the measurements with a positive weight, all biased one way
  double short_side = 0.0;  // those with a negative weight
  for (int j = 0; j < bias_count_; ++j) {
    const double w = (f * response_[a][j])[0];
    if (w > 0.0) {
      long_side += w * bound_[a][j];
    } else {
      short_side -= w * bound_[a][j];
    }
  }
  const double window = long_side > short_side ? long_side : short_side;
  return window + std::fabs((f * tail_[a])[0]);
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
    e.bias[a] = bias_bound(a, f);
  }
  e.valid = true;
  e.coasting = !measured_now;
  return e;
}

}  // namespace aarvis::executive
