#pragma once
// Binary PGM (P5, 8-bit) reading and writing: frames, templates, probe masks.
//
// read_pgm reads into caller-provided storage of a given capacity; a file
// that is truncated, has a malformed header, a maxval other than 1..255 or
// more pixels than the storage holds is refused with a message naming the
// file and what is wrong. Header comments (# ...) are accepted.
#include <cstddef>
#include <cstdint>

#include "aarvis/imaging/image.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::io {

enum class PgmStatus : std::uint8_t { Ok, OpenFailed, BadHeader, TooLarge, Truncated, WriteFailed };

const char* to_string(PgmStatus s) noexcept;

// Reads `path` into `pixels` (capacity bytes), rows packed (stride = width).
// On success sets width and height.
PgmStatus read_pgm(const char* path, std::uint8_t* pixels, std::size_t capacity, int& width,
                   int& height, ErrorText& error) noexcept;

// Reads into fixed storage, resizing it to the file's size.
template <int MaxW, int MaxH>
PgmStatus read_pgm(const char* path, imaging::FixedImage<std::uint8_t, MaxW, MaxH>& image,
                   ErrorText& error) noexcept {
  // Read packed into a scratch view of the storage, then spread rows to the
  // storage's stride (rows are moved from the last one up, so nothing is
  // overwritten before it is moved).
  if (!image.resize(MaxW, MaxH)) return PgmStatus::TooLarge;
  auto view = image.view();
  int w = 0;
  int h = 0;
  const PgmStatus s = read_pgm(path, view.data(),
                               static_cast<std::size_t>(MaxW) * static_cast<std::size_t>(MaxH), w, h,
                               error);
  if (s != PgmStatus::Ok) return s;
  if (w > MaxW || h > MaxH) {
    error.set("%s: %dx%d exceeds the %dx%d capacity", path, w, h, MaxW, MaxH);
    return PgmStatus::TooLarge;
  }
  for (int y = h - 1; y >= 1; --y) {
    const std::uint8_t* src = view.data() + static_cast<std::ptrdiff_t>(y) * w;
    std::uint8_t* dst = view.row(y);
    for (int x = w - 1; x >= 0; --x) dst[x] = src[x];
  }
  (void)image.resize(w, h);
  return PgmStatus::Ok;
}

// Writes an 8-bit P5 file.
PgmStatus write_pgm(const char* path, imaging::ConstImageU8 image, ErrorText& error) noexcept;

}  // namespace aarvis::io
