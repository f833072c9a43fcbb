// libFuzzer target: the FC's C99 receiver library (firmware/icd/receiver).
// The input is a sequence of 13-byte frames: id offset (1 byte, 0..15 from
// base 0x300, so unknown IDs occur), flags (ext, dlc), 8 data bytes, time
// step (1 byte, x 1 ms), control (bit 0: make the CRC right for the ID's
// message, bit 1: then corrupt byte 1, bits 2..3: the counter step). Invariants: no
// crash / UB; per message, the counts partition the frames; every accepted
// payload is one aarvis::icd also decodes (and vice versa for good CRCs);
// the consumer struct is never valid once DROGUE_POS is stale, and its e2e
// status is a known one.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "aarvis/icd/messages.hpp"
#include "aarvis/icd/aarvis_rx.h"

namespace icd = aarvis::icd;

namespace {
bool cpp_decodes(icd::MessageType t, const aarvis::hal::CanFrame& f) {
  switch (t) {
    case icd::MessageType::DroguePos: { icd::DroguePos m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::DrogueQuality: { icd::DrogueQuality m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::DrogueCriteria: { icd::DrogueCriteria m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::DrogueRaw: { icd::DrogueRaw m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::StatusA: { icd::StatusA m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::StatusB: { icd::StatusB m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::StatusC: { icd::StatusC m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::Command: { icd::Command m{}; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::DrogueIntegrity: { icd::DrogueIntegrity m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::DrogueVel: { icd::DrogueVel m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::DrogueTime: { icd::DrogueTime m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::NodeStatus: { icd::NodeStatus m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
    case icd::MessageType::TimeSync: { icd::TimeSync m; return icd::decode(f, m) == icd::DecodeStatus::Ok; }
  }
  return false;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  aarvis_rx_t rx;
  if (aarvis_rx_init(&rx, 0x300) == 0) std::abort();
  std::int64_t t_us = 0;
  std::uint8_t counter[16] = {};
  for (std::size_t at = 0; at + 13 <= size; at += 13) {
    const std::uint8_t* b = data + at;
    aarvis::hal::CanFrame f;
    f.id = 0x300U + (b[0] & 0x0FU);
    f.extended = (b[1] & 0x40U) != 0U;
    f.dlc = static_cast<std::uint8_t>(b[1] & 0x0FU);  // may exceed 8: must be refused
    std::memcpy(f.data, b + 2, 8);
    t_us += static_cast<std::int64_t>(b[10]) * 1000;
    const std::uint8_t ctl = b[11];
    icd::MessageType type{};
    const bool ours = icd::IdMap{}.lookup(f.id, type);
    if (ours && (ctl & 1U) != 0U) {
      const std::uint8_t k = static_cast<std::uint8_t>(f.id - 0x300U);
      counter[k] = static_cast<std::uint8_t>((counter[k] + ((ctl >> 2U) & 3U)) & 0x0FU);
      f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0xF0U) | counter[k]);
      icd::e2e_protect(f, icd::data_id(type), counter[k]);
      f.dlc = (b[1] & 0x80U) != 0U ? f.dlc : 8;
      if ((ctl & 2U) != 0U) f.data[1] ^= b[12];
    }
    const aarvis_rx_status_t s = aarvis_rx_feed(&rx, f.id, f.extended ? 1 : 0, f.dlc, f.data, t_us);
    if (static_cast<int>(s) < 0 || s >= AARVIS_RX_STATUS_COUNT) std::abort();
    if (!ours && s != AARVIS_RX_NOT_ICD) std::abort();
    if (ours && (s == AARVIS_RX_OK || s == AARVIS_RX_OK_SOME_LOST || s == AARVIS_RX_INITIAL) &&
        !cpp_decodes(type, f)) {
      std::abort();  // the library accepted values the firmware's decoder refuses
    }
    if (ours && s == AARVIS_RX_BAD_VALUE && cpp_decodes(type, f)) std::abort();
    aarvis_rx_output_t out;
    if ((ctl & 0x10U) != 0U) {
      aarvis_rx_get(&rx, t_us, &out);
      if (out.valid != 0 && !aarvis_rx_fresh(&rx, AARVIS_RX_DROGUE_POS, t_us)) std::abort();
      if (out.e2e >= AARVIS_RX_STATUS_COUNT) std::abort();
    }
  }
  for (const aarvis_rx_counts_t& n : rx.counts) {
    const std::uint32_t classes = n.accepted + n.repeated + n.wrong_sequence + n.sync + n.wrong_crc +
                                  n.wrong_data_id + n.wrong_length + n.bad_value;
    if (classes != n.frames) std::abort();
  }
  return 0;
}
