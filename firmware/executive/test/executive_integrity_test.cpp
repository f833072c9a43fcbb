// The executive's integrity checks (docs/integrity.md): track confirmation,
// the innovation gate, the end of a track whose measurements keep failing,
// pipeline faults, and the protection level against the alert limit.
#include <cmath>
#include <optional>

#include "aarvis/executive/executive.hpp"
#include "aarvis/integrity/faults.hpp"
#include "fakes.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis::executive;
namespace integrity = aarvis::integrity;
using aarvis::executive::test::FakeCamera;
using aarvis::executive::test::FakeClock;
using aarvis::executive::test::RecordingLink;
using aarvis::executive::test::ScriptedWork;

namespace {
struct Rig {
  FakeClock clock;
  FakeCamera camera{clock};
  ScriptedWork work{clock};
  RecordingLink link;
  ExecutiveConfig config;
  std::optional<Executive> exec;
  Rig() { work.sigma_ << 0.01, 0.005, 0.005; }  // PL ~ 9.6 / 3.1 / 3.1 cm: within 25 cm
  Executive& make() {
    exec.emplace(config, clock, camera, work, link, nullptr);
    exec->start();
    return *exec;
  }
};
}  // namespace

TEST_GROUP(ExecutiveIntegrity){};

TEST(ExecutiveIntegrity, ANewTrackPublishesFromItsConfirmingMeasurement) {
  Rig rig;
  rig.config.integrity.confirm_measurements = 3;
  Executive& e = rig.make();
  for (int k = 1; k <= 2; ++k) {
    const PositionReport& r = e.step().report;
    CHECK_TRUE(r.raw_fused);
    CHECK_FALSE(r.raw_valid);
    CHECK_FALSE(r.filtered_valid);
    CHECK_TRUE((r.integrity & integrity::kFaultUnconfirmed) != 0U);
  }
  const PositionReport& r = e.step().report;
  CHECK_TRUE(r.raw_valid);
  CHECK_TRUE(r.filtered_valid);
  LONGS_EQUAL(0, r.integrity);
  LONGS_EQUAL(2, e.counters().unconfirmed);
}

TEST(ExecutiveIntegrity, TheProtectionLevelIsKSigmaEffectivePlusBias) {
  Rig rig;
  rig.config.integrity.k = 5.0;
  rig.config.integrity.floor_m[0] = 0.0;
  rig.config.integrity.floor_m[1] = 0.03;
  rig.config.integrity.floor_m[2] = 0.0;
  rig.work.sigma_ << 0.02, 0.04, 0.01;
  rig.work.bias_ << 0.01, 0.0, 0.02;
  Executive& e = rig.make();
  const PositionReport& r = e.step().report;
  DOUBLES_EQUAL(5.0 * 0.02 + 0.01, r.raw_pl_m[0], 1e-12);
  DOUBLES_EQUAL(5.0 * 0.05, r.raw_pl_m[1], 1e-12);
  DOUBLES_EQUAL(5.0 * 0.01 + 0.02, r.raw_pl_m[2], 1e-12);
}

// The filter averages noise, not a bias common to the frames: a measured
// scale error of 30 cm keeps DROGUE_POS invalid however many frames are
// fused (fused as noise it shrank under the limit: a moderate plain run was
// published 27 cm off under a 23 cm PL).
TEST(ExecutiveIntegrity, TheFilteredBoundCarriesTheMeasurementBiasUnaveraged) {
  Rig rig;
  rig.work.sigma_ << 0.01, 0.005, 0.005;
  rig.work.bias_ << 0.30, 0.0, 0.0;  // raw PL_x = 5.33 * 0.018 + 0.30 = 40 cm
  Executive& e = rig.make();
  for (int k = 0; k < 60; ++k) e.step();
  const PositionReport& r = e.last().report;
  CHECK_TRUE(r.raw_fused);
  CHECK_FALSE(r.raw_valid);
  CHECK_TRUE(r.filter_running);
  CHECK_TRUE(r.filtered_pl_m[0] >= 0.30);
  CHECK_FALSE(r.filtered_valid);
  // the noise part still averages (k sigma_filter under k sigma_eff), while
  // the bias part is the worst case of the one-signed biases (kalman.hpp:
  // up to ~1.2 of it, the overshoot of a bias that switches on)
  const double ks = rig.config.integrity.k * r.filtered_sigma_m[0];
  CHECK_TRUE(ks < r.raw_pl_m[0] - 0.30);
  CHECK_TRUE(r.filtered_pl_m[0] - ks >= 0.30);
  CHECK_TRUE(r.filtered_pl_m[0] - ks <= 1.25 * 0.30);
  // The same frames without the bias publish valid.
  Rig clean;
  Executive& c = clean.make();
  for (int k = 0; k < 60; ++k) c.step();
  CHECK_TRUE(c.last().report.filtered_valid);
  CHECK_TRUE(c.last().report.filtered_pl_m[0] < 0.25);
}

TEST(ExecutiveIntegrity, APositionAboveTheAlertLimitIsFusedButNotValid) {
  Rig rig;
  rig.work.sigma_ << 0.06, 0.005, 0.005;  // PL_x = 5.33 * 0.0618 = 33 cm > 25 cm
  Executive& e = rig.make();
  for (int k = 0; k < 10; ++k) e.step();
  const PositionReport& r = e.last().report;
  CHECK_TRUE(r.raw_fused);
  CHECK_FALSE(r.raw_valid);
  CHECK_TRUE((r.integrity & integrity::kFaultProtection) != 0U);
  CHECK_TRUE(r.raw_pl_m[0] > 0.25);
  CHECK_TRUE(e.counters().over_alert_limit >= 7);
  // Raising the alert limit makes the same positions valid: the limit decides.
  Rig wide;
  wide.work.sigma_ = rig.work.sigma_;
  wide.config.integrity.alert_limit_m = 0.5;
  Executive& w = wide.make();
  for (int k = 0; k < 10; ++k) w.step();
  CHECK_TRUE(w.last().report.raw_valid);
}

TEST(ExecutiveIntegrity, AJumpOutsideTheGateIsNotFusedAndTheTrackGoesOn) {
  Rig rig;
  Executive& e = rig.make();
  for (int k = 0; k < 20; ++k) e.step();
  CHECK_TRUE(e.last().report.raw_valid);
  rig.work.position_[1] += 0.5;  // 50 cm sideways in 17 ms: a corrupt frame
  const PositionReport& bad = e.step().report;
  CHECK_FALSE(bad.raw_fused);
  CHECK_FALSE(bad.raw_valid);
  CHECK_TRUE((bad.integrity & integrity::kFaultInnovation) != 0U);
  LONGS_EQUAL(1, e.counters().gate_rejections);
  CHECK_TRUE(bad.filtered_valid);  // the estimate coasts on the good track
  DOUBLES_EQUAL(-0.2, bad.filtered_m[1], 0.01);
  rig.work.position_[1] -= 0.5;
  // Back on the track: fused, confirmed again over 3 measurements before it
  // is published; the estimate stays unconfirmed as long.
  for (int k = 0; k < 2; ++k) {
    const PositionReport& again = e.step().report;
    CHECK_TRUE(again.raw_fused);
    CHECK_FALSE(again.raw_valid);
    CHECK_FALSE(again.filtered_valid);
    CHECK_TRUE((again.integrity & integrity::kFaultUnconfirmed) != 0U);
  }
  const PositionReport& good = e.step().report;
  CHECK_TRUE(good.raw_valid);
  CHECK_TRUE(good.filtered_valid);
  LONGS_EQUAL(0, rig.work.resets_);
}

TEST(ExecutiveIntegrity, ARefusalDoesNotWidenTheGate) {
  Rig rig;
  rig.config.integrity.max_rejections = 100;
  Executive& e = rig.make();
  for (int k = 0; k < 30; ++k) e.step();
  // A persistent 20 cm step (a zoomed frame stream): the gate keeps the one
  // period uncertainty, so the step is refused every frame, not accepted once
  // the coasting prediction has grown.
  rig.work.position_[0] += 0.2;
  for (int k = 0; k < 25; ++k) CHECK_FALSE(e.step().report.raw_fused);  // < the 500 ms coast
  LONGS_EQUAL(25, e.counters().gate_rejections);
}

TEST(ExecutiveIntegrity, MeasurementsThatKeepFailingEndTheTrack) {
  Rig rig;
  rig.config.integrity.max_rejections = 4;
  Executive& e = rig.make();
  for (int k = 0; k < 20; ++k) e.step();
  rig.work.position_[0] += 2.0;  // the tracker now follows something 2 m off
  for (int k = 0; k < 3; ++k) CHECK_FALSE(e.step().report.raw_fused);
  LONGS_EQUAL(0, rig.work.resets_);
  e.step();  // the 4th in a row: back to detection, a new filter
  LONGS_EQUAL(1, rig.work.resets_);
  LONGS_EQUAL(1, e.counters().integrity_resets);
  // A new track at the new place: 2 m from the last valid estimate a few
  // periods ago, beyond any drogue's reach: refused, never fused.
  for (int k = 0; k < 5; ++k) {
    const PositionReport& r = e.step().report;
    CHECK_FALSE(r.raw_fused);
    CHECK_FALSE(r.filtered_valid);
    CHECK_TRUE((r.integrity & integrity::kFaultInnovation) != 0U);
  }
  LONGS_EQUAL(5, e.counters().reach_rejections);
  // Without the reachability check it is confirmed again and valid.
  Rig off;
  off.config.integrity.max_rejections = 4;
  off.config.integrity.max_accel_mps2 = 0.0;
  Executive& f = off.make();
  for (int k = 0; k < 20; ++k) f.step();
  off.work.position_[0] += 2.0;
  for (int k = 0; k < 4; ++k) f.step();
  LONGS_EQUAL(1, f.counters().integrity_resets);
  CHECK_FALSE(f.step().report.raw_valid);
  CHECK_FALSE(f.step().report.raw_valid);
  CHECK_TRUE(f.step().report.raw_valid);
}

// After a track ended, the next one is accepted where the drogue can be:
// back at the old place at once (after confirmation), and at a far place
// only once the time since the last valid estimate makes it reachable
// (max_accel_mps2 dt^2 / 2: 2 m at 40 m/s^2 takes ~0.32 s).
TEST(ExecutiveIntegrity, ANewTrackIsAcceptedWithinTheDroguesReach) {
  Rig rig;
  rig.config.integrity.max_rejections = 4;
  Executive& e = rig.make();
  for (int k = 0; k < 20; ++k) e.step();
  rig.work.position_[0] += 2.0;
  for (int k = 0; k < 4; ++k) e.step();  // refused by the gate, then the track ends
  LONGS_EQUAL(1, e.counters().integrity_resets);
  rig.work.position_[0] -= 2.0;  // the drogue where it was
  CHECK_FALSE(e.step().report.raw_valid);
  CHECK_FALSE(e.step().report.raw_valid);
  CHECK_TRUE(e.step().report.raw_valid);
  LONGS_EQUAL(0, e.counters().reach_rejections);
  // Far away for good: refused until ~0.32 s after the last valid estimate.
  rig.work.position_[0] += 2.0;
  for (int k = 0; k < 4; ++k) e.step();  // the gate, then the track ends
  LONGS_EQUAL(2, e.counters().integrity_resets);
  int reach_refused = 0;
  bool valid = false;
  for (int k = 0; k < 60 && !valid; ++k) {
    const PositionReport& r = e.step().report;
    valid = r.filtered_valid;
    if (!r.raw_fused && (r.integrity & integrity::kFaultInnovation) != 0U) ++reach_refused;
  }
  CHECK_TRUE(valid);  // reachable at last: a drogue can be there
  LONGS_EQUAL(reach_refused, static_cast<int>(e.counters().reach_rejections));
  CHECK(reach_refused >= 10);  // the last valid estimate is ~0.32 s of reach behind
}

TEST(ExecutiveIntegrity, APipelineFaultIsNeverFused) {
  Rig rig;
  Executive& e = rig.make();
  for (int k = 0; k < 10; ++k) e.step();
  rig.work.integrity_ = integrity::kFaultAppearance;
  const PositionReport& r = e.step().report;
  CHECK_FALSE(r.raw_fused);
  CHECK_FALSE(r.raw_valid);
  LONGS_EQUAL(integrity::kFaultAppearance, r.integrity & integrity::kFaultMask);
  LONGS_EQUAL(1, e.counters().integrity_faults);
  // Information bits alone are not faults.
  rig.work.integrity_ = integrity::kInfoRimUnmonitored;
  CHECK_TRUE(e.step().report.raw_valid);
}

TEST(ExecutiveIntegrity, CoastingEndsWhenTheFilteredBoundPassesTheAlertLimit) {
  Rig rig;
  rig.config.filter.coast_time_ns = 5'000'000'000;  // the bound, not the coast time, ends it
  Executive& e = rig.make();
  for (int k = 0; k < 20; ++k) e.step();
  rig.camera.fail_next_ = 1000;
  int valid_cycles = 0;
  for (int k = 0; k < 200; ++k) {
    const PositionReport& r = e.step().report;
    if (r.filtered_valid) {
      ++valid_cycles;
      CHECK_TRUE(r.filtered_pl_m.maxCoeff() <= 0.25);
    }
  }
  CHECK_TRUE(valid_cycles > 0);
  CHECK_TRUE(valid_cycles < 200);
  CHECK_TRUE(e.last().report.state == OutputState::Coasting);
}
