// E2E protection: CRC-8H2F golden vectors, the protected frame layout and the
// receiver-side checker's classification of injected loss, repeats and corruption.
#include <cstring>

#include "CppUTest/TestHarness.h"
#include "aarvis/icd/e2e.hpp"
#include "aarvis/icd/messages.hpp"
#include "alloc_guard.hpp"

using aarvis::hal::CanFrame;
using namespace aarvis::icd;

namespace {

std::uint8_t crc_of(const char* text) {
  return crc8h2f(reinterpret_cast<const std::uint8_t*>(text), std::strlen(text));
}

constexpr std::int64_t kPeriod = 16666667;

CanFrame pos_frame(std::uint8_t counter, std::int64_t t_ns, double x = 1.0) {
  DroguePos p;
  p.x_m = x;
  p.state = TrackState::Tracking;
  p.valid = true;
  CanFrame f;
  encode(p, counter, IdMap{}, f);
  f.timestamp_ns = t_ns;
  return f;
}

}  // namespace

TEST_GROUP(Crc8h2f){};

// Check values of CRC-8H2F as published for AUTOSAR's CRC library.
TEST(Crc8h2f, GoldenVectors) {
  LONGS_EQUAL(0xDF, crc_of("123456789"));
  const std::uint8_t v1[] = {0x00, 0x00, 0x00, 0x00};
  const std::uint8_t v2[] = {0xF2, 0x01, 0x83};
  const std::uint8_t v3[] = {0x0F, 0xAA, 0x00, 0x55};
  const std::uint8_t v4[] = {0x00, 0xFF, 0x55, 0x11};
  const std::uint8_t v5[] = {0x33, 0x22, 0x55, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE, 0xFF};
  const std::uint8_t v6[] = {0x92, 0x6B, 0x55};
  const std::uint8_t v7[] = {0xFF, 0xFF, 0xFF, 0xFF};
  LONGS_EQUAL(0x12, crc8h2f(v1, sizeof v1));
  LONGS_EQUAL(0xC2, crc8h2f(v2, sizeof v2));
  LONGS_EQUAL(0xC6, crc8h2f(v3, sizeof v3));
  LONGS_EQUAL(0x77, crc8h2f(v4, sizeof v4));
  LONGS_EQUAL(0x11, crc8h2f(v5, sizeof v5));
  LONGS_EQUAL(0x33, crc8h2f(v6, sizeof v6));
  LONGS_EQUAL(0x6C, crc8h2f(v7, sizeof v7));
  LONGS_EQUAL(0x00, crc8h2f(v1, 0));  // empty input: init ^ xorout
}

// The E2E CRC is the CRC over bytes 1..7 followed by the data ID.
TEST(Crc8h2f, E2eCrcCoversPayloadThenDataId) {
  const std::uint8_t frame[8] = {0x00, 0xA5, 0xD2, 0x04, 0x0C, 0xFE, 0xFA, 0x00};
  const std::uint8_t seq[8] = {0xA5, 0xD2, 0x04, 0x0C, 0xFE, 0xFA, 0x00, 0xA1};
  LONGS_EQUAL(crc8h2f(seq, 8), e2e_crc(frame, 0xA1));
  LONGS_EQUAL(0xF2, e2e_crc(frame, 0xA1));  // hand-computed (bitwise, python)
  CHECK(e2e_crc(frame, 0xA1) != e2e_crc(frame, 0xA2));
}

TEST(Crc8h2f, EveryDataIdDistinctAndEverySingleBitFlipDetected) {
  for (std::uint8_t i = 0; i < kMessageCount; ++i) {
    for (std::uint8_t j = static_cast<std::uint8_t>(i + 1); j < kMessageCount; ++j) {
      CHECK(kDataIds[i] != kDataIds[j]);
    }
  }
  CanFrame f = pos_frame(3, 0, -2.5);
  for (int byte = 0; byte < 8; ++byte) {
    for (int b = 0; b < 8; ++b) {
      CanFrame g = f;
      g.data[byte] = static_cast<std::uint8_t>(g.data[byte] ^ (1U << b));
      CHECK(e2e_crc(g.data, data_id(MessageType::DroguePos)) != g.data[0]);
    }
  }
}

TEST_GROUP(E2eChecker){};

TEST(E2eChecker, InSequenceFramesAreOkAcrossCounterWrap) {
  E2eChecker c(data_id(MessageType::DroguePos), kPeriod, 0);
  aarvis::test::AllocGuard guard;
  for (int i = 0; i < 40; ++i) {
    const E2eResult r = c.check(pos_frame(static_cast<std::uint8_t>(i & 15), i * kPeriod));
    CHECK(r.status == E2eStatus::Ok);
  }
  LONGS_EQUAL(0, guard.allocations());
  LONGS_EQUAL(40, c.counters().accepted);
  LONGS_EQUAL(0, c.counters().lost);
}

TEST(E2eChecker, CounterJumpReportsLostCount) {
  E2eChecker c(data_id(MessageType::DroguePos), 0, 0);  // counter only
  CHECK(c.check(pos_frame(2, 0)).status == E2eStatus::Ok);
  const E2eResult r = c.check(pos_frame(6, 0));  // 3, 4, 5 missing
  CHECK(r.status == E2eStatus::Lost);
  LONGS_EQUAL(3, r.lost);
  CHECK(r.accepted());
  const E2eResult w = c.check(pos_frame(1, 0));  // 7..15, 0 missing: 10
  LONGS_EQUAL(10, w.lost);
  LONGS_EQUAL(13, c.counters().lost);
  LONGS_EQUAL(2, c.counters().loss_events);
}

TEST(E2eChecker, TimestampsResolveBurstsOfSixteenOrMore) {
  E2eChecker c(data_id(MessageType::DroguePos), kPeriod, 0);
  CHECK(c.check(pos_frame(0, 0)).status == E2eStatus::Ok);
  // 20 frames lost: next counter 21 & 15 = 5, 21 periods later.
  E2eResult r = c.check(pos_frame(5, 21 * kPeriod));
  LONGS_EQUAL(20, r.lost);
  // exactly 16 lost: counter 5 + 17 = 22 & 15 = 6, a delta of 1
  r = c.check(pos_frame(6, 38 * kPeriod));
  LONGS_EQUAL(16, r.lost);
  // with jitter of +-0.4 period no loss is invented
  r = c.check(pos_frame(7, 39 * kPeriod + kPeriod * 4 / 10));
  CHECK(r.status == E2eStatus::Ok);
}

TEST(E2eChecker, RepeatIsStaleDataNotAcceptedAndStuckSenderIsNotLoss) {
  E2eChecker c(data_id(MessageType::DroguePos), kPeriod, 3 * kPeriod);
  CHECK(c.check(pos_frame(9, 0)).status == E2eStatus::Ok);
  CHECK(c.check(pos_frame(9, 0)).status == E2eStatus::Repeated);
  // stuck sender: the same counter every period for 20 periods
  for (int i = 1; i <= 20; ++i) {
    CHECK(c.check(pos_frame(9, i * kPeriod)).status == E2eStatus::Repeated);
  }
  LONGS_EQUAL(21, c.counters().repeated);
  CHECK(c.stale(20 * kPeriod));  // no accepted frame since t = 0
  const E2eResult r = c.check(pos_frame(10, 21 * kPeriod));
  CHECK(r.status == E2eStatus::Ok);
  CHECK_FALSE(c.stale(22 * kPeriod));
  CHECK(c.stale(25 * kPeriod));
}

TEST(E2eChecker, CorruptFrameIsCountedOnceNotAlsoAsLost) {
  E2eChecker c(data_id(MessageType::DroguePos), kPeriod, 0);
  CHECK(c.check(pos_frame(0, 0)).status == E2eStatus::Ok);
  CanFrame bad = pos_frame(1, kPeriod);
  bad.data[4] ^= 0x10;  // bit error
  CHECK(c.check(bad).status == E2eStatus::Corrupt);
  CanFrame crc_bad = pos_frame(2, 2 * kPeriod);
  crc_bad.data[0] ^= 0x01;
  CHECK(c.check(crc_bad).status == E2eStatus::Corrupt);
  const E2eResult r = c.check(pos_frame(3, 3 * kPeriod));
  CHECK(r.status == E2eStatus::Ok);  // two slots consumed by corrupt frames
  LONGS_EQUAL(2, c.counters().corrupt);
  LONGS_EQUAL(0, c.counters().lost);
  const E2eResult r2 = c.check(pos_frame(6, 6 * kPeriod));  // 4, 5 missing
  LONGS_EQUAL(2, r2.lost);
}

TEST(E2eChecker, WrongLengthAndWrongDataId) {
  E2eChecker c(data_id(MessageType::DroguePos), 0, 0);
  CanFrame f = pos_frame(0, 0);
  f.dlc = 7;
  CHECK(c.check(f).status == E2eStatus::WrongLength);
  CanFrame ext = pos_frame(0, 0);
  ext.extended = true;
  CHECK(c.check(ext).status == E2eStatus::WrongLength);
  // a DROGUE_RAW frame (other data ID) arriving on the DROGUE_POS ID
  DrogueRaw raw;
  raw.x_m = 1.0;
  CanFrame masq;
  encode(raw, 0, IdMap{}, masq);
  CHECK(c.check(masq).status == E2eStatus::WrongDataId);
  std::uint8_t found = 0;
  CHECK(find_other_data_id(masq, data_id(MessageType::DroguePos), found));
  LONGS_EQUAL(data_id(MessageType::DrogueRaw), found);
  LONGS_EQUAL(2, c.counters().wrong_length);
  LONGS_EQUAL(1, c.counters().wrong_data_id);
  LONGS_EQUAL(0, c.counters().accepted);
  CHECK(c.stale(0));
}
