#pragma once
// End-to-end protection of every aarvis CAN frame, AUTOSAR E2E Profile 2 style
// (docs/icd.md, "E2E protection"):
//
//   byte 0      CRC-8H2F over bytes 1..7, then over the message's data ID
//   byte 1 0..3 alive counter, 0..15, +1 (mod 16) per transmission
//   byte 1 4..7 and bytes 2..7: the message's signals
//
// CRC-8H2F (AUTOSAR "CRC8H2F", CRC-8/AUTOSAR): polynomial 0x2F, initial value
// 0xFF, final XOR 0xFF, no reflection; check value CRC("123456789") = 0xDF.
// The data ID is never sent; a frame of another message (or of another sender
// using the same CAN ID) fails the CRC. This is Profile 2 with a DataIDList
// whose 16 entries all hold the message's data ID.
#include <cstddef>
#include <cstdint>

#include "aarvis/hal/can_bus.hpp"

namespace aarvis::icd {

using hal::CanFrame;

inline constexpr std::uint8_t kCrcPolynomial = 0x2F;
inline constexpr std::uint8_t kCrcInit = 0xFF;
inline constexpr std::uint8_t kCrcXorOut = 0xFF;
inline constexpr std::uint8_t kFrameLength = 8;
inline constexpr std::uint8_t kCounterModulo = 16;

// CRC-8H2F of `size` bytes (init 0xFF, final XOR 0xFF).
std::uint8_t crc8h2f(const std::uint8_t* data, std::size_t size) noexcept;

// The E2E CRC of an 8-byte payload: CRC-8H2F over data[1..7] followed by data_id.
std::uint8_t e2e_crc(const std::uint8_t (&data)[8], std::uint8_t data_id) noexcept;

// Sets dlc = 8, the counter (low nibble of byte 1; the high nibble is kept)
// and the CRC (byte 0). Bytes 1 (high nibble) to 7 must hold the signals.
void e2e_protect(CanFrame& frame, std::uint8_t data_id, std::uint8_t counter) noexcept;

// The alive counter of a frame (low nibble of byte 1).
constexpr std::uint8_t e2e_counter(const CanFrame& frame) noexcept {
  return static_cast<std::uint8_t>(frame.data[1] & 0x0FU);
}

// Receiver-side classification of one frame.
enum class E2eStatus : std::uint8_t {
  Ok,           // CRC good, counter advanced by exactly 1 (or first frame)
  Lost,         // CRC good, accepted, but `lost` frames before it are missing
  Repeated,     // CRC good, same counter as the last accepted frame: stale data
  Corrupt,      // CRC mismatch (bit error, or a sender with an unknown data ID)
  WrongDataId,  // CRC matches another ICD message's data ID: masquerade / mis-routing
  WrongLength,  // dlc != 8, or an extended-ID frame
};

const char* to_string(E2eStatus status) noexcept;

struct E2eResult {
  E2eStatus status = E2eStatus::Ok;
  std::uint32_t lost = 0;  // frames missing before this one (status Lost)
  bool accepted() const noexcept { return status == E2eStatus::Ok || status == E2eStatus::Lost; }
};

struct E2eCounters {
  std::uint32_t frames = 0;       // every frame checked
  std::uint32_t accepted = 0;     // Ok + Lost
  std::uint32_t lost = 0;         // sum of missing frames
  std::uint32_t loss_events = 0;  // frames with status Lost
  std::uint32_t repeated = 0;
  std::uint32_t corrupt = 0;
  std::uint32_t wrong_data_id = 0;
  std::uint32_t wrong_length = 0;
};

// Per-message receiver checker (one instance per message type; static memory).
//
// Counter rule: with d = (counter - last accepted counter) mod 16, d = 0 is a
// repeat, d = 1 is in sequence, d > 1 means d - 1 frames were lost. A 4-bit
// counter alone cannot see 16 or more consecutive losses; if `period_ns` (the
// message's nominal period) is set, the checker uses the receive timestamps:
// the counter advance is taken as the value d + 16 k (k >= 0) closest to
// (time since the last good-CRC frame / period), exact while the jitter
// stays under 8 periods.
// A rejected frame (corrupt, wrong data ID, wrong length) is taken to occupy
// one counter slot: it is counted in its own class and not again as lost.
// Stale: no accepted frame for longer than `timeout_ns` (see stale()).
class E2eChecker {
 public:
  E2eChecker() = default;
  E2eChecker(std::uint8_t data_id, std::int64_t period_ns, std::int64_t timeout_ns) noexcept
      : data_id_(data_id), period_ns_(period_ns), timeout_ns_(timeout_ns) {}

  // Classifies `frame` (its timestamp_ns is the receive time) and updates the counters.
  E2eResult check(const CanFrame& frame) noexcept;

  // True if no frame was accepted yet, or the last one is older than timeout_ns
  // (never stale when timeout_ns is 0 and a frame was accepted).
  bool stale(std::int64_t now_ns) const noexcept;

  const E2eCounters& counters() const noexcept { return counters_; }
  std::uint8_t data_id() const noexcept { return data_id_; }
  void reset() noexcept;

 private:
  std::uint8_t data_id_ = 0;
  std::int64_t period_ns_ = 0;
  std::int64_t timeout_ns_ = 0;
  bool synced_ = false;
  std::uint8_t last_counter_ = 0;
  std::int64_t last_accepted_ns_ = 0;
  std::int64_t last_good_ns_ = 0;  // last frame with a good CRC (accepted or repeat)
  std::uint32_t rejected_since_accept_ = 0;
  E2eCounters counters_{};
};

// If `frame`'s CRC matches one of the ICD data IDs other than `expected`,
// returns true and that ID in `found` (diagnosis of a wrong data ID).
bool find_other_data_id(const CanFrame& frame, std::uint8_t expected, std::uint8_t& found) noexcept;

}  // namespace aarvis::icd
