// libFuzzer target: config::parse (board TOML) on arbitrary text.
// Invariants: no crash / UB; a refused text always says why.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "aarvis/config/config.hpp"

namespace {
char g_text[1 << 16];
aarvis::config::Config g_config;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size >= sizeof g_text) return -1;  // reject: keep the corpus small
  std::memcpy(g_text, data, size);
  g_text[size] = '\0';
  aarvis::io::ErrorText error;
  g_config = aarvis::config::Config{};
  const bool ok = aarvis::config::parse(g_text, "fuzz.toml", "/nonexistent-base",
                                        "/nonexistent-scenario", g_config, error);
  if (!ok && error.empty()) std::abort();
  return 0;
}
