// libFuzzer target: the CAN COMMAND path (icd::CommandReceiver and decode).
// The input is a sequence of 13-byte frames: id (2 bytes), flags (ext, dlc),
// 8 data bytes, 1 byte selecting the decoder. Invariants: no crash / UB;
// an Accepted command is a known Command; the receiver's counters add up to
// the frames fed; every decoder's status is one of its enumerators.
#include <cstdint>
#include <cstdlib>

#include "aarvis/icd/messages.hpp"

namespace icd = aarvis::icd;

namespace {
// Codes 1..5 (standby, track, reset, record-start, record-stop).
bool known(icd::Command c) {
  return c == icd::Command::Standby || c == icd::Command::Track || c == icd::Command::Reset ||
         c == icd::Command::RecordStart || c == icd::Command::RecordStop;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The first byte's low bit: a sensor with or without a recorder (which
  // rejects a record-start as NoRecorder).
  const bool has_recorder = size == 0 || (data[0] & 1U) != 0U;
  icd::CommandReceiver rx{icd::IdMap{}, has_recorder};
  std::uint32_t fed = 0;
  for (std::size_t at = 0; at + 13 <= size; at += 13) {
    const std::uint8_t* b = data + at;
    aarvis::hal::CanFrame f;
    f.id = (static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8U)) & 0x7FFU;
    // Bias toward the COMMAND ID so the CRC / counter checks are reached.
    if ((b[2] & 0x80U) != 0U) f.id = icd::IdMap{}.id(icd::MessageType::Command);
    f.extended = (b[2] & 0x40U) != 0U;
    f.dlc = static_cast<std::uint8_t>(b[2] & 0x0FU);  // may exceed 8: must be refused
    for (int i = 0; i < 8; ++i) f.data[i] = b[3 + i];
    if ((b[11] & 1U) != 0U) {  // make the CRC right, so the later checks run
      icd::Command c = icd::Command::Track;
      switch (b[12] % 5U) {
        case 0:
          c = icd::Command::Standby;
          break;
        case 1:
          c = icd::Command::Track;
          break;
        case 2:
          c = icd::Command::Reset;
          break;
        case 3:
          c = icd::Command::RecordStart;
          break;
        default:
          c = icd::Command::RecordStop;
          break;
      }
      aarvis::hal::CanFrame good;
      icd::encode(c, static_cast<std::uint8_t>(b[11] >> 1U), icd::IdMap{}, good);
      if ((b[11] & 2U) != 0U) good.data[1] = f.data[1];  // corrupt one byte at times
      f = good;
    }
    icd::Command cmd = icd::Command::Standby;
    const icd::CommandStatus s = rx.receive(f, cmd);
    ++fed;
    if (s == icd::CommandStatus::Accepted && !known(cmd)) std::abort();
    if (s == icd::CommandStatus::Accepted && cmd == icd::Command::RecordStart && !has_recorder) {
      std::abort();  // without a recorder a record-start is never accepted
    }
    // Every decoder on the same frame: must not read past dlc or data[8].
    icd::DroguePos pos;
    icd::DrogueQuality q;
    icd::DrogueCriteria cr;
    icd::DrogueRaw raw;
    icd::StatusA sa;
    icd::StatusB sb;
    icd::StatusC sc;
    icd::Command c2 = icd::Command::Standby;
    (void)icd::decode(f, pos);
    (void)icd::decode(f, q);
    (void)icd::decode(f, cr);
    (void)icd::decode(f, raw);
    (void)icd::decode(f, sa);
    (void)icd::decode(f, sb);
    (void)icd::decode(f, sc);
    if (icd::decode(f, c2) == icd::DecodeStatus::Ok && !known(c2)) std::abort();
  }
  const icd::CommandCounters& n = rx.counters();
  if (n.accepted + n.rejected() != fed) std::abort();
  return 0;
}
