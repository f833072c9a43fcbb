#include "aarvis/hal/sim/counting_health.hpp"

#include "aarvis/hal/sim/lockstep_clock.hpp"

#include <CppUTest/TestHarness.h>

using aarvis::hal::sim::CountingHealth;
using aarvis::hal::sim::LockStepClock;

TEST_GROUP(CountingHealth){};

TEST(CountingHealth, KicksAreCountedAndStampedWithTheBoardClock) {
  LockStepClock clock(1'000);
  CountingHealth h(clock);
  LONGS_EQUAL(0, h.kicks());
  LONGLONGS_EQUAL(0, h.last_kick_ns());
  h.kick_watchdog();
  LONGLONGS_EQUAL(1'000, h.first_kick_ns());
  LONGLONGS_EQUAL(0, h.max_kick_gap_ns());  // one kick: no gap yet
  clock.advance(10);
  h.kick_watchdog();
  clock.sleep_until(5'000);
  h.kick_watchdog();  // gap 3990
  clock.advance(100);
  h.kick_watchdog();
  LONGS_EQUAL(4, h.kicks());
  LONGLONGS_EQUAL(1'000, h.first_kick_ns());
  LONGLONGS_EQUAL(5'100, h.last_kick_ns());
  LONGLONGS_EQUAL(3'990, h.max_kick_gap_ns());
}

TEST(CountingHealth, HealthyFlagAndItsChanges) {
  LockStepClock clock;
  CountingHealth h(clock);
  CHECK_FALSE(h.reported());
  h.set_healthy(false);  // the first value is not a change
  CHECK_TRUE(h.reported());
  CHECK_FALSE(h.healthy());
  LONGS_EQUAL(0, h.healthy_changes());
  h.set_healthy(true);
  h.set_healthy(true);
  CHECK_TRUE(h.healthy());
  LONGS_EQUAL(1, h.healthy_changes());
  h.set_healthy(false);
  h.set_healthy(false);
  h.set_healthy(true);
  LONGS_EQUAL(3, h.healthy_changes());
  LONGS_EQUAL(3, h.unhealthy_reports());
  LONGS_EQUAL(0, h.kicks());  // the healthy line is not a kick
}
