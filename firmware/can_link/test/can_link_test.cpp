// CanLink on a fake hal::CanBus: what goes on the bus is decoded with
// firmware/icd and compared with what the executive reported; COMMAND frames
// are injected and checked against the ICD's acceptance rules (docs/icd.md).
// Requirement ids (CANLINK-nnn) are those of README.md.
#include <cstdint>

#include "aarvis/can_link/can_link.hpp"
#include "aarvis/icd/e2e.hpp"
#include "aarvis/icd/messages.hpp"
#include "alloc_guard.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;
using can_link::CanLink;
using can_link::CanLinkConfig;

namespace {

// Captures every frame sent (up to kCapacity; sends beyond are still counted),
// refuses the next `refuse_next` sends with `refuse_result`, and hands out
// the injected frames in order.
class FakeCanBus final : public hal::CanBus {
 public:
  static constexpr int kCapacity = 512;

  hal::CanTxResult send(const hal::CanFrame& frame) noexcept override {
    ++send_calls;
    if (refuse_next > 0) {
      --refuse_next;
      return refuse_result;
    }
    if (sent_count < kCapacity) sent[sent_count] = frame;
    ++sent_count;
    return hal::CanTxResult::Sent;
  }
  bool receive(hal::CanFrame& out) noexcept override {
    if (rx_head >= rx_count) return false;
    out = rx[rx_head++];
    return true;
  }
  hal::CanStatus status() const noexcept override { return bus_status; }

  void inject(const hal::CanFrame& f) noexcept {
    if (rx_count < kCapacity) rx[rx_count++] = f;
  }
  // The last frame sent with this CAN ID (fails the test if there is none).
  const hal::CanFrame& last(std::uint32_t id) const {
    for (int i = (sent_count < kCapacity ? sent_count : kCapacity) - 1; i >= 0; --i) {
      if (sent[i].id == id) return sent[i];
    }
    FAIL("no frame with that ID was sent");
    return sent[0];
  }

  hal::CanFrame sent[kCapacity];
  int sent_count = 0;
  int send_calls = 0;
  int refuse_next = 0;
  hal::CanTxResult refuse_result = hal::CanTxResult::QueueFull;
  hal::CanFrame rx[kCapacity];
  int rx_count = 0;
  int rx_head = 0;
  hal::CanStatus bus_status;
};

const icd::IdMap kIds{icd::kDefaultBaseId};

std::uint32_t id_of(icd::MessageType t) { return kIds.id(t); }

executive::PositionReport tracking_report() {
  executive::PositionReport r;
  r.state = executive::OutputState::Tracking;
  r.send_ns = 5'000'000'000LL;
  r.latency_ns = 12'340'000;  // 12.34 ms
  r.latency_valid = true;
  r.raw_valid = true;
  r.raw_state = executive::VisionState::Tracking;
  r.raw_m << 0.5, -0.25, 4.0;
  r.filtered_valid = true;
  r.filtered_m << 1.234, -0.5, 3.75;
  r.filtered_sigma_m << 0.01, 0.02, 0.125;
  r.filtered_pl_m << 0.1234, 0.04, 0.6;
  r.integrity = 1U << 8;  // rim unmonitored (information only)
  r.criteria.mae = 20.5;
  r.criteria.jump_xy_px = 1.5;
  r.criteria.jump_width_px = 0.5;
  r.criteria.inside_percent = 87.5;
  return r;
}

hal::CanFrame command(icd::Command c, std::uint8_t counter, const icd::IdMap& ids = kIds) {
  hal::CanFrame f;
  icd::encode(c, counter, ids, f);
  return f;
}

icd::DrogueCriteria criteria_sent(const FakeCanBus& bus) {
  icd::DrogueCriteria c;
  CHECK(icd::decode(bus.last(id_of(icd::MessageType::DrogueCriteria)), c) == icd::DecodeStatus::Ok);
  return c;
}

icd::StatusA status_a_sent(const FakeCanBus& bus) {
  icd::StatusA a;
  CHECK(icd::decode(bus.last(id_of(icd::MessageType::StatusA)), a) == icd::DecodeStatus::Ok);
  return a;
}

icd::StatusB status_b_sent(const FakeCanBus& bus) {
  icd::StatusB b;
  CHECK(icd::decode(bus.last(id_of(icd::MessageType::StatusB)), b) == icd::DecodeStatus::Ok);
  return b;
}

}  // namespace

// ---- CANLINK-001: the four DROGUE frames of a cycle ---------------------------

TEST_GROUP(CanLinkPosition) {
  FakeCanBus bus;
  CanLinkConfig config;
};

// CANLINK-001: DROGUE_POS, DROGUE_QUALITY, DROGUE_CRITERIA, DROGUE_RAW,
// DROGUE_INTEGRITY, in this order at base + 0..3 and base + 8, stamped with
// the report's send time, decode to the reported values (quantised as the
// ICD says: a protection level rounded up).
TEST(CanLinkPosition, FiveFramesDecodeToTheReport_CANLINK_001) {
  CanLink link(config, bus);
  const executive::PositionReport r = tracking_report();
  link.publish_position(r);

  LONGS_EQUAL(7, bus.sent_count);  // POS, QUALITY, CRITERIA, RAW, INTEGRITY, VEL, TIME
  const std::uint32_t offsets[5] = {0, 1, 2, 3, 8};
  for (int i = 0; i < 5; ++i) {
    LONGS_EQUAL(icd::kDefaultBaseId + offsets[i], bus.sent[i].id);
    CHECK_FALSE(bus.sent[i].extended);
    LONGS_EQUAL(8, bus.sent[i].dlc);
    CHECK_EQUAL(r.send_ns, bus.sent[i].timestamp_ns);
  }

  icd::DroguePos pos;
  CHECK(icd::decode(bus.sent[0], pos) == icd::DecodeStatus::Ok);
  DOUBLES_EQUAL(icd::quantize_position_m(1.234), pos.x_m, 0.0);
  DOUBLES_EQUAL(icd::quantize_position_m(-0.5), pos.y_m, 0.0);
  DOUBLES_EQUAL(icd::quantize_position_m(3.75), pos.z_m, 0.0);
  CHECK(pos.state == icd::TrackState::Tracking);
  CHECK_TRUE(pos.valid);

  icd::DrogueQuality q;
  CHECK(icd::decode(bus.sent[1], q) == icd::DecodeStatus::Ok);
  DOUBLES_EQUAL(0.010, q.sigma_x_m, 1e-12);
  DOUBLES_EQUAL(0.020, q.sigma_y_m, 1e-12);
  DOUBLES_EQUAL(0.125, q.sigma_z_m, 1e-12);

  icd::DrogueCriteria c;
  CHECK(icd::decode(bus.sent[2], c) == icd::DecodeStatus::Ok);
  DOUBLES_EQUAL(20.5, c.mae_coarse, 1e-12);
  DOUBLES_EQUAL(1.5, c.roi_jump_xy_px, 1e-12);
  DOUBLES_EQUAL(0.5, c.roi_jump_w_px, 1e-12);
  DOUBLES_EQUAL(87.5, c.in_image_pct, 1e-12);
  DOUBLES_EQUAL(12.34, c.latency_ms, 1e-9);
  CHECK_FALSE(c.fired_mae);
  CHECK_FALSE(c.fired_jump);
  CHECK_FALSE(c.fired_in_image);

  icd::DrogueRaw raw;
  CHECK(icd::decode(bus.sent[3], raw) == icd::DecodeStatus::Ok);
  CHECK_TRUE(raw.valid);
  CHECK(raw.source == icd::RawSource::Tracker);
  DOUBLES_EQUAL(0.5, raw.x_m, 1e-12);
  DOUBLES_EQUAL(-0.25, raw.y_m, 1e-12);
  DOUBLES_EQUAL(4.0, raw.z_m, 1e-12);

  icd::DrogueIntegrity in;
  CHECK(icd::decode(bus.sent[4], in) == icd::DecodeStatus::Ok);
  DOUBLES_EQUAL(0.13, in.pl_x_m, 1e-12);  // 12.34 cm up to 13 cm
  DOUBLES_EQUAL(0.04, in.pl_y_m, 1e-12);
  DOUBLES_EQUAL(0.60, in.pl_z_m, 1e-12);
  LONGS_EQUAL(1U << 8, in.reasons);

  const executive::LinkCounters lc = link.counters();
  LONGS_EQUAL(7, lc.sent);
  LONGS_EQUAL(0, lc.send_failures);
}

// CANLINK-001: every output state maps to the ICD's state; an invalid raw
// measurement goes out as invalid, source none, position zero; a detector
// measurement is marked as such.
TEST(CanLinkPosition, StatesAndRawSource_CANLINK_001) {
  CanLink link(config, bus);
  const executive::OutputState states[] = {
      executive::OutputState::Standby, executive::OutputState::Detecting,
      executive::OutputState::Tracking, executive::OutputState::Coasting,
      executive::OutputState::Lost};
  const icd::TrackState expected[] = {icd::TrackState::Standby, icd::TrackState::Detecting,
                                      icd::TrackState::Tracking, icd::TrackState::Coasting,
                                      icd::TrackState::Lost};
  for (int i = 0; i < 5; ++i) {
    CHECK(can_link::to_icd(states[i]) == expected[i]);
    executive::PositionReport r = tracking_report();
    r.state = states[i];
    r.filtered_valid = i == 2 || i == 3;
    link.publish_position(r);
    icd::DroguePos pos;
    CHECK(icd::decode(bus.last(id_of(icd::MessageType::DroguePos)), pos) == icd::DecodeStatus::Ok);
    CHECK(pos.state == expected[i]);
    CHECK_EQUAL(i == 2 || i == 3, pos.valid);
  }

  executive::PositionReport r = tracking_report();
  r.raw_valid = false;  // raw_m still holds numbers: they must not go out
  link.publish_position(r);
  icd::DrogueRaw raw;
  CHECK(icd::decode(bus.last(id_of(icd::MessageType::DrogueRaw)), raw) == icd::DecodeStatus::Ok);
  CHECK_FALSE(raw.valid);
  CHECK(raw.source == icd::RawSource::None);
  DOUBLES_EQUAL(0.0, raw.x_m, 0.0);
  DOUBLES_EQUAL(0.0, raw.z_m, 0.0);

  r.raw_valid = true;
  r.raw_state = executive::VisionState::Detecting;
  link.publish_position(r);
  CHECK(icd::decode(bus.last(id_of(icd::MessageType::DrogueRaw)), raw) == icd::DecodeStatus::Ok);
  CHECK_TRUE(raw.valid);
  CHECK(raw.source == icd::RawSource::Detector);
}

// ---- CANLINK-002: the criteria's fired bits -----------------------------------

TEST_GROUP(CanLinkFired) {
  FakeCanBus bus;
  CanLinkConfig config;
  void setup() override {
    // Not the defaults: the bits must follow the configured thresholds.
    config.thr_a = 40.0;
    config.thr_b_xy_px = 6.0;
    config.thr_b_width_px = 4.0;
    config.thr_c_percent = 20.0;
  }
};

// CANLINK-002: fired_mae = MAE > thrA (strictly).
TEST(CanLinkFired, MaeAboveThrA_CANLINK_002) {
  CanLink link(config, bus);
  executive::PositionReport r = tracking_report();
  r.criteria.mae = 40.0;
  link.publish_position(r);
  CHECK_FALSE(criteria_sent(bus).fired_mae);
  r.criteria.mae = 40.5;
  link.publish_position(r);
  const icd::DrogueCriteria c = criteria_sent(bus);
  CHECK_TRUE(c.fired_mae);
  CHECK_FALSE(c.fired_jump);
  CHECK_FALSE(c.fired_in_image);
}

// CANLINK-002: fired_jump = x/y jump > thrB x/y, or width jump > thrB width.
TEST(CanLinkFired, JumpAboveThrB_CANLINK_002) {
  CanLink link(config, bus);
  executive::PositionReport r = tracking_report();
  r.criteria.jump_xy_px = 6.0;
  r.criteria.jump_width_px = 4.0;
  link.publish_position(r);
  CHECK_FALSE(criteria_sent(bus).fired_jump);
  r.criteria.jump_xy_px = 6.5;
  link.publish_position(r);
  CHECK_TRUE(criteria_sent(bus).fired_jump);
  r.criteria.jump_xy_px = 1.0;
  r.criteria.jump_width_px = 4.5;
  link.publish_position(r);
  const icd::DrogueCriteria c = criteria_sent(bus);
  CHECK_TRUE(c.fired_jump);
  CHECK_FALSE(c.fired_mae);
}

// CANLINK-002: fired_in_image = vision state tracking and in-image share <
// thrC; while detecting it never fires.
TEST(CanLinkFired, InImageBelowThrCWhileTracking_CANLINK_002) {
  CanLink link(config, bus);
  executive::PositionReport r = tracking_report();
  r.criteria.inside_percent = 20.0;
  link.publish_position(r);
  CHECK_FALSE(criteria_sent(bus).fired_in_image);
  r.criteria.inside_percent = 19.5;
  link.publish_position(r);
  CHECK_TRUE(criteria_sent(bus).fired_in_image);
  r.raw_state = executive::VisionState::Detecting;
  link.publish_position(r);
  CHECK_FALSE(criteria_sent(bus).fired_in_image);
}

// CANLINK-002 (README, "fired bits"): on the cycle a detection hands over to
// the tracker the pipeline reports state tracking with criteria all zero, so
// the in-image bit is set (0 % < thrC) although no tracker step ran; the
// tracker's TrackResult::fired says nothing about that frame. Kept as it
// is (the architecture step changed no behaviour); this test pins it.
TEST(CanLinkFired, DetectionHandOverSetsInImageBit_CANLINK_002) {
  CanLink link(config, bus);
  executive::PositionReport r = tracking_report();
  r.raw_state = executive::VisionState::Tracking;
  r.criteria = executive::TrackCriteria{};
  link.publish_position(r);
  const icd::DrogueCriteria c = criteria_sent(bus);
  CHECK_TRUE(c.fired_in_image);
  CHECK_FALSE(c.fired_mae);
  CHECK_FALSE(c.fired_jump);
}

// ---- CANLINK-003: STATUS_A/B/C --------------------------------------------------

TEST_GROUP(CanLinkStatus) {
  FakeCanBus bus;
  CanLinkConfig config;
};

// CANLINK-003: STATUS_A, STATUS_B, STATUS_C in this order at base + 4..6 carry
// the executive's status and the link's own counters.
TEST(CanLinkStatus, ThreeFramesDecodeToTheStatus_CANLINK_003) {
  config.version[0] = 1;
  config.version[1] = 2;
  config.version[2] = 3;
  CanLink link(config, bus);
  executive::StatusReport s;
  s.health = executive::kHealthCameraFault | executive::kHealthStaleFrames |
             executive::kHealthCycleOverrun | executive::kHealthCoasting;
  s.late_wakeups = 2;
  s.budget_overruns = 3;
  s.skipped_periods = 4;
  s.stale_frames = 5;
  s.dropped_frames = 6;
  s.max_cycle_ns = 12'300'000;
  s.uptime_ns = 3'700'000'000LL;
  link.publish_status(s);

  LONGS_EQUAL(4, bus.sent_count);  // STATUS_A, B, C, NODE_STATUS
  for (int i = 0; i < 3; ++i) {
    LONGS_EQUAL(icd::kDefaultBaseId + 4U + static_cast<std::uint32_t>(i), bus.sent[i].id);
  }
  icd::StatusA a;
  CHECK(icd::decode(bus.sent[0], a) == icd::DecodeStatus::Ok);
  CHECK_TRUE(a.tracking_enabled);
  LONGS_EQUAL(icd::health::kCameraFault | icd::health::kFrameStale | icd::health::kCycleOverrun,
              a.health);
  LONGS_EQUAL(2 + 3 + 4, a.timing_slips);
  LONGS_EQUAL(5 + 6, a.dropped_frames);
  DOUBLES_EQUAL(12.3, a.cycle_time_max_ms, 1e-9);

  icd::StatusB b;
  CHECK(icd::decode(bus.sent[1], b) == icd::DecodeStatus::Ok);
  LONGS_EQUAL(0, b.can_errors);
  LONGS_EQUAL(0, b.commands_accepted);
  LONGS_EQUAL(0, b.commands_rejected);

  icd::StatusC c;
  CHECK(icd::decode(bus.sent[2], c) == icd::DecodeStatus::Ok);
  LONGS_EQUAL(1, c.version_major);
  LONGS_EQUAL(2, c.version_minor);
  LONGS_EQUAL(3, c.version_patch);
  LONGS_EQUAL(3, c.uptime_s);
}

// Issue 21: the two timing flags go to their own STATUS_A bits, and the
// counter is the executive's timing_slips() (one definition).
TEST(CanLinkStatus, TimingSlipAndCycleOverrunAreSeparateBits_CANLINK_003) {
  CanLink link(config, bus);
  executive::StatusReport s;
  s.health = executive::kHealthTimingSlip;
  s.late_wakeups = 1;
  link.publish_status(s);
  icd::StatusA a;
  CHECK(icd::decode(bus.sent[0], a) == icd::DecodeStatus::Ok);
  LONGS_EQUAL(icd::health::kTimingSlip, a.health);
  LONGS_EQUAL(1, a.timing_slips);
  LONGS_EQUAL(0x40, bus.sent[0].data[2]);  // bit 22: TimingSlip
  s.health = executive::kHealthCycleOverrun;
  s.skipped_periods = 2;
  link.publish_status(s);
  CHECK(icd::decode(bus.sent[4], a) == icd::DecodeStatus::Ok);
  LONGS_EQUAL(icd::health::kCycleOverrun, a.health);
  LONGS_EQUAL(0x04, bus.sent[4].data[2]);  // bit 18: CycleOverrun
  LONGS_EQUAL(3, a.timing_slips);
}

// Issue 21: a cycle without a processed camera frame sends Latency "no
// frame" (raw 0xFFFF), never 0 ms.
TEST(CanLinkPosition, NoFrameLatencyIsSentAsNoFrame_CANLINK_001) {
  CanLink link(config, bus);
  executive::PositionReport r = tracking_report();
  r.latency_ns = 0;
  r.latency_valid = false;
  link.publish_position(r);
  const hal::CanFrame& f = bus.last(id_of(icd::MessageType::DrogueCriteria));
  LONGS_EQUAL(0xFF, f.data[6]);
  LONGS_EQUAL(0xFF, f.data[7]);
  icd::DrogueCriteria c;
  CHECK(icd::decode(f, c) == icd::DecodeStatus::Ok);
  CHECK_FALSE(c.latency_valid);
}

// ICD v2: DROGUE_VEL carries the filter's velocity and sigma, DROGUE_TIME
// the estimate's instant (aarvis's clock before any TIME_SYNC), the filter
// starts and the mode, with the cycle's counter.
TEST(CanLinkPosition, VelocityAndTimeFrames_ICD2) {
  CanLink link(config, bus);
  executive::PositionReport r = tracking_report();
  r.filter_running = true;
  r.filtered_v_mps << 0.5, -1.234, 20.0;  // z saturates at 10.23 m/s
  r.filtered_v_sigma_mps << 0.05, 0.011, 3.0;
  r.filter_starts = 259;  // mod 256 = 3
  link.publish_position(r);
  LONGS_EQUAL(icd::kDefaultBaseId + 9, bus.sent[5].id);
  LONGS_EQUAL(icd::kDefaultBaseId + 10, bus.sent[6].id);
  icd::DrogueVel v;
  CHECK(icd::decode(bus.sent[5], v) == icd::DecodeStatus::Ok);
  CHECK(v.valid);
  DOUBLES_EQUAL(0.5, v.vx_mps, 1e-12);
  DOUBLES_EQUAL(-1.23, v.vy_mps, 1e-12);
  DOUBLES_EQUAL(10.23, v.vz_mps, 1e-12);
  DOUBLES_EQUAL(0.06, v.sigma_vx_mps, 1e-12);  // rounded up to 0.02 m/s steps
  DOUBLES_EQUAL(0.02, v.sigma_vy_mps, 1e-12);
  CHECK(v.sigma_vz_mps > 1e300);  // 1.26 m/s or more: none
  icd::DrogueTime t;
  CHECK(icd::decode(bus.sent[6], t) == icd::DecodeStatus::Ok);
  CHECK(t.sync == icd::TimeSyncState::None);
  LONGS_EQUAL(static_cast<long>((r.send_ns / 1000) & 0xFFFFFFFF), static_cast<long>(t.sample_time_us));
  LONGS_EQUAL(3, t.filter_resets);
  CHECK(t.mode == icd::EstimateMode::Estimate);
  LONGS_EQUAL(2, t.icd_version);
  LONGS_EQUAL(icd::e2e_counter(bus.sent[0]), icd::e2e_counter(bus.sent[6]));
}

// ICD v2 time sync: two TIME_SYNC frames in sequence give the offset; the
// sample time is then on the FC's clock; after the sync timeout, holdover.
TEST(CanLinkPosition, TimeSyncPutsTheSampleTimeOnTheFcClock_ICD2) {
  CanLink link(config, bus);
  auto sync = [&](std::uint64_t prev_tx_us, std::uint8_t ctr, std::int64_t rx_local_ns) {
    icd::TimeSync ts;
    ts.previous_tx_time_us = prev_tx_us;
    hal::CanFrame f;
    icd::encode(ts, ctr, kIds, f);
    f.timestamp_ns = rx_local_ns;
    bus.inject(f);
  };
  // The FC sent frame 0 at its 1'000'000'000 us; aarvis received it at local
  // 5.0 s + 200 us of bus/driver delay that the FC's stamp does not see.
  sync(0, 0, 5'000'200'000LL);
  sync(1'000'000'000ULL, 1, 6'000'200'000LL);
  executive::Command out{};
  CHECK_FALSE(link.poll_command(out));
  LONGS_EQUAL(2, link.time_sync_counters().accepted);
  LONGS_EQUAL(1, link.time_sync_counters().updates);
  std::int64_t fc = 0;
  CHECK(link.fc_time_ns(5'000'200'000LL, fc));
  CHECK_EQUAL(1'000'000'000'000LL, fc);
  executive::PositionReport r = tracking_report();
  r.send_ns = 6'500'200'000LL;
  link.publish_position(r);
  icd::DrogueTime t;
  CHECK(icd::decode(bus.last(id_of(icd::MessageType::DrogueTime)), t) == icd::DecodeStatus::Ok);
  CHECK(t.sync == icd::TimeSyncState::Synced);
  // 1.5 s after frame 0 on the FC's clock: 1'001'500'000 us mod 2^32.
  LONGS_EQUAL(1'001'500'000L, static_cast<long>(t.sample_time_us));
  r.send_ns = 6'000'200'000LL + 3'000'000'001LL;  // the last update is older than 3 s
  link.publish_position(r);
  CHECK(icd::decode(bus.last(id_of(icd::MessageType::DrogueTime)), t) == icd::DecodeStatus::Ok);
  CHECK(t.sync == icd::TimeSyncState::Holdover);
  // A frame after a lost one (counter + 2) does not pair: no update; a corrupt one is refused.
  sync(1'003'000'000ULL, 3, 9'000'200'000LL);
  hal::CanFrame bad;
  icd::TimeSync ts;
  icd::encode(ts, 4, kIds, bad);
  bad.data[4] ^= 1U;
  bus.inject(bad);
  CHECK_FALSE(link.poll_command(out));
  LONGS_EQUAL(1, link.time_sync_counters().updates);
  LONGS_EQUAL(1, link.time_sync_counters().rejected);
  // 5 carries the transmit time of the refused 4: no pair across it; 6 then
  // follows 5, but 1.2 s later: not used.
  sync(1'004'000'000ULL, 5, 9'100'200'000LL);
  sync(1'005'000'000ULL, 6, 10'300'200'000LL);
  CHECK_FALSE(link.poll_command(out));
  LONGS_EQUAL(1, link.time_sync_counters().updates);
  sync(1'006'000'000ULL, 7, 11'300'200'000LL);  // 1.0 s after 6: pairs
  CHECK_FALSE(link.poll_command(out));
  LONGS_EQUAL(2, link.time_sync_counters().updates);
  CHECK(link.fc_time_ns(10'300'200'000LL, fc));
  CHECK_EQUAL(1'006'000'000'000LL, fc);  // 7 says: 6 was sent at 1'006'000'000 us
  // The summary's spread of the offsets: 1e12 - 5.0002e9 ns, then 1.006e12 - 10.3002e9 ns.
  CHECK_EQUAL(994'999'800'000LL, link.time_sync_counters().offset_min_ns);
  CHECK_EQUAL(995'699'800'000LL, link.time_sync_counters().offset_max_ns);
}

// ICD v2 NODE_STATUS: health word from the interval's faults, node id, mode.
TEST(CanLinkStatus, NodeStatusHealthWord_ICD2) {
  config.node_id = 42;
  CanLink link(config, bus);
  executive::StatusReport s;
  s.uptime_ns = 7'900'000'000LL;
  link.publish_status(s);
  icd::NodeStatus n;
  CHECK(icd::decode(bus.sent[3], n) == icd::DecodeStatus::Ok);
  LONGS_EQUAL(icd::kDefaultBaseId + 11, bus.sent[3].id);
  CHECK(n.health == icd::NodeHealth::Ok);
  CHECK(n.mode == icd::NodeMode::Operational);
  LONGS_EQUAL(42, n.node_id);
  LONGS_EQUAL(7, n.uptime_s);
  CHECK(can_link::node_health(executive::kHealthTimingSlip, false) == icd::NodeHealth::Warning);
  CHECK(can_link::node_health(executive::kHealthStaleFrames, false) == icd::NodeHealth::Warning);
  CHECK(can_link::node_health(executive::kHealthCycleOverrun, false) == icd::NodeHealth::Error);
  CHECK(can_link::node_health(0, true) == icd::NodeHealth::Error);
  CHECK(can_link::node_health(executive::kHealthCameraFault | executive::kHealthTimingSlip, false) ==
        icd::NodeHealth::Critical);
  s.health = executive::kHealthStandby;
  link.publish_status(s);
  CHECK(icd::decode(bus.sent[7], n) == icd::DecodeStatus::Ok);
  CHECK(n.mode == icd::NodeMode::Maintenance);
}

// CANLINK-003: standby (executive health bit) is TrackingEnabled = 0.
TEST(CanLinkStatus, StandbyClearsTrackingEnabled_CANLINK_003) {
  CanLink link(config, bus);
  executive::StatusReport s;
  s.health = executive::kHealthStandby;
  link.publish_status(s);
  const icd::StatusA a = status_a_sent(bus);
  CHECK_FALSE(a.tracking_enabled);
  LONGS_EQUAL(0, a.health);
}

// ---- CANLINK-004: E2E protection and alive counters -------------------------------

TEST_GROUP(CanLinkE2e) {
  FakeCanBus bus;
  CanLinkConfig config;
};

// CANLINK-004: every frame passes the receiver's E2E check of its own message
// (CRC with its data ID, counter +1 per transmission of that message, mod 16),
// over more than one counter wrap, positions and status interleaved.
TEST(CanLinkE2e, EveryFramePassesTheReceiverCheck_CANLINK_004) {
  CanLink link(config, bus);
  icd::E2eChecker checkers[icd::kMessageCount];
  for (std::uint8_t m = 0; m < icd::kMessageCount; ++m) {
    checkers[m] = icd::E2eChecker(icd::kDataIds[m], 0, 0);
  }
  constexpr int kCycles = 40;
  int next = 0;
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    link.publish_position(tracking_report());
    if (cycle % 3 == 0) link.publish_status(executive::StatusReport{});
    for (; next < bus.sent_count; ++next) {
      icd::MessageType type{};
      CHECK_TRUE(kIds.lookup(bus.sent[next].id, type));
      const icd::E2eResult res = checkers[static_cast<int>(type)].check(bus.sent[next]);
      CHECK_TEXT(res.status == icd::E2eStatus::Ok, icd::to_string(res.status));
    }
  }
  LONGS_EQUAL(kCycles, checkers[0].counters().accepted);
  LONGS_EQUAL(14, checkers[static_cast<int>(icd::MessageType::StatusC)].counters().accepted);
  // The counter of the last DROGUE_POS: 40 transmissions from 0 -> 39 mod 16.
  LONGS_EQUAL(39 % 16, icd::e2e_counter(bus.last(id_of(icd::MessageType::DroguePos))));
  LONGS_EQUAL(13 % 16, icd::e2e_counter(bus.last(id_of(icd::MessageType::StatusB))));
}

// ---- CANLINK-005 / 006: COMMAND frames ------------------------------------------

TEST_GROUP(CanLinkCommand) {
  FakeCanBus bus;
  CanLinkConfig config;
};

// CANLINK-005: valid COMMAND frames are handed to the executive, one per poll,
// and counted as accepted (LinkCounters and STATUS_B).
TEST(CanLinkCommand, ValidCommandsAreAccepted_CANLINK_005) {
  CanLink link(config, bus);
  executive::Command out = executive::Command::Reset;
  CHECK_FALSE(link.poll_command(out));  // nothing waiting
  bus.inject(command(icd::Command::Standby, 1));
  bus.inject(command(icd::Command::Track, 2));
  bus.inject(command(icd::Command::Reset, 3));
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::Standby);
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::Track);
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::Reset);
  CHECK_FALSE(link.poll_command(out));

  LONGS_EQUAL(3, link.counters().commands_accepted);
  LONGS_EQUAL(0, link.counters().commands_rejected);
  link.publish_status(executive::StatusReport{});
  LONGS_EQUAL(3, status_b_sent(bus).commands_accepted);
  LONGS_EQUAL(0, status_a_sent(bus).health & icd::health::kCommandReject);
}

// CANLINK-006: a COMMAND with a bad CRC, a repeated or old counter, another
// message's data ID, an unknown code or the wrong length is never acted on
// and is counted; a later valid command is still accepted.
TEST(CanLinkCommand, InvalidCommandsAreRejectedAndCounted_CANLINK_006) {
  CanLink link(config, bus);
  executive::Command out = executive::Command::Reset;
  bus.inject(command(icd::Command::Standby, 1));  // accepted: the counter reference
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::Standby);

  hal::CanFrame bad_crc = command(icd::Command::Track, 2);
  bad_crc.data[0] ^= 0x01U;
  bus.inject(bad_crc);
  bus.inject(command(icd::Command::Track, 1));   // repeated counter
  bus.inject(command(icd::Command::Track, 12));  // 11 ahead: an old frame
  hal::CanFrame other_id = command(icd::Command::Track, 2);
  icd::e2e_protect(other_id, icd::data_id(icd::MessageType::StatusA), 2);
  bus.inject(other_id);
  hal::CanFrame bad_value = command(icd::Command::Track, 2);
  bad_value.data[2] = 9;
  icd::e2e_protect(bad_value, icd::data_id(icd::MessageType::Command), 2);
  bus.inject(bad_value);
  hal::CanFrame short_frame = command(icd::Command::Track, 2);
  short_frame.dlc = 7;
  bus.inject(short_frame);
  out = executive::Command::Standby;
  CHECK_FALSE(link.poll_command(out));  // six frames, none valid
  CHECK(out == executive::Command::Standby);

  const icd::CommandCounters& cc = link.command_counters();
  LONGS_EQUAL(1, cc.bad_crc);
  LONGS_EQUAL(2, cc.bad_counter);
  LONGS_EQUAL(1, cc.wrong_data_id);
  LONGS_EQUAL(1, cc.bad_value);
  LONGS_EQUAL(1, cc.wrong_length);
  LONGS_EQUAL(6, link.counters().commands_rejected);
  LONGS_EQUAL(1, link.counters().commands_accepted);

  // STATUS: the rejections are in STATUS_B and flagged once in STATUS_A.
  link.publish_status(executive::StatusReport{});
  CHECK(status_a_sent(bus).health & icd::health::kCommandReject);
  LONGS_EQUAL(6, status_b_sent(bus).commands_rejected);
  link.publish_status(executive::StatusReport{});
  LONGS_EQUAL(0, status_a_sent(bus).health & icd::health::kCommandReject);

  bus.inject(command(icd::Command::Track, 2));  // the reference did not move
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::Track);
}

// Record-start / record-stop (issue 20): handed to the executive when
// accepted; a bad CRC or a repeated counter is never a command. Without a
// recorder (has_recorder = false: [recorder] enabled = false) a record-start
// is rejected as "no recorder", in STATUS_B and STATUS_A like every
// rejection; a record-stop is still accepted (no effect).
TEST(CanLinkCommand, RecordCommandsAreAcceptedOrRejectedWithoutARecorder) {
  {
    CanLink link(config, bus);
    executive::Command out = executive::Command::Reset;
    hal::CanFrame bad_crc = command(icd::Command::RecordStart, 1);
    bad_crc.data[0] ^= 0x01U;
    bus.inject(bad_crc);
    CHECK_FALSE(link.poll_command(out));
    bus.inject(command(icd::Command::RecordStart, 1));
    CHECK_TRUE(link.poll_command(out));
    CHECK(out == executive::Command::RecordStart);
    bus.inject(command(icd::Command::RecordStop, 1));  // repeated counter
    CHECK_FALSE(link.poll_command(out));
    bus.inject(command(icd::Command::RecordStop, 2));
    CHECK_TRUE(link.poll_command(out));
    CHECK(out == executive::Command::RecordStop);
    LONGS_EQUAL(2, link.counters().commands_accepted);
    LONGS_EQUAL(2, link.counters().commands_rejected);
  }
  config.has_recorder = false;
  CanLink link(config, bus);
  executive::Command out = executive::Command::Reset;
  bus.inject(command(icd::Command::RecordStart, 5));
  CHECK_FALSE(link.poll_command(out));
  CHECK(out == executive::Command::Reset);
  LONGS_EQUAL(1, link.command_counters().no_recorder);
  LONGS_EQUAL(1, link.counters().commands_rejected);
  link.publish_status(executive::StatusReport{});
  CHECK(status_a_sent(bus).health & icd::health::kCommandReject);
  LONGS_EQUAL(1, status_b_sent(bus).commands_rejected);
  bus.inject(command(icd::Command::RecordStop, 6));
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::RecordStop);
}

// CANLINK-005: frames on other IDs (another node's traffic, our own
// messages, an extended frame with the COMMAND ID) are not commands: not
// acted on and not counted as rejected.
TEST(CanLinkCommand, OtherIdsAreIgnored_CANLINK_005) {
  CanLink link(config, bus);
  executive::Command out = executive::Command::Reset;
  hal::CanFrame f = command(icd::Command::Standby, 1);
  f.id = id_of(icd::MessageType::StatusC);
  bus.inject(f);
  f = command(icd::Command::Standby, 1);
  f.extended = true;
  bus.inject(f);
  f = command(icd::Command::Standby, 1);
  f.id = 0x123;
  bus.inject(f);
  CHECK_FALSE(link.poll_command(out));
  CHECK(out == executive::Command::Reset);
  LONGS_EQUAL(0, link.counters().commands_rejected);
  LONGS_EQUAL(0, link.counters().commands_accepted);
}

// CANLINK-008: one poll reads at most 8 frames; the rest wait for the next.
TEST(CanLinkCommand, PollReadsAtMostEightFrames_CANLINK_008) {
  CanLink link(config, bus);
  hal::CanFrame foreign;
  foreign.id = 0x123;
  foreign.dlc = 8;
  for (int i = 0; i < 8; ++i) bus.inject(foreign);
  bus.inject(command(icd::Command::Standby, 1));
  executive::Command out = executive::Command::Reset;
  CHECK_FALSE(link.poll_command(out));
  LONGS_EQUAL(8, bus.rx_head);
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::Standby);
}

// ---- CANLINK-007: send failures and the controller state ---------------------------

TEST_GROUP(CanLinkFaults) {
  FakeCanBus bus;
  CanLinkConfig config;
};

// CANLINK-007: a frame the bus refuses is counted (LinkCounters, STATUS_B
// CanErrors with the controller's error frames) and STATUS_A reports
// CanDegraded for the interval; the next interval without a fault clears it.
TEST(CanLinkFaults, RefusedSendIsCounted_CANLINK_007) {
  CanLink link(config, bus);
  bus.bus_status.error_frames = 2;
  bus.refuse_next = 1;
  link.publish_position(tracking_report());
  LONGS_EQUAL(7, bus.send_calls);
  LONGS_EQUAL(6, bus.sent_count);
  LONGS_EQUAL(6, link.counters().sent);
  LONGS_EQUAL(1, link.counters().send_failures);

  link.publish_status(executive::StatusReport{});
  CHECK(status_a_sent(bus).health & icd::health::kCanDegraded);
  LONGS_EQUAL(1 + 2, status_b_sent(bus).can_errors);

  link.publish_position(tracking_report());
  link.publish_status(executive::StatusReport{});
  LONGS_EQUAL(0, status_a_sent(bus).health & icd::health::kCanDegraded);
  LONGS_EQUAL(1 + 2, status_b_sent(bus).can_errors);
}

// CANLINK-007: if the STATUS_A carrying CanDegraded is itself refused, the
// bit stays for the next STATUS_A (the fault is not lost).
TEST(CanLinkFaults, RefusedStatusKeepsTheBit_CANLINK_007) {
  CanLink link(config, bus);
  bus.refuse_next = 1;
  bus.refuse_result = hal::CanTxResult::BusOff;
  link.publish_position(tracking_report());
  bus.refuse_next = 1;  // the STATUS_A of this interval
  link.publish_status(executive::StatusReport{});
  LONGS_EQUAL(2, link.counters().send_failures);
  link.publish_status(executive::StatusReport{});
  CHECK(status_a_sent(bus).health & icd::health::kCanDegraded);
  link.publish_status(executive::StatusReport{});
  LONGS_EQUAL(0, status_a_sent(bus).health & icd::health::kCanDegraded);
}

// CANLINK-007: the controller seen error-passive during a cycle sets
// CanDegraded for that interval even if it is error-active again at the
// STATUS; bus-off at the STATUS sets it too.
TEST(CanLinkFaults, ControllerStateSetsDegraded_CANLINK_007) {
  CanLink link(config, bus);
  bus.bus_status.state = hal::CanControllerState::ErrorPassive;
  link.publish_position(tracking_report());
  bus.bus_status.state = hal::CanControllerState::ErrorActive;
  link.publish_status(executive::StatusReport{});
  CHECK(status_a_sent(bus).health & icd::health::kCanDegraded);
  link.publish_status(executive::StatusReport{});
  LONGS_EQUAL(0, status_a_sent(bus).health & icd::health::kCanDegraded);
  bus.bus_status.state = hal::CanControllerState::BusOff;
  link.publish_status(executive::StatusReport{});
  CHECK(status_a_sent(bus).health & icd::health::kCanDegraded);
  LONGS_EQUAL(0, link.counters().send_failures);
}

// ---- CANLINK-008 / 009: flight path, base ID ---------------------------------------

TEST_GROUP(CanLinkFlight) {
  FakeCanBus bus;
  CanLinkConfig config;
};

// CANLINK-008: publishing and polling allocate nothing.
TEST(CanLinkFlight, NoHeap_CANLINK_008) {
  CanLink link(config, bus);
  bus.inject(command(icd::Command::Track, 1));
  bus.inject(command(icd::Command::Track, 1));
  const executive::PositionReport r = tracking_report();
  executive::Command out = executive::Command::Reset;
  aarvis::test::AllocGuard guard;
  for (int i = 0; i < 20; ++i) {
    link.publish_position(r);
    if (i % 6 == 0) link.publish_status(executive::StatusReport{});
    (void)link.poll_command(out);
  }
  LONGS_EQUAL(0, guard.allocations());
  CHECK(out == executive::Command::Track);
  LONGS_EQUAL(1, link.counters().commands_rejected);
}

// CANLINK-009: the configured base ID places every message, and COMMAND is
// taken only at the configured base + 7.
TEST(CanLinkFlight, ConfiguredBaseId_CANLINK_009) {
  config.base_id = 0x100;
  CanLink link(config, bus);
  LONGS_EQUAL(0x100, link.ids().base_id);
  link.publish_position(tracking_report());
  link.publish_status(executive::StatusReport{});
  LONGS_EQUAL(11, bus.sent_count);
  const unsigned offsets[11] = {0, 1, 2, 3, 8, 9, 10, 4, 5, 6, 11};  // position frames, then STATUS
  for (int i = 0; i < 11; ++i) LONGS_EQUAL(0x100U + offsets[i], bus.sent[i].id);

  executive::Command out = executive::Command::Reset;
  bus.inject(command(icd::Command::Standby, 1));  // at 0x307: not ours any more
  CHECK_FALSE(link.poll_command(out));
  bus.inject(command(icd::Command::Standby, 1, icd::IdMap{0x100}));
  CHECK_TRUE(link.poll_command(out));
  CHECK(out == executive::Command::Standby);
  LONGS_EQUAL(0, link.counters().commands_rejected);
}
