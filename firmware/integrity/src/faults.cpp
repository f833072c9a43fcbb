#include "aarvis/integrity/faults.hpp"

#include <cstdio>

namespace aarvis::integrity {

const char* reason_name(int bit) noexcept {
  static const char* const kNames[kReasonCount] = {
      "appearance",  "rim",         "pose", "innovation", "unconfirmed",
      "protection",  "centre",      "image", "rim-unmonitored", "appearance-unmonitored"};
  return bit >= 0 && bit < kReasonCount ? kNames[bit] : "?";
}

const char* describe(std::uint16_t word, char* out, int cap) noexcept {
  if (out == nullptr || cap <= 0) return out;
  out[0] = '\0';
  int used = 0;
  for (int bit = 0; bit < kReasonCount; ++bit) {
    if ((word & (1U << bit)) == 0U) continue;
    const int n = std::snprintf(out + used, static_cast<std::size_t>(cap - used), "%s%s",
                                used > 0 ? "+" : "", reason_name(bit));
    if (n < 0 || n >= cap - used) break;  // truncated: what fits stays terminated
    used += n;
  }
  if (used == 0) (void)std::snprintf(out, static_cast<std::size_t>(cap), "none");
  return out;
}

}  // namespace aarvis::integrity
