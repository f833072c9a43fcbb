#pragma once
// Integrity reason codes: why a measurement was not published as valid.
// One bit per check, so a frame that failed several says so; the low byte
// holds faults (any set bit: not valid), the high byte monitors that could
// not run on the frame (informational: the protection level then uses the
// unmonitored term, docs/integrity.md).
//
// The pipeline sets the image checks (appearance, rim, pose), the executive
// the checks against the track (innovation, confirmation, protection level).
// DROGUE_INTEGRITY carries the word (docs/icd.md); the replay CSV names it.
#include <cstdint>

namespace aarvis::integrity {

enum Fault : std::uint16_t {
  kFaultAppearance = 1U << 0,   // the tracked region no longer looks like its template
  kFaultRimMismatch = 1U << 1,  // the rim measured in the image disagrees with the ROI side
  kFaultPose = 1U << 2,         // no pose could be computed from what was found
  kFaultInnovation = 1U << 3,   // the position is outside the filter's innovation gate
  kFaultUnconfirmed = 1U << 4,  // a new track, not yet confirmed by consistent measurements
  kFaultProtection = 1U << 5,   // the protection level exceeds the alert limit
  kFaultCentreRatio = 1U << 6,  // the dark centre's size disagrees with the drogue model's ratio
  kFaultImage = 1U << 7,        // the image is no measurement: the executive's image check
                                // refused it (black, saturated, frozen; not processed), or
                                // the probe's outline moved or is not yet verified
  kInfoRimUnmonitored = 1U << 8,         // the rim could not be measured on this frame
  kInfoAppearanceUnmonitored = 1U << 9,  // too few template cells visible to compare
};

inline constexpr std::uint16_t kFaultMask = 0x00FFU;
inline constexpr int kReasonCount = 10;

constexpr bool has_fault(std::uint16_t word) noexcept { return (word & kFaultMask) != 0U; }

// Short name of bit i (0..kReasonCount-1): "appearance", "rim", ...; "?" outside.
const char* reason_name(int bit) noexcept;

// Writes the names of the set bits, '+'-separated ("appearance+innovation"),
// or "none", into out (capacity cap, always terminated). Returns out.
const char* describe(std::uint16_t word, char* out, int cap) noexcept;

}  // namespace aarvis::integrity
