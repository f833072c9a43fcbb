#include "aarvis/recorder/format.hpp"

#include <cstdio>
#include <cstring>

namespace aarvis::recorder {

namespace {
struct Crc32Table {
  std::uint32_t v[256];
  constexpr Crc32Table() : v() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      v[i] = c;
    }
  }
};
constexpr Crc32Table kCrcTable{};
}  // namespace

const char* to_string(Mode m) noexcept { return m == Mode::Roi ? "roi" : "full"; }

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) noexcept {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFU;
  for (std::size_t i = 0; i < n; ++i) c = kCrcTable.v[(c ^ p[i]) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::uint64_t fnv1a64(const void* data, std::size_t n) noexcept {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

void segment_name(std::uint32_t run, std::uint32_t segment, char* out, int cap) noexcept {
  (void)std::snprintf(out, static_cast<std::size_t>(cap), "run-%06u-seg-%06u.arec", run, segment);
}

bool parse_segment_name(const char* name, std::uint32_t& run, std::uint32_t& segment) noexcept {
  // Exactly "run-" 6 digits "-seg-" 6 digits ".arec".
  if (std::strlen(name) != 26 || std::strncmp(name, "run-", 4) != 0 ||
      std::strncmp(name + 10, "-seg-", 5) != 0 || std::strcmp(name + 21, ".arec") != 0) {
    return false;
  }
  std::uint32_t r = 0;
  std::uint32_t s = 0;
  for (int i = 0; i < 6; ++i) {
    const char a = name[4 + i];
    const char b = name[15 + i];
    if (a < '0' || a > '9' || b < '0' || b > '9') return false;
    r = r * 10U + static_cast<std::uint32_t>(a - '0');
    s = s * 10U + static_cast<std::uint32_t>(b - '0');
  }
  run = r;
  segment = s;
  return true;
}

}  // namespace aarvis::recorder
