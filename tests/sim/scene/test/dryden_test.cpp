// Dryden turbulence: specification values, seeding, calm air. The long-run
// statistics are in dryden_statistics_test.cpp (label scenario).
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

}  // namespace

TEST_GROUP(Dryden){};

TEST(Dryden, SpecificationValuesAt8000m) {
  const DrydenParams l = DrydenParams::light();
  const DrydenParams m = DrydenParams::moderate();
  DOUBLES_EQUAL(533.4, l.length_u_m, 0.5);
  DOUBLES_EQUAL(0.74, l.sigma_w_mps, 1e-12);
  DOUBLES_EQUAL(1.95, m.sigma_u_mps, 1e-12);
  DOUBLES_EQUAL(200.0, m.airspeed_mps, 1e-12);
  // Break frequency V/L = 0.375 rad/s (u); 2.058 V/L (v, w).
  const DrydenAxis u(DrydenAxis::Form::Longitudinal, 1.0, 533.4, 200.0, 0.01);
  const DrydenAxis w(DrydenAxis::Form::Transverse, 1.0, 533.4, 200.0, 0.01);
  DOUBLES_EQUAL(200.0 / 533.4, u.break_frequency(), 1e-9);
  DOUBLES_EQUAL(2.058 * 200.0 / 533.4, w.break_frequency(), 1e-3);
  DOUBLES_EQUAL(1.0, w.stationary_variance(), 1e-9);
}

TEST(Dryden, SameSeedSameGusts) {
  const Series a = simulate(DrydenParams::light(), 0.01, 1000, 5);
  const Series b = simulate(DrydenParams::light(), 0.01, 1000, 5);
  const Series c = simulate(DrydenParams::light(), 0.01, 1000, 6);
  CHECK(a.c[2] == b.c[2]);
  CHECK(a.c[2] != c.c[2]);
}

TEST(Dryden, CalmAirIsZero) {
  const Series s = simulate(DrydenParams::calm(), 0.01, 100, 1);
  for (const auto& c : s.c) DOUBLES_EQUAL(0.0, stddev(c), 0.0);
}
