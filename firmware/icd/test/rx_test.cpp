// The C99 receiver library (firmware/icd/receiver, docs/icd.md "The receiver
// library"): golden frames, agreement with aarvis::icd's decoders on every
// message, refusal of what a DBC tool would let through, and the AUTOSAR E2E
// Profile 2 receiver semantics (INITIAL, OK, OK_SOME_LOST, REPEATED,
// WRONG_SEQUENCE + SYNC, WRONG_CRC, WRONG_DATA_ID, NO_NEW_DATA, staleness).
#include <cstdint>
#include <cstring>
#include <random>

#include "aarvis/icd/messages.hpp"
#include "aarvis/icd/aarvis_rx.h"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using aarvis::hal::CanFrame;
using namespace aarvis::icd;

namespace {

constexpr std::int64_t kPeriodUs = 16667;

aarvis_rx_status_t feed(aarvis_rx_t& rx, const CanFrame& f, std::int64_t t_us) {
  return aarvis_rx_feed(&rx, f.id, f.extended ? 1 : 0, f.dlc, f.data, t_us);
}

CanFrame pos(std::uint8_t counter, double x = 1.0, TrackState st = TrackState::Tracking,
             bool valid = true) {
  DroguePos p;
  p.x_m = x;
  p.y_m = -0.5;
  p.z_m = 0.25;
  p.state = st;
  p.valid = valid;
  CanFrame f;
  encode(p, counter, IdMap{}, f);
  return f;
}

// A frame on `type`'s ID with `data` and a correct CRC for that message.
CanFrame protected_frame(MessageType type, const std::uint8_t (&data)[8]) {
  CanFrame f;
  f.id = IdMap{}.id(type);
  f.dlc = 8;
  std::memcpy(f.data, data, 8);
  e2e_protect(f, data_id(type), static_cast<std::uint8_t>(data[1] & 0x0FU));
  return f;
}

long status(aarvis_rx_status_t s) { return static_cast<long>(s); }

}  // namespace

TEST_GROUP(RxLibrary){};

TEST(RxLibrary, CrcCheckValueAndGoldenFrames) {
  const char* text = "123456789";
  LONGS_EQUAL(0xDF, aarvis_rx_crc8h2f(reinterpret_cast<const std::uint8_t*>(text), 9));
  // docs/icd.md: DROGUE_POS x 1.234, y -0.5, z 0.25, tracking, valid, counter 5.
  const std::uint8_t golden[8] = {0xF2, 0xA5, 0xD2, 0x04, 0x0C, 0xFE, 0xFA, 0x00};
  aarvis_rx_t rx;
  CHECK(aarvis_rx_init(&rx, 0x300));
  LONGS_EQUAL(status(AARVIS_RX_INITIAL), status(aarvis_rx_feed(&rx, 0x300, 0, 8, golden, 1000)));
  LONGS_EQUAL(1234, rx.pos.x_mm);
  LONGS_EQUAL(-500, rx.pos.y_mm);
  LONGS_EQUAL(250, rx.pos.z_mm);
  LONGS_EQUAL(AARVIS_RX_STATE_TRACKING, rx.pos.state);
  LONGS_EQUAL(1, rx.pos.valid);
  // COMMAND track, counter 3 -> 307#6003020000000000.
  std::uint8_t cmd[8];
  CHECK(aarvis_rx_encode_command(2, 3, cmd));
  const std::uint8_t want[8] = {0x60, 0x03, 0x02, 0, 0, 0, 0, 0};
  MEMCMP_EQUAL(want, cmd, 8);
  CHECK_FALSE(aarvis_rx_encode_command(9, 3, cmd));
  CHECK_FALSE(aarvis_rx_encode_command(6, 3, cmd));
  // record-start (4), as aarvis::icd encodes it.
  CHECK(aarvis_rx_encode_command(4, 3, cmd));
  CanFrame rs;
  encode(Command::RecordStart, 3, IdMap{}, rs);
  MEMCMP_EQUAL(rs.data, cmd, 8);
  std::uint8_t code = 0;
  LONGS_EQUAL(status(AARVIS_RX_OK), status(aarvis_rx_decode_command(cmd, &code)));
  LONGS_EQUAL(4, code);
  CHECK_FALSE(aarvis_rx_init(&rx, 0x7F8));  // base + 8 beyond 0x7FF
}

// Every payload with a good CRC: the library refuses exactly what
// aarvis::icd refuses, and decodes the same values (in raw units).
TEST(RxLibrary, AgreesWithTheFirmwareDecodersOnRandomPayloads) {
  std::mt19937 gen(21);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int i = 0; i < 20000; ++i) {
    std::uint8_t data[8];
    for (auto& b : data) b = static_cast<std::uint8_t>(byte(gen));
    // Mostly plausible: clear the high bits often so valid frames are common.
    if ((i & 1) != 0) data[1] = static_cast<std::uint8_t>(data[1] & 0x3FU);
    if ((i & 2) != 0) data[2] = static_cast<std::uint8_t>(data[2] & 0x3FU);
    if ((i & 4) != 0) data[3] = data[4] = data[5] = data[6] = data[7] = 0;
    if ((i & 8) != 0) data[7] = static_cast<std::uint8_t>(data[7] & 0x03U);
    const auto type = static_cast<MessageType>(i % kMessageCount);
    const CanFrame f = protected_frame(type, data);
    bool ok_cpp = false;
    bool ok_c = false;
    switch (type) {
      case MessageType::DroguePos: {
        DroguePos p;
        aarvis_rx_pos_t c;
        ok_cpp = decode(f, p) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_pos(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) {
          DOUBLES_EQUAL(p.x_m, c.x_mm / 1000.0, 0.0);
          DOUBLES_EQUAL(p.z_m, c.z_mm / 1000.0, 0.0);
          LONGS_EQUAL(static_cast<long>(p.state), c.state);
          LONGS_EQUAL(p.valid ? 1 : 0, c.valid);
        }
        break;
      }
      case MessageType::DrogueQuality: {
        DrogueQuality q;
        aarvis_rx_quality_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_quality(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) DOUBLES_EQUAL(q.sigma_y_m, c.sigma_mm[1] / 1000.0, 0.0);
        break;
      }
      case MessageType::DrogueCriteria: {
        DrogueCriteria q;
        aarvis_rx_criteria_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_criteria(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) {
          DOUBLES_EQUAL(q.in_image_pct, c.in_image_half_pct / 2.0, 0.0);
          LONGS_EQUAL(q.latency_valid ? 1 : 0, c.latency_10us != AARVIS_RX_LATENCY_NO_FRAME);
          LONGS_EQUAL(q.fired_jump ? 1 : 0, c.fired_jump);
        }
        break;
      }
      case MessageType::DrogueRaw: {
        DrogueRaw q;
        aarvis_rx_raw_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_raw(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) LONGS_EQUAL(static_cast<long>(q.source), c.source);
        break;
      }
      case MessageType::StatusA: {
        StatusA q;
        aarvis_rx_status_a_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_status_a(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) {
          LONGS_EQUAL(q.health, c.health);
          LONGS_EQUAL(q.timing_slips, c.timing_slips);
        }
        break;
      }
      case MessageType::StatusB: {
        StatusB q;
        aarvis_rx_status_b_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_status_b(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) LONGS_EQUAL(q.commands_rejected, c.commands_rejected);
        break;
      }
      case MessageType::StatusC: {
        StatusC q;
        aarvis_rx_status_c_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_status_c(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) LONGS_EQUAL(q.uptime_s, c.uptime_s);
        break;
      }
      case MessageType::Command: {
        Command q{};
        std::uint8_t c = 0;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_command(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) LONGS_EQUAL(static_cast<long>(q), c);
        break;
      }
      case MessageType::DrogueIntegrity: {
        DrogueIntegrity q;
        aarvis_rx_integrity_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_integrity(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) {
          LONGS_EQUAL(q.reasons, c.reasons);
          CHECK_EQUAL(c.pl_cm[0] == AARVIS_RX_PL_NONE, q.pl_x_m > 1e300);
        }
        break;
      }
      case MessageType::DrogueVel: {
        DrogueVel q;
        aarvis_rx_vel_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_vel(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) {
          DOUBLES_EQUAL(q.vy_mps, c.v_cms[1] / 100.0, 0.0);
          CHECK_EQUAL(c.sigma_v_raw[2] == AARVIS_RX_SIGMA_V_NONE, q.sigma_vz_mps > 1e300);
        }
        break;
      }
      case MessageType::DrogueTime: {
        DrogueTime q;
        aarvis_rx_time_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_time(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) {
          LONGS_EQUAL(static_cast<long>(q.sample_time_us), static_cast<long>(c.sample_time_us));
          LONGS_EQUAL(static_cast<long>(q.mode), c.mode);
        }
        break;
      }
      case MessageType::NodeStatus: {
        NodeStatus q;
        aarvis_rx_node_t c;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_node(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) LONGS_EQUAL(static_cast<long>(q.uptime_s), static_cast<long>(c.uptime_s));
        break;
      }
      case MessageType::TimeSync: {
        TimeSync q;
        std::uint64_t c = 0;
        ok_cpp = decode(f, q) == DecodeStatus::Ok;
        ok_c = aarvis_rx_decode_time_sync(f.data, &c) == AARVIS_RX_OK;
        if (ok_c && ok_cpp) CHECK(q.previous_tx_time_us == c);
        break;
      }
    }
    if (ok_c != ok_cpp) {
      FAIL(("library and aarvis::icd disagree on a " + std::string(to_string(type)) +
            " payload").c_str());
    }
  }
}

// docs/icd.md "DBC tools": what candied lets through, the library refuses.
TEST(RxLibrary, RefusesWhatADbcToolLetsThrough) {
  aarvis_rx_t rx;
  CHECK(aarvis_rx_init(&rx, 0x300));
  std::uint8_t d[8] = {0, 0x70, 0, 0, 0, 0, 0, 0};  // State 7
  LONGS_EQUAL(status(AARVIS_RX_BAD_VALUE),
              status(feed(rx, protected_frame(MessageType::DroguePos, d), 0)));
  std::uint8_t c[8] = {0, 0, 9, 0, 0, 0, 0, 0};  // Command 9
  LONGS_EQUAL(status(AARVIS_RX_BAD_VALUE),
              status(feed(rx, protected_frame(MessageType::Command, c), 0)));
  std::uint8_t in[8] = {0, 0, 0, 0, 0, 255, 0, 0};  // InImage 127.5 %
  LONGS_EQUAL(status(AARVIS_RX_BAD_VALUE),
              status(feed(rx, protected_frame(MessageType::DrogueCriteria, in), 0)));
  std::uint8_t src[8] = {0, 0x70, 0, 0, 0, 0, 0, 0};  // Source 7
  LONGS_EQUAL(status(AARVIS_RX_BAD_VALUE),
              status(feed(rx, protected_frame(MessageType::DrogueRaw, src), 0)));
  CanFrame f = pos(0);
  f.extended = true;
  LONGS_EQUAL(status(AARVIS_RX_WRONG_LENGTH), status(feed(rx, f, 0)));
  f = pos(0);
  f.dlc = 6;
  LONGS_EQUAL(status(AARVIS_RX_WRONG_LENGTH), status(feed(rx, f, 0)));
  LONGS_EQUAL(status(AARVIS_RX_NOT_ICD),
              status(aarvis_rx_feed(&rx, 0x30D, 0, 8, f.data, 0)));
  LONGS_EQUAL(status(AARVIS_RX_NOT_ICD),
              status(aarvis_rx_feed(&rx, 0x2FF, 0, 8, f.data, 0)));
  LONGS_EQUAL(1, rx.counts[AARVIS_RX_DROGUE_POS].bad_value);
  LONGS_EQUAL(2, rx.counts[AARVIS_RX_DROGUE_POS].wrong_length);
  LONGS_EQUAL(0, rx.counts[AARVIS_RX_DROGUE_POS].accepted);
  aarvis_rx_output_t out;
  aarvis_rx_get(&rx, 0, &out);
  CHECK_FALSE(out.valid);
  LONGS_EQUAL(-1, static_cast<long>(out.age_us));
}

TEST(RxLibrary, ProfileTwoCounterSemantics) {
  aarvis_rx_t rx;
  CHECK(aarvis_rx_init(&rx, 0x300));
  std::int64_t t = 0;
  auto next = [&](std::uint8_t counter) { return feed(rx, pos(counter), t += kPeriodUs); };
  LONGS_EQUAL(status(AARVIS_RX_INITIAL), status(next(14)));
  LONGS_EQUAL(status(AARVIS_RX_OK), status(next(15)));
  LONGS_EQUAL(status(AARVIS_RX_OK), status(next(0)));  // wraps
  LONGS_EQUAL(status(AARVIS_RX_REPEATED), status(next(0)));
  LONGS_EQUAL(status(AARVIS_RX_OK_SOME_LOST), status(next(3)));  // 1, 2 lost; window 3 + 1 repeat
  LONGS_EQUAL(2, rx.counts[AARVIS_RX_DROGUE_POS].lost);
  // Delta 5 > max_delta_counter 3: WRONG_SEQUENCE, then two SYNC frames, then OK.
  LONGS_EQUAL(status(AARVIS_RX_WRONG_SEQUENCE), status(next(8)));
  LONGS_EQUAL(status(AARVIS_RX_SYNC), status(next(9)));
  LONGS_EQUAL(status(AARVIS_RX_SYNC), status(next(10)));
  LONGS_EQUAL(status(AARVIS_RX_OK), status(next(11)));
  // A corrupted frame occupies a slot: the window widens by one.
  CanFrame bad = pos(12);
  bad.data[3] ^= 0x01U;
  LONGS_EQUAL(status(AARVIS_RX_WRONG_CRC), status(feed(rx, bad, t += kPeriodUs)));
  LONGS_EQUAL(status(AARVIS_RX_OK_SOME_LOST), status(next(15)));  // delta 4 <= 3 + 1
  // A QUALITY frame on the POS ID: WRONG_DATA_ID, not WRONG_CRC.
  DrogueQuality q;
  CanFrame masq;
  encode(q, 0, IdMap{}, masq);
  masq.id = IdMap{}.id(MessageType::DroguePos);
  LONGS_EQUAL(status(AARVIS_RX_WRONG_DATA_ID), status(feed(rx, masq, t)));
  // More than max_no_new_or_repeated (3) repeats in a row: resync.
  for (int i = 0; i < 4; ++i) LONGS_EQUAL(status(AARVIS_RX_REPEATED), status(next(15)));
  LONGS_EQUAL(status(AARVIS_RX_SYNC), status(next(0)));
  LONGS_EQUAL(status(AARVIS_RX_SYNC), status(next(1)));
  LONGS_EQUAL(status(AARVIS_RX_OK), status(next(2)));
  // A silence longer than the timeout (50 ms): the next frame is INITIAL,
  // whatever its counter (16 lost frames look like none to a 4-bit counter).
  t += 20 * kPeriodUs;
  LONGS_EQUAL(status(AARVIS_RX_INITIAL), status(next(2)));
  const aarvis_rx_counts_t& n = rx.counts[AARVIS_RX_DROGUE_POS];
  LONGS_EQUAL(1, n.wrong_crc);
  LONGS_EQUAL(1, n.wrong_data_id);
  LONGS_EQUAL(1, n.wrong_sequence);
  LONGS_EQUAL(5, n.repeated);
  LONGS_EQUAL(4, n.sync);
  LONGS_EQUAL(2, n.initial);
  LONGS_EQUAL(n.frames, n.accepted + n.repeated + n.wrong_sequence + n.sync + n.wrong_crc +
                            n.wrong_data_id + n.wrong_length + n.bad_value);
}

TEST(RxLibrary, ConsumerStructPairsByCounterAndTracksStaleness) {
  aarvis_rx_t rx;
  CHECK(aarvis_rx_init(&rx, 0x300));
  const std::int64_t t0 = 1'000'000;
  CHECK(feed(rx, pos(4, 2.5), t0) == AARVIS_RX_INITIAL);
  aarvis_rx_output_t out;
  aarvis_rx_get(&rx, t0 + 100, &out);
  CHECK(out.valid);
  LONGS_EQUAL(2500, out.x_mm);
  LONGS_EQUAL(status(AARVIS_RX_INITIAL), status(out.e2e));
  LONGS_EQUAL(100, static_cast<long>(out.age_us));
  CHECK_FALSE(out.sigma_valid);  // no QUALITY of this cycle yet
  CHECK_FALSE(out.pl_valid);
  LONGS_EQUAL(AARVIS_RX_PL_NONE, out.pl_cm[0]);

  DrogueQuality q;
  q.sigma_x_m = 0.012;
  CanFrame f;
  encode(q, 4, IdMap{}, f);
  CHECK(feed(rx, f, t0 + 200) == AARVIS_RX_INITIAL);
  DrogueCriteria c;
  c.latency_valid = false;  // a cycle without a camera frame
  encode(c, 4, IdMap{}, f);
  CHECK(feed(rx, f, t0 + 300) == AARVIS_RX_INITIAL);
  aarvis_rx_get(&rx, t0 + 400, &out);
  LONGS_EQUAL(status(AARVIS_RX_NO_NEW_DATA), status(out.e2e));  // no new POS
  CHECK(out.valid);
  CHECK(out.sigma_valid);
  LONGS_EQUAL(12, out.sigma_mm[0]);
  CHECK_FALSE(out.latency_valid);
  LONGS_EQUAL(AARVIS_RX_LATENCY_NO_FRAME, out.latency_10us);

  // The next POS: QUALITY of cycle 4 no longer pairs with it.
  CHECK(feed(rx, pos(5, 2.4), t0 + kPeriodUs) == AARVIS_RX_OK);
  aarvis_rx_get(&rx, t0 + kPeriodUs, &out);
  LONGS_EQUAL(status(AARVIS_RX_OK), status(out.e2e));
  CHECK_FALSE(out.sigma_valid);
  // A refused POS since the last get is reported as such.
  CHECK(feed(rx, pos(5, 2.4), t0 + 2 * kPeriodUs) == AARVIS_RX_REPEATED);
  aarvis_rx_get(&rx, t0 + 2 * kPeriodUs, &out);
  LONGS_EQUAL(status(AARVIS_RX_REPEATED), status(out.e2e));
  CHECK(out.valid);  // the accepted one is still within 50 ms
  // Stale: no accepted POS for longer than the timeout.
  aarvis_rx_get(&rx, t0 + kPeriodUs + 50'001, &out);
  CHECK_FALSE(out.valid);
  LONGS_EQUAL(50'001, static_cast<long>(out.age_us));
  // Coasting is valid, lost / detecting / Valid = 0 are not.
  CHECK(feed(rx, pos(6, 2.3, TrackState::Coasting), t0 + 3 * kPeriodUs) == AARVIS_RX_OK);
  aarvis_rx_get(&rx, t0 + 3 * kPeriodUs, &out);
  CHECK(out.valid);
  CHECK(feed(rx, pos(7, 2.3, TrackState::Lost, false), t0 + 4 * kPeriodUs) == AARVIS_RX_OK);
  aarvis_rx_get(&rx, t0 + 4 * kPeriodUs, &out);
  CHECK_FALSE(out.valid);
  LONGS_EQUAL(AARVIS_RX_STATE_LOST, out.state);
}

// The signal table is what the decoders read: each message's signals tile
// its bits without overlap, and the E2E fields come first.
TEST(RxLibrary, SignalTableIsConsistent) {
  int total = 0;
  for (int m = 0; m < AARVIS_RX_MESSAGE_COUNT; ++m) {
    const aarvis_rx_message_info_t& info = aarvis_rx_messages[m];
    LONGS_EQUAL(data_id(static_cast<MessageType>(m)), info.data_id);
    STRCMP_EQUAL(to_string(static_cast<MessageType>(m)), info.name);
    std::uint64_t covered = 0;
    for (int i = info.first_signal; i < info.first_signal + info.signal_count; ++i) {
      const aarvis_rx_signal_t& s = aarvis_rx_signals[i];
      LONGS_EQUAL(m, s.message);
      const std::uint64_t bits = ((std::uint64_t{1} << s.length) - 1U) << s.start_bit;
      LONGS_EQUAL(0, static_cast<long>((covered & bits) != 0));
      covered |= bits;
      ++total;
    }
    STRCMP_EQUAL("CRC", aarvis_rx_signals[info.first_signal].name);
    STRCMP_EQUAL("Counter", aarvis_rx_signals[info.first_signal + 1].name);
  }
  LONGS_EQUAL(aarvis_rx_signal_count, total);
}

// ICD v2 in the consumer struct: velocity, sample time (staleness on the
// FC's clock once synced), filter restarts, mode, version, node status.
TEST(RxLibrary, IcdTwoFieldsInTheConsumerStruct) {
  aarvis_rx_t rx;
  CHECK(aarvis_rx_init(&rx, 0x300));
  const std::int64_t t0 = 2'000'000'000;  // the FC's clock, us
  CanFrame f = pos(7, 3.0);
  CHECK(feed(rx, f, t0) == AARVIS_RX_INITIAL);
  DrogueVel v;
  v.valid = true;
  v.vx_mps = -0.42;
  v.sigma_vx_mps = 0.05;
  encode(v, 7, IdMap{}, f);
  CHECK(feed(rx, f, t0 + 10) == AARVIS_RX_INITIAL);
  DrogueTime tm;
  tm.sync = TimeSyncState::Synced;
  tm.sample_time_us = static_cast<std::uint32_t>((t0 - 3000) & 0xFFFFFFFF);  // 3 ms before
  tm.filter_resets = 4;
  tm.mode = EstimateMode::Estimate;
  encode(tm, 7, IdMap{}, f);
  CHECK(feed(rx, f, t0 + 20) == AARVIS_RX_INITIAL);
  NodeStatus ns;
  ns.health = NodeHealth::Warning;
  ns.node_id = 42;
  ns.uptime_s = 99;
  encode(ns, 0, IdMap{}, f);
  CHECK(feed(rx, f, t0 + 30) == AARVIS_RX_INITIAL);
  aarvis_rx_output_t out;
  aarvis_rx_get(&rx, t0 + 1000, &out);
  CHECK(out.valid);
  CHECK(out.vel_valid);
  LONGS_EQUAL(-42, out.v_cms[0]);
  LONGS_EQUAL(6, out.sigma_v_cms[0]);  // 0.05 m/s rounded up to 0.06
  CHECK(out.time_valid);
  LONGS_EQUAL(AARVIS_RX_SYNC_SYNCED, out.sync);
  LONGS_EQUAL(4000, static_cast<long>(out.sample_age_us));
  LONGS_EQUAL(4, out.filter_resets);
  LONGS_EQUAL(AARVIS_RX_MODE_ESTIMATE, out.mode);
  LONGS_EQUAL(2, out.icd_version);
  CHECK(out.node_ok);
  LONGS_EQUAL(AARVIS_RX_HEALTH_WARNING, out.node_health);
  LONGS_EQUAL(42, out.node_id);
  // The sample is 51 ms old on the FC's clock although received 48 ms ago
  // (within the reception timeout): stale by the sample time.
  aarvis_rx_get(&rx, t0 + 48'000, &out);
  CHECK(out.time_valid);
  LONGS_EQUAL(51'000, static_cast<long>(out.sample_age_us));
  CHECK_FALSE(out.valid);
  CHECK_FALSE(out.vel_valid);
  // The FC side of TIME_SYNC: what aarvis::icd decodes.
  std::uint8_t d[8];
  aarvis_rx_encode_time_sync(0x123456789ABCULL, 5, d);
  CanFrame ts;
  ts.id = 0x30C;
  ts.dlc = 8;
  std::memcpy(ts.data, d, 8);
  TimeSync dts;
  CHECK(decode(ts, dts) == DecodeStatus::Ok);
  CHECK(dts.previous_tx_time_us == 0x123456789ABCULL);
  LONGS_EQUAL(status(AARVIS_RX_INITIAL), status(feed(rx, ts, t0)));
  LONGS_EQUAL(5, e2e_counter(ts));
}

