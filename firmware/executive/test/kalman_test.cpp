#include "aarvis/executive/kalman.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <limits>
#include <random>

#include "alloc_guard.hpp"

using aarvis::executive::DroguePositionFilter;
using aarvis::executive::FilterConfig;
using aarvis::executive::FilterEstimate;

namespace {
constexpr std::int64_t kPeriod = 16'666'667;
const Eigen::Vector3d kP0(0.5, -0.3, 6.0);
const Eigen::Vector3d kVel(0.2, 0.1, -1.0);  // m/s
Eigen::Vector3d truth(std::int64_t t_ns) { return kP0 + kVel * (static_cast<double>(t_ns) * 1e-9); }
}  // namespace

TEST_GROUP(Kalman){};

TEST(Kalman, ConvergesOnAConstantVelocityTrack) {
  DroguePositionFilter f(FilterConfig{0.1, 2.0, 500'000'000});
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::Vector3d sigma(0.02, 0.02, 0.10);
  double sq_raw = 0.0;
  double sq_filt = 0.0;
  int n = 0;
  for (int k = 0; k < 600; ++k) {
    const std::int64_t t = k * kPeriod;
    Eigen::Vector3d z = truth(t);
    for (int a = 0; a < 3; ++a) z[a] += sigma[a] * noise(rng);
    CHECK_TRUE(f.update(t, z, sigma));
    const FilterEstimate e = f.evaluate(t, true);
    CHECK_TRUE(e.valid);
    CHECK_FALSE(e.coasting);
    if (k >= 300) {
      sq_raw += (z - truth(t)).squaredNorm();
      sq_filt += (e.position - truth(t)).squaredNorm();
      ++n;
    }
  }
  // Smoothing: the filtered error is well below the measurement noise.
  CHECK_TRUE(std::sqrt(sq_filt / n) < 0.5 * std::sqrt(sq_raw / n));
  const FilterEstimate e = f.evaluate(599 * kPeriod, true);
  for (int a = 0; a < 3; ++a) DOUBLES_EQUAL(kVel[a], e.velocity[a], 0.1);
}

TEST(Kalman, PredictionCompensatesAKnownLatency) {
  DroguePositionFilter f(FilterConfig{0.5, 2.0, 500'000'000});
  const Eigen::Vector3d sigma(0.01, 0.01, 0.01);
  for (int k = 0; k < 120; ++k) CHECK_TRUE(f.update(k * kPeriod, truth(k * kPeriod), sigma));
  const std::int64_t exposure = 119 * kPeriod;
  const std::int64_t latency = 40'000'000;  // 40 ms exposure-to-send
  const FilterEstimate e = f.evaluate(exposure + latency, true);
  const double raw_error = (truth(exposure) - truth(exposure + latency)).norm();  // 4.1 cm
  const double pred_error = (e.position - truth(exposure + latency)).norm();
  CHECK_TRUE(raw_error > 0.04);
  CHECK_TRUE(pred_error < 0.1 * raw_error);
}

TEST(Kalman, CoastsThenExpiresAfterTheConfiguredTime) {
  const std::int64_t coast = 300'000'000;
  DroguePositionFilter f(FilterConfig{0.5, 2.0, coast});
  const Eigen::Vector3d sigma(0.01, 0.01, 0.01);
  for (int k = 0; k < 60; ++k) CHECK_TRUE(f.update(k * kPeriod, truth(k * kPeriod), sigma));
  const std::int64_t last = 59 * kPeriod;
  FilterEstimate e = f.evaluate(last + coast, false);  // exactly at the limit: still coasting
  CHECK_TRUE(e.valid);
  CHECK_TRUE(e.coasting);
  CHECK_TRUE(e.sigma[0] > 0.01);  // uncertainty grows while coasting
  e = f.evaluate(last + coast + 1, false);
  CHECK_FALSE(e.valid);
  CHECK_FALSE(f.initialized());
  LONGS_EQUAL(1, f.expired());
}

TEST(Kalman, RejectsNanInfAndNonPositiveSigma) {
  DroguePositionFilter f;
  const Eigen::Vector3d sigma(0.01, 0.01, 0.01);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(f.update(0, Eigen::Vector3d(nan, 0.0, 5.0), sigma));
  CHECK_FALSE(f.initialized());
  CHECK_TRUE(f.update(0, Eigen::Vector3d(0.0, 0.0, 5.0), sigma));
  CHECK_FALSE(
      f.update(kPeriod, Eigen::Vector3d(0.0, std::numeric_limits<double>::infinity(), 5.0), sigma));
  CHECK_FALSE(f.update(kPeriod, Eigen::Vector3d(0.0, 0.0, 5.0), Eigen::Vector3d(0.01, 0.0, 0.01)));
  CHECK_FALSE(f.update(kPeriod, Eigen::Vector3d(0.0, 0.0, 5.0), Eigen::Vector3d(0.01, nan, 0.01)));
  CHECK_FALSE(f.update(0, Eigen::Vector3d(0.0, 0.0, 5.0), sigma));  // not after the last
  LONGS_EQUAL(5, f.rejected());
  const FilterEstimate e = f.evaluate(0, true);
  CHECK_TRUE(e.valid);
  DOUBLES_EQUAL(5.0, e.position[2], 1e-12);
}

TEST(Kalman, UpdateAndEvaluateAllocateNothing) {
  DroguePositionFilter f;
  const Eigen::Vector3d sigma(0.01, 0.01, 0.01);
  aarvis::test::AllocGuard g;
  for (int k = 0; k < 100; ++k) {
    (void)f.update(k * kPeriod, truth(k * kPeriod), sigma);
    (void)f.evaluate(k * kPeriod + 1000, true);
  }
  LONGS_EQUAL(0, g.allocations());
}

TEST(Kalman, InnovationIsInSigmasAndItsCovarianceGrowthIsCapped) {
  DroguePositionFilter f;
  const Eigen::Vector3d sigma(0.02, 0.02, 0.02);
  for (int k = 0; k < 30; ++k) CHECK_TRUE(f.update(k * kPeriod, Eigen::Vector3d(5.0, 0, 0), sigma));
  const std::int64_t t0 = 29 * kPeriod;
  Eigen::Vector3d nu;
  CHECK_FALSE(f.innovation(t0, Eigen::Vector3d(5.0, 0, 0), sigma, nu));  // not after the state
  CHECK_TRUE(f.innovation(t0 + kPeriod, Eigen::Vector3d(5.1, 0, 0), sigma, nu));
  const double one_period = nu[0];
  CHECK(one_period > 1.0);
  DOUBLES_EQUAL(0.0, nu[1], 1e-9);
  // Ten periods later: the covariance has grown, the same offset is fewer sigmas ...
  CHECK_TRUE(f.innovation(t0 + 10 * kPeriod, Eigen::Vector3d(5.1, 0, 0), sigma, nu));
  CHECK(nu[0] < one_period);
  // ... unless its growth is capped at one period (the mean is still predicted).
  CHECK_TRUE(f.innovation(t0 + 10 * kPeriod, Eigen::Vector3d(5.1, 0, 0), sigma, nu, kPeriod));
  DOUBLES_EQUAL(one_period, nu[0], 1e-6 * one_period);
  CHECK_FALSE(f.innovation(t0 + kPeriod, Eigen::Vector3d(std::nan(""), 0, 0), sigma, nu));
}

// A bias common to every measurement (a scale error) is not noise: the
// filter's sigma shrinks with the frames fused, the bias it reports does not,
// and it bounds the estimate's actual error from the biased measurements.
TEST(Kalman, ACommonMeasurementBiasIsCarriedNotAveragedAway) {
  DroguePositionFilter f(FilterConfig{0.5, 2.0, 500'000'000});
  const Eigen::Vector3d sigma(0.03, 0.005, 0.005);
  const double scale = 0.04;  // every measurement 4 % long
  FilterEstimate e;
  for (int k = 0; k < 120; ++k) {
    const std::int64_t t = k * kPeriod;
    const Eigen::Vector3d z = truth(t) * (1.0 + scale);
    const Eigen::Vector3d bias = (truth(t) * scale).cwiseAbs();
    CHECK_TRUE(f.update(t, z, sigma, bias));
    e = f.evaluate(t + 20'000'000, true);
    const Eigen::Vector3d error = (e.position - truth(t + 20'000'000)).cwiseAbs();
    // once the velocity has converged (no noise here: the error is the
    // bias's), the bias carried bounds the error, to a millimetre of lag
    if (k >= 60) {
      for (int a = 0; a < 3; ++a) CHECK_TRUE(error[a] <= e.bias[a] + 0.001);
    }
  }
  CHECK_TRUE(e.sigma[0] < 0.6 * sigma[0]);                        // the noise averaged down
  // the bias did not: at least the measurements' own, at most the worst
  // case's overshoot of it (the weights' positive part, ~1.2-1.35 here)
  const double common = scale * truth(119 * kPeriod + 20'000'000)[2];
  CHECK_TRUE(e.bias[2] >= common - 0.001);
  CHECK_TRUE(e.bias[2] <= 1.4 * common);
  // Without a bias the same run reports none.
  DroguePositionFilter g(FilterConfig{2.0, 2.0, 500'000'000});
  for (int k = 0; k < 10; ++k) CHECK_TRUE(g.update(k * kPeriod, truth(k * kPeriod), sigma));
  CHECK_TRUE(g.evaluate(9 * kPeriod, true).bias.isZero());
}

// The bound holds for every realisation of one-signed biases within their
// bounds, however the bounds vary: a stationary drogue measured without
// noise, each frame's bias a random share (0 or all) of a random bound, so
// the estimate's whole error is the biases' (docs/integrity.md).
TEST(Kalman, TheBiasBoundHoldsForEveryOneSignedRealisation) {
  DroguePositionFilter f(FilterConfig{2.0, 2.0, 500'000'000});
  const Eigen::Vector3d sigma(0.02, 0.005, 0.05);
  std::uint32_t rng = 12345U;
  auto uniform = [&rng]() {
    rng = rng * 1664525U + 1013904223U;
    return static_cast<double>(rng >> 8) / 16777216.0;
  };
  for (int k = 0; k < 400; ++k) {
    const std::int64_t t = k * kPeriod;
    Eigen::Vector3d bound;
    Eigen::Vector3d z;
    for (int a = 0; a < 3; ++a) {
      bound[a] = 0.2 * uniform();
      z[a] = uniform() < 0.5 ? bound[a] : 0.0;  // all of the bound, or none, one way
    }
    CHECK_TRUE(f.update(t, z, sigma, bound));
    const FilterEstimate e = f.evaluate(t + 20'000'000, true);
    // (1e-5 m: the measurements older than the window enter by their signed sum)
    for (int a = 0; a < 3; ++a) CHECK_TRUE(std::fabs(e.position[a]) <= e.bias[a] + 1e-5);
  }
}

// When the bounds fall fast, the estimate still holds measurements from
// before the fall: its bias stays at or above every newer bound (the sum of
// the positive weights is at least one). Run through the gains as one signed
// state, the bias bound dipped to a few centimetres after a fall from 2.2 m
// to 18 cm.
TEST(Kalman, AFastFallOfTheBoundsDoesNotTakeTheBiasBelowThem) {
  DroguePositionFilter f(FilterConfig{2.0, 2.0, 500'000'000});
  const Eigen::Vector3d sigma(0.02, 0.02, 0.02);
  for (int k = 0; k < 120; ++k) {
    const std::int64_t t = k * kPeriod;
    const double b = k < 48 ? 2.23 : 0.18;
    CHECK_TRUE(f.update(t, Eigen::Vector3d::Zero(), sigma, Eigen::Vector3d::Constant(b)));
    const FilterEstimate e = f.evaluate(t + 20'000'000, true);
    for (int a = 0; a < 3; ++a) CHECK_TRUE(e.bias[a] >= b);
  }
}

TEST(Kalman, ANegativeOrNonFiniteBiasIsRejected) {
  DroguePositionFilter f;
  const Eigen::Vector3d sigma(0.01, 0.01, 0.01);
  CHECK_FALSE(f.update(0, kP0, sigma, Eigen::Vector3d(-0.01, 0.0, 0.0)));
  CHECK_FALSE(f.update(0, kP0, sigma, Eigen::Vector3d(0.0, std::nan(""), 0.0)));
  CHECK_FALSE(f.initialized());
  CHECK_TRUE(f.update(0, kP0, sigma, Eigen::Vector3d(0.01, 0.0, 0.0)));
}
