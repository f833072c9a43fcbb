// ICD messages: golden frames (hand-computed bytes and CRCs), round trips
// with rounding, saturation and negative values, range checks, and the
// COMMAND validator.
#include <cmath>
#include <limits>

#include "CppUTest/TestHarness.h"
#include "aarvis/icd/messages.hpp"
#include "alloc_guard.hpp"

using aarvis::hal::CanFrame;
using namespace aarvis::icd;

namespace {

void check_bytes(const std::uint8_t (&expected)[8], const CanFrame& f) {
  for (int i = 0; i < 8; ++i) {
    LONGS_EQUAL(expected[i], f.data[i]);
  }
  LONGS_EQUAL(8, f.dlc);
  CHECK_FALSE(f.extended);
}

CanFrame command_frame(Command c, std::uint8_t counter) {
  CanFrame f;
  encode(c, counter, IdMap{}, f);
  return f;
}

}  // namespace

TEST_GROUP(IcdGolden){};

// Bytes computed by hand: x = 1234 mm = D2 04, y = -500 mm = 0C FE,
// z = 250 mm = FA 00; byte 1 = valid(1) state(010) counter(0101) = A5;
// CRC-8H2F(A5 D2 04 0C FE FA 00 | A1) = F2.
TEST(IcdGolden, DroguePos) {
  DroguePos p;
  p.x_m = 1.234;
  p.y_m = -0.5;
  p.z_m = 0.25;
  p.state = TrackState::Tracking;
  p.valid = true;
  CanFrame f;
  f.timestamp_ns = 77;
  encode(p, 5, IdMap{}, f);
  const std::uint8_t expected[8] = {0xF2, 0xA5, 0xD2, 0x04, 0x0C, 0xFE, 0xFA, 0x00};
  check_bytes(expected, f);
  LONGS_EQUAL(0x300, f.id);
  LONGS_EQUAL(77, f.timestamp_ns);  // left as it was
}

// mae 60 -> 120 (0x78), jump 8.5 px -> 85 (0x55), width 0.3 px -> 3,
// in-image 12.5 % -> 25 (0x19), latency 23.45 ms -> 2345 (29 09),
// fired: mae + in-image = 101, counter 15 -> byte 1 = 5F; CRC (data ID A3) = DB.
TEST(IcdGolden, DrogueCriteria) {
  DrogueCriteria c;
  c.mae_coarse = 60.0;
  c.roi_jump_xy_px = 8.5;
  c.roi_jump_w_px = 0.3;
  c.in_image_pct = 12.5;
  c.latency_ms = 23.45;
  c.fired_mae = true;
  c.fired_in_image = true;
  CanFrame f;
  encode(c, 15, IdMap{0x400}, f);
  const std::uint8_t expected[8] = {0xDB, 0x5F, 0x78, 0x55, 0x03, 0x19, 0x29, 0x09};
  check_bytes(expected, f);
  LONGS_EQUAL(0x402, f.id);
}

// version 0.1.0, uptime 0x012345 s, counter 0; CRC (data ID B3) = E6.
TEST(IcdGolden, StatusC) {
  StatusC s;
  s.version_minor = 1;
  s.uptime_s = 0x012345;
  CanFrame f;
  encode(s, 0, IdMap{}, f);
  const std::uint8_t expected[8] = {0xE6, 0x00, 0x00, 0x01, 0x00, 0x45, 0x23, 0x01};
  check_bytes(expected, f);
  LONGS_EQUAL(0x306, f.id);
}

// track (2), counter 3; CRC (data ID C1) = 60.
TEST(IcdGolden, Command) {
  const CanFrame f = command_frame(Command::Track, 3);
  const std::uint8_t expected[8] = {0x60, 0x03, 0x02, 0x00, 0x00, 0x00, 0x00, 0x00};
  check_bytes(expected, f);
  LONGS_EQUAL(0x307, f.id);
}

TEST(IcdGolden, IdMapLookupAndValidity) {
  const IdMap ids{0x120};
  CHECK(ids.valid());
  MessageType t = MessageType::DroguePos;
  CHECK(ids.lookup(0x125, t));
  CHECK(t == MessageType::StatusB);
  CHECK(ids.lookup(0x128, t));
  CHECK(t == MessageType::DrogueIntegrity);
  CHECK(ids.lookup(0x12C, t));  // ICD v2: base + 9 .. 12
  CHECK(t == MessageType::TimeSync);
  CHECK_FALSE(ids.lookup(0x12D, t));
  CHECK_FALSE(ids.lookup(0x11F, t));
  CHECK(IdMap{0x7F3}.valid());
  CHECK_FALSE(IdMap{0x7F4}.valid());
  STRCMP_EQUAL("DROGUE_QUALITY", to_string(MessageType::DrogueQuality));
}

TEST_GROUP(IcdIntegrity){};

// DROGUE_INTEGRITY: 12-bit PLs at bits 16, 28, 40 rounded up to 1 cm, the
// reason word at bits 52..63; 4095 = none / 40.95 m or more (+inf decoded).
TEST(IcdIntegrity, GoldenBytesAndRoundingUp) {
  DrogueIntegrity m;
  m.pl_x_m = 0.2501;  // 25.01 cm -> 26
  m.pl_y_m = 0.03;    // 3 cm, or 4 where 0.03 * 100 rounds above 3 in binary
  m.pl_z_m = HUGE_VAL;
  m.reasons = 0x0209;  // appearance + innovation + appearance-unmonitored
  CanFrame f;
  encode(m, 5, IdMap{}, f);
  LONGS_EQUAL(0x308, f.id);
  LONGS_EQUAL(26, f.data[2]);
  DrogueIntegrity d;
  CHECK(decode(f, d) == DecodeStatus::Ok);
  DOUBLES_EQUAL(0.26, d.pl_x_m, 1e-12);
  CHECK(d.pl_y_m >= 0.03);
  CHECK(d.pl_y_m <= 0.04 + 1e-12);
  CHECK(std::isinf(d.pl_z_m));
  LONGS_EQUAL(0x0209, d.reasons);
  DOUBLES_EQUAL(quantize_pl_m(0.2501), d.pl_x_m, 0.0);
  CHECK(quantize_pl_m(40.94) <= 40.95);
  CHECK(std::isinf(quantize_pl_m(40.95)));
  CHECK(std::isinf(quantize_pl_m(std::nan(""))));
}

TEST(IcdIntegrity, NeverUnderstatesABound) {
  for (int i = 0; i < 5000; ++i) {
    const double pl = 0.000731 * i;
    CHECK(quantize_pl_m(pl) >= pl);
    CHECK(quantize_pl_m(pl) < pl + 0.0101);
  }
}

TEST(IcdIntegrity, ReservedBitsAreRefused) {
  DrogueIntegrity m;
  CanFrame f;
  encode(m, 1, IdMap{}, f);
  f.data[7] |= 0x80;  // reason bit 11
  DrogueIntegrity d;
  CHECK(decode(f, d) == DecodeStatus::BadValue);
  encode(m, 1, IdMap{}, f);
  f.dlc = 7;
  CHECK(decode(f, d) == DecodeStatus::WrongLength);
}

TEST_GROUP(IcdRoundTrip){};

TEST(IcdRoundTrip, PositionRoundsToNearestMmAndSaturates) {
  const double in[] = {0.0,     0.0004, 0.0005,  -0.0005, 0.0015, -1.2345678, 32.767,
                       32.7674, 40.0,   -32.768, -50.0,   1e30,   -1e30};
  const double out[] = {0.0,    0.0,    0.001,   -0.001,  0.002,  -1.235, 32.767,
                        32.767, 32.767, -32.768, -32.768, 32.767, -32.768};
  for (std::size_t i = 0; i < sizeof in / sizeof in[0]; ++i) {
    DroguePos p;
    p.x_m = in[i];
    p.y_m = -in[i];
    p.z_m = in[i] * 0.5;
    p.state = TrackState::Coasting;
    p.valid = true;
    CanFrame f;
    encode(p, 1, IdMap{}, f);
    DroguePos d;
    CHECK(decode(f, d) == DecodeStatus::Ok);
    DOUBLES_EQUAL(out[i], d.x_m, 1e-12);
    // bit-exact against the quantisation helper
    CHECK(d.x_m == quantize_position_m(p.x_m));
    CHECK(d.y_m == quantize_position_m(p.y_m));
    CHECK(d.z_m == quantize_position_m(p.z_m));
    CHECK(d.state == TrackState::Coasting);
    CHECK(d.valid);
  }
  DroguePos nan_pos;
  nan_pos.x_m = std::numeric_limits<double>::quiet_NaN();
  CanFrame f;
  encode(nan_pos, 0, IdMap{}, f);
  DroguePos d;
  CHECK(decode(f, d) == DecodeStatus::Ok);
  DOUBLES_EQUAL(0.0, d.x_m, 0.0);
  CHECK_FALSE(d.valid);
  CHECK(d.state == TrackState::Standby);
}

TEST(IcdRoundTrip, EveryStateAndSourceSurvives) {
  for (std::uint8_t s = 0; s < kTrackStateCount; ++s) {
    DroguePos p;
    p.state = static_cast<TrackState>(s);
    p.valid = (s % 2U) == 0U;
    CanFrame f;
    encode(p, s, IdMap{}, f);
    DroguePos d;
    CHECK(decode(f, d) == DecodeStatus::Ok);
    CHECK(d.state == p.state);
    CHECK(d.valid == p.valid);
  }
  for (std::uint8_t s = 0; s < kRawSourceCount; ++s) {
    DrogueRaw r;
    r.source = static_cast<RawSource>(s);
    r.valid = true;
    r.x_m = -3.21;
    r.y_m = 0.0126;
    r.z_m = -0.0004;
    CanFrame f;
    encode(r, 9, IdMap{}, f);
    DrogueRaw d;
    CHECK(decode(f, d) == DecodeStatus::Ok);
    CHECK(d.source == r.source);
    CHECK(d.valid);
    DOUBLES_EQUAL(-3.21, d.x_m, 1e-12);
    DOUBLES_EQUAL(0.013, d.y_m, 1e-12);
    DOUBLES_EQUAL(0.0, d.z_m, 1e-12);
  }
}

TEST(IcdRoundTrip, QualityAndCriteriaSaturate) {
  DrogueQuality q;
  q.sigma_x_m = 0.0123;
  q.sigma_y_m = -1.0;   // negative sigma saturates at 0
  q.sigma_z_m = 100.0;  // saturates at 65.535 m
  CanFrame f;
  encode(q, 4, IdMap{}, f);
  DrogueQuality dq;
  CHECK(decode(f, dq) == DecodeStatus::Ok);
  DOUBLES_EQUAL(0.012, dq.sigma_x_m, 1e-12);
  DOUBLES_EQUAL(0.0, dq.sigma_y_m, 0.0);
  DOUBLES_EQUAL(65.535, dq.sigma_z_m, 1e-12);
  CHECK(dq.sigma_x_m == quantize_sigma_m(q.sigma_x_m));

  DrogueCriteria c;
  c.mae_coarse = 300.0;
  c.roi_jump_xy_px = 99.0;
  c.roi_jump_w_px = 1.26;
  c.in_image_pct = 120.0;
  c.latency_ms = 1000.0;
  c.fired_jump = true;
  encode(c, 0, IdMap{}, f);
  DrogueCriteria dc;
  CHECK(decode(f, dc) == DecodeStatus::Ok);
  DOUBLES_EQUAL(127.5, dc.mae_coarse, 0.0);
  DOUBLES_EQUAL(25.5, dc.roi_jump_xy_px, 1e-12);
  DOUBLES_EQUAL(1.3, dc.roi_jump_w_px, 1e-12);
  DOUBLES_EQUAL(100.0, dc.in_image_pct, 0.0);
  DOUBLES_EQUAL(655.34, dc.latency_ms, 1e-12);  // 655.35 (raw 0xFFFF) means "no frame"
  CHECK(dc.latency_valid);
  CHECK_FALSE(dc.fired_mae);
  CHECK(dc.fired_jump);
  CHECK_FALSE(dc.fired_in_image);
}

TEST(IcdRoundTrip, StatusCountersWrapModulo16Bits) {
  StatusA a;
  a.tracking_enabled = true;
  a.health = health::kCycleOverrun | health::kTimingSlip | 0x80;  // reserved bit dropped
  a.timing_slips = 70000;  // 70000 mod 65536 = 4464
  a.dropped_frames = 12;
  a.cycle_time_max_ms = 16.66;
  CanFrame f;
  encode(a, 7, IdMap{}, f);
  StatusA da;
  CHECK(decode(f, da) == DecodeStatus::Ok);
  CHECK(da.tracking_enabled);
  LONGS_EQUAL(health::kCycleOverrun | health::kTimingSlip, da.health);
  LONGS_EQUAL(0x44, f.data[2]);  // bits 18 (CycleOverrun) and 22 (TimingSlip)
  LONGS_EQUAL(4464, da.timing_slips);
  LONGS_EQUAL(12, da.dropped_frames);
  DOUBLES_EQUAL(16.7, da.cycle_time_max_ms, 1e-12);

  StatusB b;
  b.can_errors = 65535;
  b.commands_accepted = 65536;
  b.commands_rejected = 3;
  encode(b, 8, IdMap{}, f);
  StatusB db;
  CHECK(decode(f, db) == DecodeStatus::Ok);
  LONGS_EQUAL(65535, db.can_errors);
  LONGS_EQUAL(0, db.commands_accepted);
  LONGS_EQUAL(3, db.commands_rejected);

  StatusC c;
  c.version_major = 2;
  c.version_minor = 10;
  c.version_patch = 255;
  c.uptime_s = 0x1234567;  // wraps at 2^24
  encode(c, 9, IdMap{}, f);
  StatusC dc;
  CHECK(decode(f, dc) == DecodeStatus::Ok);
  LONGS_EQUAL(2, dc.version_major);
  LONGS_EQUAL(10, dc.version_minor);
  LONGS_EQUAL(255, dc.version_patch);
  LONGS_EQUAL(0x234567, dc.uptime_s);
}

TEST(IcdRoundTrip, EncodeDecodeAllocateNothing) {
  aarvis::test::AllocGuard guard;
  CanFrame f;
  DroguePos p;
  for (int i = 0; i < 100; ++i) {
    p.x_m = i * 0.01;
    encode(p, static_cast<std::uint8_t>(i), IdMap{}, f);
    CHECK(decode(f, p) == DecodeStatus::Ok);
  }
  LONGS_EQUAL(0, guard.allocations());
}

// Issue 21: a cycle without a camera frame has no latency; it is sent as
// raw 0xFFFF ("no frame"), distinct from every real latency.
TEST(IcdRoundTrip, LatencyWithoutAFrameIsNoFrameNotZero) {
  DrogueCriteria c;
  c.latency_ms = 0.0;
  c.latency_valid = false;
  CanFrame f;
  encode(c, 0, IdMap{}, f);
  LONGS_EQUAL(0xFF, f.data[6]);
  LONGS_EQUAL(0xFF, f.data[7]);
  DrogueCriteria dc;
  CHECK(decode(f, dc) == DecodeStatus::Ok);
  CHECK_FALSE(dc.latency_valid);
  c.latency_valid = true;
  encode(c, 0, IdMap{}, f);
  CHECK(decode(f, dc) == DecodeStatus::Ok);
  CHECK(dc.latency_valid);
  DOUBLES_EQUAL(0.0, dc.latency_ms, 0.0);
}

TEST(IcdRoundTrip, DecodersRejectBadShapesAndValues) {
  DroguePos p;
  CanFrame f;
  encode(p, 0, IdMap{}, f);
  f.dlc = 6;
  CHECK(decode(f, p) == DecodeStatus::WrongLength);
  encode(p, 0, IdMap{}, f);
  f.data[1] = static_cast<std::uint8_t>(f.data[1] | 0x50U);  // state 5
  CHECK(decode(f, p) == DecodeStatus::BadValue);
  DrogueCriteria c;
  encode(c, 0, IdMap{}, f);
  f.data[5] = 201;  // in-image > 100 %
  CHECK(decode(f, c) == DecodeStatus::BadValue);
  StatusA a;
  encode(a, 0, IdMap{}, f);
  f.data[2] = 0x80;  // reserved health bit
  CHECK(decode(f, a) == DecodeStatus::BadValue);
  DrogueQuality q;
  encode(q, 0, IdMap{}, f);
  f.data[1] = static_cast<std::uint8_t>(f.data[1] | 0x10U);
  CHECK(decode(f, q) == DecodeStatus::BadValue);
}

TEST_GROUP(CommandReceiver){};

TEST(CommandReceiver, AcceptsValidSequence) {
  CommandReceiver rx{IdMap{}};
  Command out = Command::Standby;
  CHECK(rx.receive(command_frame(Command::Track, 4), out) == CommandStatus::Accepted);
  CHECK(out == Command::Track);
  CHECK(rx.receive(command_frame(Command::Reset, 5), out) == CommandStatus::Accepted);
  CHECK(out == Command::Reset);
  // a gap of up to 7 (lost commands) is still accepted, across the wrap
  CHECK(rx.receive(command_frame(Command::Standby, 12), out) == CommandStatus::Accepted);
  CHECK(rx.receive(command_frame(Command::Track, 3), out) == CommandStatus::Accepted);
  CHECK(out == Command::Track);
  LONGS_EQUAL(4, rx.counters().accepted);
  LONGS_EQUAL(0, rx.counters().rejected());
}

TEST(CommandReceiver, RejectsAndCountsEveryBadFrameNeverActing) {
  CommandReceiver rx{IdMap{}};
  Command out = Command::Standby;
  CHECK(rx.receive(command_frame(Command::Standby, 0), out) == CommandStatus::Accepted);
  aarvis::test::AllocGuard guard;

  // bad CRC
  CanFrame f = command_frame(Command::Track, 1);
  f.data[2] ^= 0x01;  // now reads as Reset (3) but the CRC no longer matches
  CHECK(rx.receive(f, out) == CommandStatus::BadCrc);
  // repeated counter (0 again) and old counter (behind by 1: delta 15)
  CHECK(rx.receive(command_frame(Command::Track, 0), out) == CommandStatus::BadCounter);
  CHECK(rx.receive(command_frame(Command::Track, 15), out) == CommandStatus::BadCounter);
  CHECK(rx.receive(command_frame(Command::Track, 8), out) == CommandStatus::BadCounter);
  // wrong data ID: a valid STATUS_B frame sent on the COMMAND ID
  StatusB sb;
  sb.can_errors = 2;
  CanFrame masq;
  encode(sb, 1, IdMap{}, masq);
  masq.id = IdMap{}.id(MessageType::Command);
  CHECK(rx.receive(masq, out) == CommandStatus::WrongDataId);
  // out-of-range command codes with a correct CRC
  CanFrame v;
  encode(Command::Track, 1, IdMap{}, v);
  v.data[2] = 0;
  e2e_protect(v, data_id(MessageType::Command), 1);
  CHECK(rx.receive(v, out) == CommandStatus::BadValue);
  v.data[2] = 6;  // the first code after record-stop
  e2e_protect(v, data_id(MessageType::Command), 1);
  CHECK(rx.receive(v, out) == CommandStatus::BadValue);
  // reserved byte set, correct CRC
  encode(Command::Track, 1, IdMap{}, v);
  v.data[7] = 1;
  e2e_protect(v, data_id(MessageType::Command), 1);
  CHECK(rx.receive(v, out) == CommandStatus::BadValue);
  // wrong length, wrong ID, extended ID
  f = command_frame(Command::Track, 1);
  f.dlc = 7;
  CHECK(rx.receive(f, out) == CommandStatus::WrongLength);
  f = command_frame(Command::Track, 1);
  f.id = 0x306;
  CHECK(rx.receive(f, out) == CommandStatus::WrongId);
  f = command_frame(Command::Track, 1);
  f.extended = true;
  CHECK(rx.receive(f, out) == CommandStatus::WrongId);

  CHECK(out == Command::Standby);  // never acted on
  const CommandCounters& c = rx.counters();
  LONGS_EQUAL(1, c.bad_crc);
  LONGS_EQUAL(3, c.bad_counter);
  LONGS_EQUAL(1, c.wrong_data_id);
  LONGS_EQUAL(3, c.bad_value);
  LONGS_EQUAL(1, c.wrong_length);
  LONGS_EQUAL(2, c.wrong_id);
  LONGS_EQUAL(11, c.rejected());
  LONGS_EQUAL(1, c.accepted);
  // the reference did not move: counter 1 is still next and accepted
  CHECK(rx.receive(command_frame(Command::Track, 1), out) == CommandStatus::Accepted);
  CHECK(out == Command::Track);
  LONGS_EQUAL(0, guard.allocations());
}

// Codes 4 and 5 drive the flight recorder; 6..255 (and 0) stay bad values.
TEST(CommandReceiver, AcceptsTheRecordCodesAndStillRejectsSixUpwards) {
  CommandReceiver rx{IdMap{}};
  Command out = Command::Standby;
  CHECK(rx.receive(command_frame(Command::RecordStart, 1), out) == CommandStatus::Accepted);
  CHECK(out == Command::RecordStart);
  CHECK(rx.receive(command_frame(Command::RecordStop, 2), out) == CommandStatus::Accepted);
  CHECK(out == Command::RecordStop);
  STRCMP_EQUAL("record-start", to_string(Command::RecordStart));
  STRCMP_EQUAL("record-stop", to_string(Command::RecordStop));
  // The wire bytes: code 4 in byte 2, the CRC over bytes 1..7 and data ID 0xC1.
  const CanFrame f = command_frame(Command::RecordStart, 3);
  LONGS_EQUAL(4, f.data[2]);
  LONGS_EQUAL(e2e_crc(f.data, 0xC1), f.data[0]);
  for (int code = 6; code <= 255; ++code) {
    CanFrame v = command_frame(Command::Track, 3);
    v.data[2] = static_cast<std::uint8_t>(code);
    e2e_protect(v, data_id(MessageType::Command), 3);  // a good CRC: only the value is wrong
    Command d{};
    CHECK(decode(v, d) == DecodeStatus::BadValue);
    CHECK(rx.receive(v, out) == CommandStatus::BadValue);
  }
  CHECK(out == Command::RecordStop);  // none acted on
  LONGS_EQUAL(250, rx.counters().bad_value);
  LONGS_EQUAL(2, rx.counters().accepted);
}

// A sensor without a recorder ([recorder] enabled = false) rejects a valid
// record-start, named, counted with the rejections, the reference unmoved;
// a record-stop is accepted (nothing records: no effect).
TEST(CommandReceiver, ARecordStartWithoutARecorderIsRejectedAsNoRecorder) {
  CommandReceiver rx{IdMap{}, false};
  Command out = Command::Standby;
  CHECK(rx.receive(command_frame(Command::Track, 1), out) == CommandStatus::Accepted);
  CHECK(rx.receive(command_frame(Command::RecordStart, 2), out) == CommandStatus::NoRecorder);
  CHECK(out == Command::Track);  // not acted on
  STRCMP_EQUAL("no-recorder", to_string(CommandStatus::NoRecorder));
  LONGS_EQUAL(1, rx.counters().no_recorder);
  LONGS_EQUAL(1, rx.counters().rejected());
  // the reference stayed at 1: 2 again is new, and the stop is accepted
  CHECK(rx.receive(command_frame(Command::RecordStop, 2), out) == CommandStatus::Accepted);
  CHECK(out == Command::RecordStop);
  LONGS_EQUAL(2, rx.counters().accepted);
}

TEST(CommandReceiver, TransmitCountersAdvancePerMessage) {
  AliveCounters tx;
  LONGS_EQUAL(0, tx.next(MessageType::StatusA));
  LONGS_EQUAL(1, tx.next(MessageType::StatusA));
  LONGS_EQUAL(0, tx.next(MessageType::StatusB));
  for (int i = 0; i < 14; ++i) {
    (void)tx.next(MessageType::StatusA);
  }
  LONGS_EQUAL(0, tx.next(MessageType::StatusA));  // wrapped after 15
}
