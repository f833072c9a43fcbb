// libFuzzer target: io::read_pgm (P5 reader) on arbitrary file contents.
// read_pgm takes a path, so each input is written to a per-process temp file.
// Invariants: no crash / out-of-bounds / UB; on Ok the size fits the storage
// and is positive; on failure the error text is set.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "aarvis/imaging/image.hpp"
#include "aarvis/io/pgm.hpp"

namespace {
char g_path[64];
aarvis::imaging::FixedImage<std::uint8_t, 256, 256> g_image;  // fixed storage, like the firmware
std::uint8_t g_packed[64 * 64];
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (g_path[0] == '\0')
    std::snprintf(g_path, sizeof g_path, "/tmp/aarvis_fuzz_pgm_%d.pgm", getpid());
  std::FILE* f = std::fopen(g_path, "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);

  aarvis::io::ErrorText error;
  int w = -1;
  int h = -1;
  const auto s = aarvis::io::read_pgm(g_path, g_packed, sizeof g_packed, w, h, error);
  if (s == aarvis::io::PgmStatus::Ok) {
    if (w <= 0 || h <= 0 ||
        static_cast<std::size_t>(w) * static_cast<std::size_t>(h) > sizeof g_packed)
      std::abort();
  } else if (error.empty()) {
    std::abort();
  }
  error.clear();
  const auto s2 = aarvis::io::read_pgm(g_path, g_image, error);
  if (s2 == aarvis::io::PgmStatus::Ok) {
    if (g_image.width() <= 0 || g_image.height() <= 0 || g_image.width() > 256 ||
        g_image.height() > 256)
      std::abort();
  }
  return 0;
}
