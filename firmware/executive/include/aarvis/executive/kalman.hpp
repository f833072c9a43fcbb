#pragma once
// Drogue position filter: a constant-velocity Kalman filter, one independent
// [position, velocity] state per probe-frame axis (fixed-size Eigen, no heap).
//
//  - update(): a pose measurement at its exposure time, with the pose's
//    1-sigma per axis as measurement noise; NaN/inf values, a sigma <= 0 or a
//    time not after the previous one are rejected (and counted).
//  - evaluate(): the estimate predicted to any later instant (the CAN send
//    time), so the latency from exposure is compensated. Without a new
//    measurement the filter coasts; once the newest measurement is older than
//    coast_time_ns the estimate expires and the filter resets.
//
// Process model: white acceleration noise of spectral density q
// (accel_noise^2, m^2/s^3) per axis.
//
// Measurement bias: a measurement may carry, besides its noise sigma, a
// bias bound (the integrity bias: a scale or tilt error, docs/integrity.md).
// A bias is not noise: the same scale error on every frame does not average
// out, so it is not fused as variance. The estimate is a weighted sum of the
// measurements, sum_i w_i z_i (the weights sum to one; older ones can be
// negative through the velocity). With each measurement's bias between 0
// and its bound b_i, of one sign over the filter's memory (a scale error:
// the range long or short on every frame), the estimate's bias is at most
// max(sum of w_i b_i over w_i > 0, sum of |w_i| b_i over w_i < 0). The filter
// keeps each of the newest kBiasWindow measurements' response (its weight
// in position and velocity, updated with every gain) and bias bound, so
// evaluate() computes that maximum exactly for them; older measurements
// enter through their summed signed response (their weights, 64 frames
// back at 60 Hz, sum to under 2e-6 of the estimate at a 5 cm sigma and
// 0.2 % at 20 cm). A linear response to the bounds alone, run through
// the same gains, dipped below every recent bound when the bounds fell fast
// (a skewed run: published 47 cm off under a PL of 9-24 cm while each raw PL
// said 28-33 cm). The protection level adds this bias to k * sigma.
#include <cstdint>

#include <Eigen/Core>

namespace aarvis::executive {

struct FilterConfig {
  double accel_noise = 2.0;                  // m/s^2/sqrt(Hz), sqrt of the PSD q
  double initial_velocity_sigma = 2.0;       // m/s, velocity 1-sigma at start
  std::int64_t coast_time_ns = 500'000'000;  // how long to predict without measurements
};

struct FilterEstimate {
  bool valid = false;                                  // an estimate exists (tracking or coasting)
  bool coasting = false;                               // no measurement in this evaluation's cycle
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, probe frame
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();     // m, position 1-sigma
  Eigen::Vector3d velocity_sigma = Eigen::Vector3d::Zero();  // m/s, velocity 1-sigma
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();      // m, |position bias| from the measurements'
  std::int64_t age_ns = 0;  // evaluation time minus the newest measurement's exposure
};

class DroguePositionFilter {
 public:
  explicit DroguePositionFilter(const FilterConfig& config = FilterConfig{}) noexcept;

  // Fuses a measurement taken at exposure time t_ns, with noise 1-sigma
  // `sigma` and bias bound `bias` (>= 0, same axes). Returns false (state
  // unchanged) if rejected.
  bool update(std::int64_t t_ns, const Eigen::Vector3d& z, const Eigen::Vector3d& sigma,
              const Eigen::Vector3d& bias = Eigen::Vector3d::Zero()) noexcept;

  // Innovation of a measurement z (1-sigma `sigma`) at exposure t_ns against
  // the prediction, per axis in sigmas of the innovation: |z - x_pred| /
  // sqrt(P_pred + sigma^2). False (nothing written) when the filter is not
  // initialised, t_ns is not after the state's time, or a value is not
  // finite. The state is unchanged (the integrity gate asks before update()).
  // P_pred grows over at most cov_horizon_ns after the state's time (the
  // mean is predicted over the whole interval): a gate that refuses frames
  // does not widen itself until a persistent wrong position passes.
  bool innovation(std::int64_t t_ns, const Eigen::Vector3d& z, const Eigen::Vector3d& sigma,
                  Eigen::Vector3d& normalised,
                  std::int64_t cov_horizon_ns = INT64_MAX) const noexcept;

  // Estimate at t_ns (>= the last measurement time). `measured_now` says
  // whether this cycle fused a measurement (else the output is coasting).
  // Expires (and resets) the filter if the measurement is too old.
  FilterEstimate evaluate(std::int64_t t_ns, bool measured_now) noexcept;

  void reset() noexcept { initialized_ = false; }
  bool initialized() const noexcept { return initialized_; }
  std::uint32_t rejected() const noexcept { return rejected_; }
  std::uint32_t expired() const noexcept { return expired_; }
  const FilterConfig& config() const noexcept { return config_; }

 private:
  using Vec2 = Eigen::Matrix<double, 2, 1>;
  using Mat2 = Eigen::Matrix<double, 2, 2>;
  Mat2 transition(double dt) const noexcept;
  Mat2 process_noise(double dt) const noexcept;
  // The estimate's bias bound on axis a, predicted by f from the state's time.
  double bias_bound(int a, const Mat2& f) const noexcept;

  FilterConfig config_;
  bool initialized_ = false;
  std::int64_t t_ns_ = 0;  // time of the state (the newest measurement)
  Vec2 x_[3];
  Mat2 p_[3];
  // The newest measurements' responses (position, velocity weight of
  // measurement j in the state) and bias bounds, per axis; a ring of
  // kBiasWindow, bias_count_ filled, bias_head_ the next slot. tail_[a]: the
  // summed signed response of the measurements that left the window.
  static constexpr int kBiasWindow = 64;
  Vec2 response_[3][kBiasWindow];
  double bound_[3][kBiasWindow] = {};
  int bias_count_ = 0;
  int bias_head_ = 0;
  Vec2 tail_[3];
  std::uint32_t rejected_ = 0;
  std::uint32_t expired_ = 0;
};

}  // namespace aarvis::executive
