#include "aarvis/executive/executive.hpp"

#include <CppUTest/TestHarness.h>

#include <optional>

#include "aarvis/integrity/faults.hpp"
#include "alloc_guard.hpp"
#include "fakes.hpp"

using namespace aarvis::executive;
using aarvis::executive::test::FakeCamera;
using aarvis::executive::test::FakeClock;
using aarvis::executive::test::RecordingHealth;
using aarvis::executive::test::RecordingLink;
using aarvis::executive::test::ScriptedWork;

namespace {
constexpr std::int64_t kP = 16'666'667;

struct Rig {
  FakeClock clock;
  FakeCamera camera{clock};
  ScriptedWork work{clock};
  RecordingLink link;
  ExecutiveConfig config;
  aarvis::hal::Health* health = nullptr;
  std::optional<Executive> exec;
  Executive& make() {
    exec.emplace(config, clock, camera, work, link, health);
    exec->start();
    return *exec;
  }
};
}  // namespace

TEST_GROUP(Executive){};

TEST(Executive, DeadlinesDoNotDriftOver10000LockStepCycles) {
  Rig rig;
  Executive& e = rig.make();
  const std::int64_t start = e.start_ns();
  for (std::int64_t k = 1; k <= 10000; ++k) {
    const CycleRecord& r = e.step();
    LONGS_EQUAL(k, static_cast<long>(r.index));
    CHECK_EQUAL(start + k * kP, r.deadline_ns);
    CHECK_EQUAL(r.deadline_ns, r.wake_ns);
  }
  // 10000 periods of 16 666 667 ns: 166.66667 s exactly, no rounding carried.
  CHECK_EQUAL(start + 166'666'670'000LL, e.last().deadline_ns);
  const ExecutiveCounters& c = e.counters();
  LONGS_EQUAL(10000, c.cycles);
  LONGS_EQUAL(0, c.cycle_overruns);
  LONGS_EQUAL(0, c.skipped_periods);
  LONGS_EQUAL(0, c.late_wakeups);
  LONGS_EQUAL(0, c.budget_overruns[kDetectTrack]);
  LONGS_EQUAL(10000, c.fresh_frames);
  LONGS_EQUAL(10000, c.measurements);
  LONGS_EQUAL(0, rig.camera.held_);
}

TEST(Executive, SlowStageCountsOverrunsAndSkipsExactly) {
  Rig rig;
  rig.work.slow_cycle_ = 100;  // detect takes 3 + 40 ms: ends past two boundaries
  rig.work.slow_cycle2_ = 200;
  rig.work.slow_ns_ = 40'000'000;
  Executive& e = rig.make();
  const std::int64_t start = e.start_ns();
  std::uint64_t last_index = 0;
  for (int i = 1; i <= 300; ++i) {
    const CycleRecord& r = e.step();
    CHECK_TRUE(r.index > last_index);
    CHECK_EQUAL(start + static_cast<std::int64_t>(r.index) * kP,
                r.deadline_ns);  // still on the grid
    if (i == 100 || i == 200) {
      CHECK_TRUE(r.overran);
      LONGS_EQUAL(2, r.skipped);  // ends at +43.2 ms: boundaries +16.7 and +33.3 skipped
    } else {
      CHECK_FALSE(r.overran);
    }
    if (i == 101 || i == 201) {
      CHECK_TRUE(r.report.overrun_flag);
      LONGS_EQUAL(last_index + 3, r.index);
    } else {
      CHECK_FALSE(r.report.overrun_flag);
    }
    last_index = r.index;
  }
  const ExecutiveCounters& c = e.counters();
  LONGS_EQUAL(2, c.cycle_overruns);
  LONGS_EQUAL(4, c.skipped_periods);
  LONGS_EQUAL(2, c.budget_overruns[kDetectTrack]);
  LONGS_EQUAL(0, c.budget_overruns[kPose]);
  LONGS_EQUAL(0, c.late_wakeups);
  LONGS_EQUAL(304, static_cast<long>(last_index));
  CHECK_EQUAL(43'200'000, c.max_stage_ns[kDetectTrack] + c.max_stage_ns[kPose]);
}

TEST(Executive, BudgetOverrunWithinThePeriodIsNotACycleOverrun) {
  Rig rig;
  rig.work.slow_cycle_ = 5;
  rig.work.slow_ns_ = 8'000'000;  // detect 11 ms > 10 ms budget, cycle 11.2 ms < period
  Executive& e = rig.make();
  for (int i = 0; i < 20; ++i) (void)e.step();
  LONGS_EQUAL(1, e.counters().budget_overruns[kDetectTrack]);
  LONGS_EQUAL(0, e.counters().cycle_overruns);
  LONGS_EQUAL(0, e.counters().skipped_periods);
}

TEST(Executive, LateWakeupsAreCountedAndAPassedBoundaryIsSkipped) {
  Rig rig;
  Executive& e = rig.make();
  (void)e.step();
  rig.clock.oversleep_next_ = 700'000;  // 0.7 ms late > 0.5 ms threshold
  (void)e.step();
  rig.clock.oversleep_next_ = 100'000;  // 0.1 ms: within the threshold
  (void)e.step();
  rig.clock.oversleep_next_ = 15'000'000;  // 15 ms late: the cycle ends past the next boundary
  const CycleRecord& r = e.step();
  CHECK_TRUE(r.overran);
  LONGS_EQUAL(1, r.skipped);
  const ExecutiveCounters& c = e.counters();
  LONGS_EQUAL(2, c.late_wakeups);
  LONGS_EQUAL(1, c.cycle_overruns);
  LONGS_EQUAL(15'000'000, c.wake_latency.max());
}

// Issue 21: STATUS_A's cycle-overrun flag, its timing-slip flag and its
// TimingSlips counter must agree: the counter advances in a status interval
// exactly when one of the two flags is latched, and each flag keeps its own
// meaning (a late wake-up or a budget overrun alone is no cycle overrun).
TEST(Executive, TimingSlipFlagsAgreeWithTheCounterPerStatusInterval) {
  Rig rig;
  rig.config.status_period_cycles = 4;
  rig.work.slow_cycle_ = 9;        // interval 3: a budget overrun, cycle still in time
  rig.work.slow_ns_ = 8'000'000;   // detect 11 ms > 10 ms budget, < period
  Executive& e = rig.make();
  std::uint32_t last_slips = 0;
  int statuses = 0;
  std::uint16_t flags[8] = {};
  std::uint32_t slips[8] = {};
  for (int i = 1; i <= 32; ++i) {
    if (i == 6) rig.clock.oversleep_next_ = 700'000;  // interval 2: a late wake-up only
    // Interval 5: 15 ms late, the cycle ends past the next boundary.
    if (i == 18) rig.clock.oversleep_next_ = 15'000'000;
    (void)e.step();
    if (rig.link.statuses_ == statuses) continue;
    statuses = rig.link.statuses_;
    const StatusReport& s = rig.link.status_;
    const std::uint16_t f = s.health & (kHealthCycleOverrun | kHealthTimingSlip);
    CHECK_EQUAL(s.timing_slips() != last_slips, f != 0);
    flags[statuses - 1] = f;
    slips[statuses - 1] = s.timing_slips() - last_slips;
    last_slips = s.timing_slips();
  }
  LONGS_EQUAL(8, statuses);
  LONGS_EQUAL(0, flags[0]);
  LONGS_EQUAL(kHealthTimingSlip, flags[1]);  // late wake-up
  LONGS_EQUAL(1, slips[1]);
  LONGS_EQUAL(kHealthTimingSlip, flags[2]);  // budget overrun in time (counted at cycle 9's end)
  LONGS_EQUAL(1, slips[2]);
  // Cycle 18 (in interval 5) woke late and overran: 1 late wake-up + 1 skipped period.
  LONGS_EQUAL(kHealthCycleOverrun | kHealthTimingSlip, flags[4]);
  LONGS_EQUAL(2, slips[4]);
  LONGS_EQUAL(0, flags[5]);
  const ExecutiveCounters& c = e.counters();
  LONGS_EQUAL(2, c.late_wakeups);
  LONGS_EQUAL(1, c.cycle_overruns);
  LONGS_EQUAL(1, c.skipped_periods);
}

// Issue 21: latency is defined only for a cycle that processed a camera frame.
TEST(Executive, LatencyIsUndefinedWithoutAFreshFrame) {
  Rig rig;
  Executive& e = rig.make();
  const CycleRecord& r = e.step();
  CHECK_TRUE(r.report.latency_valid);
  CHECK_TRUE(r.report.latency_ns > 0);
  rig.camera.exposure_age_ns_ = 60'000'000;  // stale: not processed
  const CycleRecord& s = e.step();
  CHECK_FALSE(s.report.latency_valid);
}

TEST(Executive, StaleFramesAreReportedNotProcessed) {
  Rig rig;
  rig.camera.exposure_age_ns_ = 60'000'000;  // older than the 50 ms stale age
  Executive& e = rig.make();
  const CycleRecord& r = e.step();
  CHECK_TRUE(r.frame == FrameCondition::Stale);
  CHECK_TRUE(r.report.stale_flag);
  CHECK_FALSE(r.report.raw_valid);
  CHECK_FALSE(r.report.filtered_valid);
  CHECK_TRUE(r.report.state == OutputState::Detecting);
  LONGS_EQUAL(1, rig.work.stale_seen_);
  LONGS_EQUAL(0, rig.work.bad_input_);
  LONGS_EQUAL(1, e.counters().stale_frames);
  LONGS_EQUAL(0, e.counters().measurements);
  LONGS_EQUAL(0, rig.camera.held_);
}

TEST(Executive, RepeatedAndMissingFramesCoastThenExpire) {
  Rig rig;
  rig.config.filter.coast_time_ns = 100'000'000;  // 6 cycles
  Executive& e = rig.make();
  for (int i = 0; i < 10; ++i) CHECK_TRUE(e.step().report.state == OutputState::Tracking);
  rig.camera.repeat_next_ = true;
  CHECK_TRUE(e.step().frame == FrameCondition::Repeated);
  CHECK_TRUE(e.last().report.state == OutputState::Coasting);
  CHECK_TRUE(e.last().report.filtered_valid);
  rig.camera.fail_next_ = 20;
  int coasting = 0;
  for (int i = 0; i < 20; ++i) {
    if (e.step().report.state == OutputState::Coasting) ++coasting;
  }
  // Coasting while the newest exposure is at most 100 ms old at send time.
  CHECK_TRUE(coasting >= 4 && coasting <= 6);
  CHECK_TRUE(e.last().report.state == OutputState::Lost);
  CHECK_FALSE(e.last().report.filtered_valid);
  // Entering Lost sent the work back to detection, once.
  LONGS_EQUAL(1, rig.work.resets_);
  LONGS_EQUAL(1, e.counters().lost_resets);
  LONGS_EQUAL(1, e.counters().repeated_frames);
  LONGS_EQUAL(20, e.counters().missing_frames);
  LONGS_EQUAL(coasting + 1, e.counters().coasting_cycles);
}

TEST(Executive, WrongFormatAndUnusableFramesAreRefusedCountedAndLatchedForOneStatus) {
  Rig rig;
  rig.config.frame_width = 8;
  rig.config.frame_height = 8;
  rig.config.status_period_cycles = 4;
  Executive& e = rig.make();
  for (int i = 0; i < 4; ++i) CHECK_TRUE(e.step().report.state == OutputState::Tracking);
  CHECK_EQUAL(0, rig.link.status_.health & kHealthCameraFault);
  rig.camera.width_next_ = 4;  // the driver says Ok, the frame is not 8x8
  const CycleRecord& r = e.step();
  CHECK_TRUE(r.frame == FrameCondition::Missing);
  CHECK_TRUE(r.camera == aarvis::hal::CameraStatus::WrongFormat);
  CHECK_TRUE(r.report.state == OutputState::Coasting);
  LONGS_EQUAL(0, rig.camera.held_);
  for (auto& p : rig.camera.pixels_) p = 0;  // black
  CHECK_TRUE(e.step().frame == FrameCondition::Unusable);
  CHECK_TRUE((e.last().report.integrity & aarvis::integrity::kFaultImage) != 0);
  for (auto& p : rig.camera.pixels_) p = 255;  // saturated
  CHECK_TRUE(e.step().frame == FrameCondition::Unusable);
  CHECK_TRUE(e.last().report.state == OutputState::Coasting);
  for (auto& p : rig.camera.pixels_) p = 100;
  (void)e.step();  // cycle 8: STATUS
  LONGS_EQUAL(2, rig.link.statuses_);
  CHECK_EQUAL(kHealthCameraFault, rig.link.status_.health & kHealthCameraFault);
  LONGS_EQUAL(3, rig.link.status_.dropped_frames);
  LONGS_EQUAL(1, e.counters().wrong_format_frames);
  LONGS_EQUAL(2, e.counters().unusable_frames);
  LONGS_EQUAL(1, e.counters().camera_faults);
  for (int i = 0; i < 4; ++i) CHECK_TRUE(e.step().report.state == OutputState::Tracking);
  LONGS_EQUAL(3, rig.link.statuses_);
  CHECK_EQUAL(0, rig.link.status_.health & kHealthCameraFault);  // cleared: recovered
}

TEST(Executive, FrozenImagesAreRefusedCountedAndLatchedUntilTheImageMovesAgain) {
  Rig rig;
  rig.config.status_period_cycles = 4;
  Executive& e = rig.make();
  for (int i = 0; i < 4; ++i) CHECK_TRUE(e.step().report.state == OutputState::Tracking);
  CHECK_EQUAL(0, rig.link.status_.health & kHealthCameraFault);
  rig.camera.frozen_ = true;  // new sequence numbers, the last frame's image
  const CycleRecord& r = e.step();
  CHECK_TRUE(r.frame == FrameCondition::Frozen);
  CHECK_FALSE(r.measurement.valid);  // never processed
  CHECK_TRUE((r.report.integrity & aarvis::integrity::kFaultImage) != 0);  // and says why
  CHECK_TRUE(r.report.state == OutputState::Coasting);
  CHECK_TRUE(e.step().frame == FrameCondition::Frozen);
  CHECK_TRUE(e.step().frame == FrameCondition::Frozen);
  (void)e.step();  // cycle 8: STATUS
  LONGS_EQUAL(4, e.counters().frozen_frames);
  LONGS_EQUAL(0, e.counters().unusable_frames);
  CHECK_EQUAL(kHealthCameraFault, rig.link.status_.health & kHealthCameraFault);
  LONGS_EQUAL(4, rig.link.status_.dropped_frames);
  LONGS_EQUAL(0, e.counters().camera_faults);  // the driver said Ok every time
  rig.camera.frozen_ = false;  // the image moves again
  for (int i = 0; i < 4; ++i) CHECK_TRUE(e.step().frame == FrameCondition::Fresh);
  CHECK_TRUE(e.last().report.state == OutputState::Tracking);
  CHECK_EQUAL(0, rig.link.status_.health & kHealthCameraFault);  // cleared: recovered
}

// The work's own image check (the probe outline): a moved image is a camera
// or mount fault, latched in STATUS like a frozen one, and counted apart.
TEST(Executive, ImagesTheWorkFoundMovedAreCountedAndLatchedAsACameraFault) {
  Rig rig;
  rig.config.status_period_cycles = 4;
  Executive& e = rig.make();
  for (int i = 0; i < 4; ++i) CHECK_TRUE(e.step().report.state == OutputState::Tracking);
  CHECK_EQUAL(0, rig.link.status_.health & kHealthCameraFault);
  rig.work.image_moved_ = true;
  rig.work.integrity_ = aarvis::integrity::kFaultImage;
  for (int i = 0; i < 2; ++i) {
    const CycleRecord& r = e.step();
    CHECK_TRUE(r.frame == FrameCondition::Fresh);  // the executive's own checks pass it
    CHECK_FALSE(r.measurement.valid);
    CHECK_TRUE((r.report.integrity & aarvis::integrity::kFaultImage) != 0);
  }
  rig.work.image_moved_ = false;
  rig.work.integrity_ = 0;
  for (int i = 0; i < 2; ++i) (void)e.step();  // cycle 8: STATUS
  LONGS_EQUAL(2, e.counters().moved_images);
  LONGS_EQUAL(0, e.counters().frozen_frames);
  LONGS_EQUAL(0, e.counters().camera_faults);  // the driver said Ok every time
  CHECK_EQUAL(kHealthCameraFault, rig.link.status_.health & kHealthCameraFault);
  LONGS_EQUAL(0, rig.link.status_.dropped_frames);  // processed, not dropped
  for (int i = 0; i < 4; ++i) (void)e.step();
  CHECK_EQUAL(0, rig.link.status_.health & kHealthCameraFault);  // cleared: in place again
}

TEST(Executive, FrozenNeedsEnoughUnclippedSamplesAndCanBeSwitchedOff) {
  Rig rig;
  Executive& e = rig.make();
  CHECK_TRUE(e.step().frame == FrameCondition::Fresh);
  // A frame clipped but for one of its 64 pixels (12 of the 768 samples
  // live) proves nothing about a freeze: below frozen_min_samples.
  for (auto& p : rig.camera.pixels_) p = 255;
  rig.camera.pixels_[0] = 0;  // 1 after the fake's noise: dark, not bright
  rig.camera.pixels_[9] = 100;
  rig.camera.pixels_[18] = 100;
  CHECK_TRUE(e.step().frame == FrameCondition::Fresh);
  rig.camera.frozen_ = true;
  CHECK_TRUE(e.step().frame == FrameCondition::Fresh);
  Rig off;
  off.config.frozen_check = false;
  Executive& e2 = off.make();
  off.camera.frozen_ = true;
  for (int i = 0; i < 3; ++i) CHECK_TRUE(e2.step().frame == FrameCondition::Fresh);
  LONGS_EQUAL(0, e2.counters().frozen_frames);
}

TEST(Executive, SequenceGapsAreDroppedFramesAndARepeatIsStale) {
  Rig rig;
  rig.config.status_period_cycles = 3;
  Executive& e = rig.make();
  (void)e.step();
  rig.camera.skip_next_ = 4;  // 4 frames lost by the driver
  CHECK_TRUE(e.step().frame == FrameCondition::Fresh);
  rig.camera.repeat_next_ = true;
  CHECK_TRUE(e.step().frame == FrameCondition::Repeated);
  LONGS_EQUAL(4, rig.link.status_.dropped_frames);
  CHECK_EQUAL(kHealthStaleFrames, rig.link.status_.health & kHealthStaleFrames);
  LONGS_EQUAL(4, e.counters().sequence_gaps);
  LONGS_EQUAL(1, e.counters().repeated_frames);
}

TEST(Executive, StandbyAndTrackCommands) {
  Rig rig;
  Executive& e = rig.make();
  (void)e.step();
  LONGS_EQUAL(1, rig.work.calls_);
  rig.link.has_command_ = true;
  rig.link.command_ = Command::Standby;
  CHECK_TRUE(e.step().report.state == OutputState::Standby);
  LONGS_EQUAL(1, rig.work.calls_);
  rig.link.has_command_ = true;
  rig.link.command_ = Command::Track;
  CHECK_TRUE(e.step().report.state == OutputState::Tracking);
  LONGS_EQUAL(2, rig.work.calls_);
  LONGS_EQUAL(1, rig.work.resets_);
}

// Record-start / record-stop are handed on in the cycle's record (the app
// starts and stops the recorder on them) for that cycle only; the mode, the
// track and the vision work do not change.
TEST(Executive, RecordCommandsAreHandedOnForTheirCycleOnlyAndChangeNothingElse) {
  Rig rig;
  Executive& e = rig.make();
  CHECK_TRUE(e.step().record_command == RecordCommand::None);
  rig.link.has_command_ = true;
  rig.link.command_ = Command::RecordStart;
  const CycleRecord& r = e.step();
  CHECK_TRUE(r.record_command == RecordCommand::Start);
  CHECK_TRUE(r.report.state == OutputState::Tracking);
  CHECK_TRUE(e.mode() == Mode::Track);
  CHECK_TRUE(e.step().record_command == RecordCommand::None);  // not repeated
  rig.link.has_command_ = true;
  rig.link.command_ = Command::RecordStop;
  CHECK_TRUE(e.step().record_command == RecordCommand::Stop);
  LONGS_EQUAL(4, rig.work.calls_);
  LONGS_EQUAL(0, rig.work.resets_);
  LONGS_EQUAL(2, e.counters().record_commands);
  LONGS_EQUAL(2, e.counters().commands);
}

// ICD v2: the report carries the filter's velocity and its sigma while a
// filter runs, and a count of filter starts that changes when the estimate
// restarts (a reset command), not while it keeps running.
TEST(Executive, FilterStartsAndVelocityForDrogueVelAndTime) {
  Rig rig;
  Executive& e = rig.make();
  const CycleRecord& r1 = e.step();
  CHECK_TRUE(r1.report.filter_running);
  LONGS_EQUAL(1, r1.report.filter_starts);
  for (int i = 0; i < 5; ++i) (void)e.step();
  const PositionReport& r = e.step().report;
  LONGS_EQUAL(1, r.filter_starts);
  CHECK_TRUE(r.filtered_v_sigma_mps.minCoeff() > 0.0);
  CHECK_TRUE(r.filtered_v_sigma_mps.maxCoeff() < 2.0);  // converging from the initial 2 m/s
  CHECK_TRUE(r.filtered_v_mps.norm() < 0.5);             // the scripted drogue does not move
  rig.link.has_command_ = true;
  rig.link.command_ = Command::Reset;
  (void)e.step();
  const PositionReport& after = e.step().report;
  LONGS_EQUAL(2, after.filter_starts);
  LONGS_EQUAL(2, e.counters().filter_starts);
}

TEST(Executive, StatusIsPublishedEveryNthCycleWithTheCounters) {
  Rig rig;
  rig.config.status_period_cycles = 12;
  rig.work.slow_cycle_ = 30;
  rig.work.slow_ns_ = 20'000'000;
  Executive& e = rig.make();
  for (int i = 0; i < 60; ++i) (void)e.step();
  LONGS_EQUAL(60, rig.link.positions_);
  LONGS_EQUAL(5, rig.link.statuses_);
  LONGS_EQUAL(60, rig.link.status_.cycles);
  LONGS_EQUAL(1, rig.link.status_.cycle_overruns);
  LONGS_EQUAL(1, rig.link.status_.skipped_periods);
}

TEST(Executive, CyclesAllocateNothing) {
  Rig rig;
  rig.work.slow_cycle_ = 50;
  rig.work.slow_ns_ = 30'000'000;
  Executive& e = rig.make();
  aarvis::test::AllocGuard g;
  for (int i = 0; i < 1000; ++i) (void)e.step();
  LONGS_EQUAL(0, g.allocations());
}

TEST_GROUP(ExecutiveWatchdog){};

TEST(ExecutiveWatchdog, KickedOncePerCompletedCycleAtItsEndAfterThePublish) {
  Rig rig;
  RecordingHealth health(rig.clock, rig.link);
  rig.health = &health;
  Executive& e = rig.make();
  LONGS_EQUAL(0, health.kicks_);  // start() does not kick
  for (int i = 1; i <= 100; ++i) {
    const CycleRecord& r = e.step();
    LONGS_EQUAL(i, health.kicks_);
    // At the end of the cycle: after its DROGUE_POS, at the cycle's end time.
    LONGS_EQUAL(i, health.positions_at_kick_[i - 1]);
    CHECK_EQUAL(r.end_ns, health.kick_ns_[i - 1]);
    CHECK_TRUE(health.kick_ns_[i - 1] > r.deadline_ns);
    if (i > 1) CHECK_EQUAL(kP, health.kick_ns_[i - 1] - health.kick_ns_[i - 2]);
  }
  LONGS_EQUAL(static_cast<long>(e.counters().cycles), health.kicks_);
  LONGS_EQUAL(100, health.healthy_calls_);  // set_healthy once per cycle, after the kick
  // Standby still runs cycles (no vision work): the loop is alive, it kicks.
  e.set_mode(Mode::Standby);
  for (int i = 0; i < 5; ++i) (void)e.step();
  LONGS_EQUAL(105, health.kicks_);
  LONGS_EQUAL(kP, health.max_gap_ns());
}

TEST(ExecutiveWatchdog, AStalledCycleStopsTheKicksLongerThanAThreePeriodWatchdog) {
  constexpr std::int64_t kWatchdogNs = 3 * kP;
  Rig rig;
  RecordingHealth health(rig.clock, rig.link);
  rig.health = &health;
  rig.work.slow_cycle_ = 50;  // detect_or_track of cycle 50 hangs for 5 periods
  rig.work.slow_ns_ = 5 * kP;
  Executive& e = rig.make();
  std::int64_t stall_end_ns = 0;
  for (int i = 1; i <= 100; ++i) {
    const CycleRecord& r = e.step();
    if (i == 50) {
      CHECK_TRUE(r.overran);
      LONGS_EQUAL(5, r.skipped);
      stall_end_ns = r.end_ns;
    }
    LONGS_EQUAL(i, health.kicks_);  // one kick per completed cycle, none per skipped period
  }
  // Kick 49 ends cycle 49; kick 50 comes only when the stalled cycle 50 ends.
  const std::int64_t before = health.kick_ns_[48];
  const std::int64_t after = health.kick_ns_[49];
  CHECK_EQUAL(stall_end_ns, after);
  CHECK_EQUAL(6 * kP, after - before);  // the normal period plus the 5-period stall
  CHECK_TRUE(after - before > kWatchdogNs);
  // Nothing kicked in between, and the watchdog would fire exactly once.
  LONGS_EQUAL(1, health.gaps_over(kWatchdogNs));
  CHECK_EQUAL(6 * kP, health.max_gap_ns());
  // Kicks resume at the period after the stall.
  for (int i = 50; i < 100; ++i) CHECK_EQUAL(kP, health.kick_ns_[i] - health.kick_ns_[i - 1]);
  LONGS_EQUAL(5, e.counters().skipped_periods);
}

TEST(ExecutiveWatchdog, AOnePeriodOverrunStaysInsideAThreePeriodWatchdog) {
  Rig rig;
  RecordingHealth health(rig.clock, rig.link);
  rig.health = &health;
  rig.work.slow_cycle_ = 20;
  rig.work.slow_ns_ = kP;  // overruns by one period: one skipped boundary
  Executive& e = rig.make();
  for (int i = 0; i < 40; ++i) (void)e.step();
  LONGS_EQUAL(1, e.counters().cycle_overruns);
  LONGS_EQUAL(40, health.kicks_);
  CHECK_EQUAL(2 * kP, health.max_gap_ns());
  LONGS_EQUAL(0, health.gaps_over(3 * kP));
}

TEST(ExecutiveWatchdog, HealthyFollowsTheCameraStatusAndFaultCyclesStillKick) {
  Rig rig;
  rig.config.frame_width = 8;
  rig.config.frame_height = 8;
  RecordingHealth health(rig.clock, rig.link);
  rig.health = &health;
  Executive& e = rig.make();
  for (int i = 0; i < 3; ++i) (void)e.step();  // kicks 1-3: camera Ok
  rig.camera.fail_next_ = 2;                   // kicks 4-5: Timeout
  (void)e.step();
  (void)e.step();
  rig.camera.width_next_ = 4;  // kick 6: the executive refuses it as WrongFormat
  CHECK_TRUE(e.step().camera == aarvis::hal::CameraStatus::WrongFormat);
  for (auto& p : rig.camera.pixels_) p = 0;  // kick 7: black, Unusable, camera Ok
  CHECK_TRUE(e.step().frame == FrameCondition::Unusable);
  for (auto& p : rig.camera.pixels_) p = 100;
  (void)e.step();  // kick 8: Ok again
  LONGS_EQUAL(8, health.kicks_);
  LONGS_EQUAL(8, health.healthy_calls_);
  const bool expected[8] = {true, true, true, false, false, false, true, true};
  for (int i = 0; i < 8; ++i) CHECK_EQUAL(expected[i], health.healthy_after_kick_[i]);
}
