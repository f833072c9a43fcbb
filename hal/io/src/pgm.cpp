#include "aarvis/io/pgm.hpp"

#include <cstdio>

namespace aarvis::io {
namespace {

// RAII for FILE*: closes on every return path.
class File {
 public:
  File(const char* path, const char* mode) noexcept : f_(std::fopen(path, mode)) {}
  ~File() {
    if (f_ != nullptr) (void)std::fclose(f_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  File(File&&) = delete;
  File& operator=(File&&) = delete;
  std::FILE* get() const noexcept { return f_; }
  // Closes explicitly, reporting whether buffered writes reached the file.
  bool close() noexcept {
    const bool ok = f_ != nullptr && std::fclose(f_) == 0;
    f_ = nullptr;
    return ok;
  }

 private:
  std::FILE* f_;
};

// Skips white space and '#' comments; returns the next byte or EOF.
int skip_space_and_comments(std::FILE* f) noexcept {
  int c = std::fgetc(f);
  for (int guard = 0; guard < 1 << 16; ++guard) {  // bounded: a header is small
    if (c == '#') {
      while (c != '\n' && c != EOF) c = std::fgetc(f);
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      c = std::fgetc(f);
    } else {
      return c;
    }
  }
  return EOF;
}

// Reads a positive decimal header field of at most 6 digits.
bool read_field(std::FILE* f, int& value) noexcept {
  int c = skip_space_and_comments(f);
  if (c < '0' || c > '9') return false;
  value = 0;
  int digits = 0;
  while (c >= '0' && c <= '9') {
    if (++digits > 6) return false;
    value = value * 10 + (c - '0');
    c = std::fgetc(f);
  }
  // Exactly one white-space byte ends the last field before the raster.
  return c == ' ' || c == '\t' || c == '\r' || c == '\n';
}

}  // namespace

const char* to_string(PgmStatus s) noexcept {
  switch (s) {
    case PgmStatus::Ok: return "ok";
    case PgmStatus::OpenFailed: return "cannot open";
    case PgmStatus::BadHeader: return "bad header";
    case PgmStatus::TooLarge: return "too large";
    case PgmStatus::Truncated: return "truncated";
    case PgmStatus::WriteFailed: return "write failed";
  }
  return "unknown";
}

PgmStatus read_pgm(const char* path, std::uint8_t* pixels, std::size_t capacity, int& width,
                   int& height, ErrorText& error) noexcept {
  File file(path, "rb");
  if (file.get() == nullptr) {
    error.set("%s: cannot open for reading", path);
    return PgmStatus::OpenFailed;
  }
  std::FILE* f = file.get();
  if (std::fgetc(f) != 'P' || std::fgetc(f) != '5') {
    error.set("%s: not a binary PGM (magic 'P5' expected)", path);
    return PgmStatus::BadHeader;
  }
  int w = 0;
  int h = 0;
  int maxval = 0;
  if (!read_field(f, w) || !read_field(f, h) || !read_field(f, maxval)) {
    error.set("%s: malformed header (width, height, maxval)", path);
    return PgmStatus::BadHeader;
  }
  if (w <= 0 || h <= 0) {
    error.set("%s: header field width/height must be positive, got %dx%d", path, w, h);
    return PgmStatus::BadHeader;
  }
  if (maxval < 1 || maxval > 255) {
    error.set("%s: header field maxval %d is not 8-bit (1..255)", path, maxval);
    return PgmStatus::BadHeader;
  }
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (n > capacity) {
    error.set("%s: %dx%d image exceeds the capacity of %zu pixels", path, w, h, capacity);
    return PgmStatus::TooLarge;
  }
  const std::size_t got = std::fread(pixels, 1, n, f);
  if (got != n) {
    error.set("%s: truncated raster: %zu of %zu bytes", path, got, n);
    return PgmStatus::Truncated;
  }
  width = w;
  height = h;
  return PgmStatus::Ok;
}

PgmStatus write_pgm(const char* path, imaging::ConstImageU8 image, ErrorText& error) noexcept {
  if (image.empty()) {
    error.set("%s: refusing to write an empty image", path);
    return PgmStatus::WriteFailed;
  }
  File file(path, "wb");
  if (file.get() == nullptr) {
    error.set("%s: cannot open for writing", path);
    return PgmStatus::OpenFailed;
  }
  bool ok = std::fprintf(file.get(), "P5\n%d %d\n255\n", image.width(), image.height()) > 0;
  const auto w = static_cast<std::size_t>(image.width());
  for (int y = 0; ok && y < image.height(); ++y) {
    ok = std::fwrite(image.row(y), 1, w, file.get()) == w;
  }
  ok = file.close() && ok;
  if (!ok) {
    error.set("%s: write failed", path);
    return PgmStatus::WriteFailed;
  }
  return PgmStatus::Ok;
}

}  // namespace aarvis::io
