#include "aarvis/hal/sim/lockstep_clock.hpp"

#include <CppUTest/TestHarness.h>

using aarvis::hal::sim::LockStepClock;

TEST_GROUP(Clocks){};

TEST(Clocks, LockStepJumpsToTheDeadlineAndNeverBack) {
  LockStepClock c(1000);
  LONGS_EQUAL(1000, c.now_ns());
  c.sleep_until(5000);
  LONGS_EQUAL(5000, c.now_ns());
  c.sleep_until(4000);  // in the past: no change
  LONGS_EQUAL(5000, c.now_ns());
  c.advance(250);
  LONGS_EQUAL(5250, c.now_ns());
}

TEST(Clocks, LockStepWithComputeTimeOnlyMovesForward) {
  LockStepClock c(0, true);
  const std::int64_t a = c.now_ns();
  c.sleep_until(1'000'000'000);
  const std::int64_t b = c.now_ns();
  CHECK_TRUE(b >= 1'000'000'000);
  CHECK_TRUE(c.now_ns() >= b);
  CHECK_TRUE(a < b);
}
