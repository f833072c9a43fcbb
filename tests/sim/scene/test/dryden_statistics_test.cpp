// Dryden turbulence (long runs, label scenario): the sigma of each gust component and the break
// frequency of its spectrum, estimated from long simulated runs, match the
// MIL-F-8785C specification.
#include <cmath>
#include <vector>

#include "aarvis/sim/dryden.hpp"
#include "gust_series.hpp"

// CppUTest last: its leak detector redefines operator new.
#include "CppUTest/TestHarness.h"

using aarvis::sim::DrydenAxis;
using aarvis::sim::DrydenGust;
using aarvis::sim::DrydenParams;

namespace {

using aarvis::sim::test::Series;
using aarvis::sim::test::simulate;
using aarvis::sim::test::stddev;

// Normalised autocorrelation at integer lags 0..max_lag.
std::vector<double> autocorrelation(const std::vector<double>& x, int max_lag) {
  std::vector<double> r(static_cast<std::size_t>(max_lag) + 1, 0.0);
  const std::size_t n = x.size();
  for (int lag = 0; lag <= max_lag; ++lag) {
    double s = 0.0;
    const auto l = static_cast<std::size_t>(lag);
    for (std::size_t i = 0; i + l < n; ++i) s += x[i] * x[i + l];
    r[l] = s / static_cast<double>(n - l);
  }
  const double r0 = r[0];
  for (double& v : r) v /= r0;
  return r;
}

// The Dryden autocorrelations (Fourier transforms of eq. 4), tau = L/V:
// longitudinal exp(-t/T); transverse (1 - t/(2T)) exp(-t/T). Least-squares
// fit of T over a grid; returns the estimated break frequency.
double fitted_break_frequency(const std::vector<double>& rho, double dt, bool transverse) {
  double best_t = 0.0;
  double best_err = 1e300;
  for (double t = 0.5; t <= 10.0; t += 0.005) {
    double err = 0.0;
    for (std::size_t i = 0; i < rho.size(); ++i) {
      const double tau = static_cast<double>(i) * dt;
      const double model = (transverse ? 1.0 - tau / (2.0 * t) : 1.0) * std::exp(-tau / t);
      err += (rho[i] - model) * (rho[i] - model);
    }
    if (err < best_err) {
      best_err = err;
      best_t = t;
    }
  }
  return (transverse ? std::sqrt(2.0 + std::sqrt(5.0)) : 1.0) / best_t;
}

void check_statistics(const DrydenParams& p, double dt, int n, std::uint64_t seed) {
  const Series s = simulate(p, dt, n, seed);
  const double sigma[3] = {p.sigma_u_mps, p.sigma_v_mps, p.sigma_w_mps};
  const double tau = p.length_u_m / p.airspeed_mps;
  const int max_lag = static_cast<int>(3.0 * tau / dt);
  const DrydenGust g(p, dt, seed);
  for (int k = 0; k < 3; ++k) {
    const double sd = stddev(s.c[k]);
    DOUBLES_EQUAL(sigma[k], sd, 0.10 * sigma[k]);
    const double wb = fitted_break_frequency(autocorrelation(s.c[k], max_lag), dt, k > 0);
    const double spec = g.axis(k).break_frequency();
    DOUBLES_EQUAL(spec, wb, 0.20 * spec);
  }
}

}  // namespace

TEST_GROUP(DrydenStatistics){};
TEST(DrydenStatistics, LightSigmaAndBreakFrequency) {
  // 20000 s (7500 correlation times) at 20 Hz.
  check_statistics(DrydenParams::light(), 0.05, 400000, 11);
}

TEST(DrydenStatistics, ModerateSigmaAndBreakFrequency) {
  check_statistics(DrydenParams::moderate(), 0.05, 400000, 12);
}

TEST(DrydenStatistics, NoiseScaledForTheSampleTime) {
  // Same statistics at a coarse step (0.25 s) and at the dynamics step
  // (1/240 s): the discrete noise is scaled for dt.
  check_statistics(DrydenParams::moderate(), 0.25, 80000, 13);
  const Series fine = simulate(DrydenParams::light(), 1.0 / 240.0, 480000, 14);
  for (const auto& c : fine.c) DOUBLES_EQUAL(0.74, stddev(c), 0.10 * 0.74);
}
