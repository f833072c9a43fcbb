#pragma once
// Binary PGM (P5, 8-bit) reading and writing: frames, templates, probe masks.
//
// The one PGM reader of the project (the firmware's init, the host-sim
// camera, aarvis-replay's checks, the tools): strict, so that every reader
// agrees on what a file holds. Accepted: a regular file (a FIFO or device
// is refused without blocking), magic "P5", white space and '#' comments
// between the fields, width, height and maxval as plain decimal numbers
// (no sign, no leading zero, at most 6 digits), maxval exactly 255, one
// white-space byte other than CR after maxval, then exactly width*height
// raster bytes and nothing after them. Everything else is refused with a
// message naming the file and the field.
#include <cstddef>
#include <cstdint>

#include "aarvis/imaging/image.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::io {

enum class PgmStatus : std::uint8_t {
  Ok,
  OpenFailed,   // missing, unreadable, or not a regular file (FIFO, directory, device)
  BadHeader,    // magic, a malformed field, size <= 0, maxval != 255, CR LF header
  TooLarge,     // more pixels than the storage holds
  Truncated,    // the raster is shorter than width*height
  ExtraData,    // bytes after the raster (a second image, a shifted header)
  WriteFailed,
};

const char* to_string(PgmStatus s) noexcept;

// The header of a checked file.
struct PgmHeader {
  int width = 0;
  int height = 0;
  std::size_t raster_offset = 0;  // bytes before the raster
};

// Opens `path` and checks everything but the raster's contents: the header
// and that the file holds exactly width*height raster bytes. Cheap (reads
// the header only): what a directory of frames is checked with at init.
PgmStatus read_pgm_header(const char* path, PgmHeader& header, ErrorText& error) noexcept;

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

// Writes an 8-bit P5 file (maxval 255: what read_pgm reads back).
PgmStatus write_pgm(const char* path, imaging::ConstImageU8 image, ErrorText& error) noexcept;

}  // namespace aarvis::io
