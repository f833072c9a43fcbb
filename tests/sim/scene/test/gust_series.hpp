#pragma once
// Shared by the Dryden tests: a run of the gust filter as three component
// series, and the population standard deviation of a series.
#include <cmath>
#include <cstdint>
#include <vector>

#include "aarvis/sim/dryden.hpp"

namespace aarvis::sim::test {

struct Series {
  std::vector<double> c[3];
};

inline Series simulate(const DrydenParams& p, double dt, int n, std::uint64_t seed) {
  DrydenGust g(p, dt, seed);
  Series s;
  for (auto& v : s.c) v.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d v = g.step();
    for (int k = 0; k < 3; ++k) s.c[k].push_back(v(k));
  }
  return s;
}

inline double stddev(const std::vector<double>& x) {
  double m = 0.0;
  for (const double v : x) m += v;
  m /= static_cast<double>(x.size());
  double s = 0.0;
  for (const double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size()));
}

}  // namespace aarvis::sim::test
