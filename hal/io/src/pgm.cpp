#include "aarvis/io/pgm.hpp"

#include <sys/stat.h>

#include <cstdio>

#include "aarvis/io/regular_file.hpp"

namespace aarvis::io {
namespace {

// RAII for FILE*: closes on every return path.
class File {
 public:
  File() noexcept = default;
  File(const char* path, const char* mode) noexcept : f_(std::fopen(path, mode)) {}
  ~File() {
    if (f_ != nullptr) (void)std::fclose(f_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  File(File&&) = delete;
  File& operator=(File&&) = delete;
  std::FILE* get() const noexcept { return f_; }
  void reset(std::FILE* f) noexcept { f_ = f; }
  // Closes explicitly, reporting whether buffered writes reached the file.
  bool close() noexcept {
    const bool ok = f_ != nullptr && std::fclose(f_) == 0;
    f_ = nullptr;
    return ok;
  }

 private:
  std::FILE* f_ = nullptr;
};

// Opens a regular file for reading (io::fopen_regular_file: a FIFO is
// refused at once instead of blocking forever) and gives its size.
bool open_regular(const char* path, File& file, std::size_t& size, ErrorText& error) noexcept {
  std::FILE* f = fopen_regular_file(path, "PGM file", error);
  if (f == nullptr) return false;
  file.reset(f);
  struct stat st {};
  if (::fstat(::fileno(f), &st) != 0) {
    error.set("%s: cannot read the PGM file's size", path);
    return false;
  }
  size = static_cast<std::size_t>(st.st_size);
  return true;
}

// Skips white space and '#' comments; returns the next byte or EOF, and
// whether anything was skipped (fields must be separated).
int skip_space_and_comments(std::FILE* f, bool& skipped) noexcept {
  skipped = false;
  int c = std::fgetc(f);
  for (int guard = 0; guard < 1 << 16; ++guard) {  // bounded: a header is small
    if (c == '#') {
      while (c != '\n' && c != EOF) c = std::fgetc(f);
      skipped = true;
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      c = std::fgetc(f);
      skipped = true;
    } else {
      return c;
    }
  }
  return EOF;
}

// Reads one header field: a plain decimal number of at most 6 digits, no
// sign, no leading zero ("+640" and "0000640" are not accepted, so no reader
// can disagree on them). Returns the byte after it in `next`.
// `next` holds, on entry, the byte that ended the previous token (0 after the
// magic): a white-space byte there already separates the fields.
bool read_field(std::FILE* f, const char* path, const char* name, int& value, int& next,
                ErrorText& error) noexcept {
  bool skipped = false;
  if (next == '#') {
    for (int c = next; c != '\n' && c != EOF;) c = std::fgetc(f);
    next = '\n';
  }
  int c = skip_space_and_comments(f, skipped);
  skipped = skipped || next == ' ' || next == '\t' || next == '\r' || next == '\n';
  if (!skipped) {
    error.set("%s: header: no white space before field %s", path, name);
    return false;
  }
  if (c < '1' || c > '9') {
    if (c == '0') {
      error.set("%s: header field %s has a leading zero (plain decimal numbers only)", path, name);
    } else if (c == EOF) {
      error.set("%s: header ends before field %s", path, name);
    } else {
      error.set("%s: header field %s starts with '%c', not a digit 1-9 (no sign)", path, name,
                c >= 0x20 && c < 0x7f ? c : '?');
    }
    return false;
  }
  value = 0;
  int digits = 0;
  while (c >= '0' && c <= '9') {
    if (++digits > 6) {
      error.set("%s: header field %s has more than 6 digits", path, name);
      return false;
    }
    value = value * 10 + (c - '0');
    c = std::fgetc(f);
  }
  next = c;
  return true;
}

// Magic, width, height, maxval, the one byte ending the header, and that
// the file's size is exactly header + raster.
PgmStatus parse_header(std::FILE* f, std::size_t file_size, const char* path, PgmHeader& header,
                       ErrorText& error) noexcept {
  if (std::fgetc(f) != 'P' || std::fgetc(f) != '5') {
    error.set("%s: not a binary PGM (magic 'P5' expected)", path);
    return PgmStatus::BadHeader;
  }
  int w = 0;
  int h = 0;
  int maxval = 0;
  int next = 0;
  const bool fields_ok = read_field(f, path, "width", w, next, error) &&
                         read_field(f, path, "height", h, next, error) &&
                         read_field(f, path, "maxval", maxval, next, error);
  if (!fields_ok) return PgmStatus::BadHeader;
  if (next == '\r') {
    error.set("%s: header ends in CR (a CR LF header?): the raster would start one byte late",
              path);
    return PgmStatus::BadHeader;
  }
  if (next != ' ' && next != '\t' && next != '\n') {
    error.set("%s: header field maxval must end with one white-space byte", path);
    return PgmStatus::BadHeader;
  }
  if (maxval != 255) {
    error.set("%s: header field maxval is %d: only 8-bit full-range PGMs (maxval 255) are read "
              "(rescale the image, e.g. pnmdepth 255)",
              path, maxval);
    return PgmStatus::BadHeader;
  }
  const long pos = std::ftell(f);
  if (pos <= 0) {
    error.set("%s: cannot read the header", path);
    return PgmStatus::BadHeader;
  }
  const auto offset = static_cast<std::size_t>(pos);
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const std::size_t have = file_size > offset ? file_size - offset : 0;
  if (have < n) {
    error.set("%s: truncated raster: %zu of %zu bytes", path, have, n);
    return PgmStatus::Truncated;
  }
  if (have > n) {
    error.set("%s: %zu bytes after the %dx%d raster (a second image, or a header that is not "
              "what it seems)",
              path, have - n, w, h);
    return PgmStatus::ExtraData;
  }
  header.width = w;
  header.height = h;
  header.raster_offset = offset;
  return PgmStatus::Ok;
}

}  // namespace

const char* to_string(PgmStatus s) noexcept {
  switch (s) {
    case PgmStatus::Ok: return "ok";
    case PgmStatus::OpenFailed: return "cannot open";
    case PgmStatus::BadHeader: return "bad header";
    case PgmStatus::TooLarge: return "too large";
    case PgmStatus::Truncated: return "truncated";
    case PgmStatus::ExtraData: return "extra data";
    case PgmStatus::WriteFailed: return "write failed";
  }
  return "unknown";
}

PgmStatus read_pgm_header(const char* path, PgmHeader& header, ErrorText& error) noexcept {
  File file;
  std::size_t size = 0;
  if (!open_regular(path, file, size, error)) return PgmStatus::OpenFailed;
  return parse_header(file.get(), size, path, header, error);
}

PgmStatus read_pgm(const char* path, std::uint8_t* pixels, std::size_t capacity, int& width,
                   int& height, ErrorText& error) noexcept {
  File file;
  std::size_t size = 0;
  if (!open_regular(path, file, size, error)) return PgmStatus::OpenFailed;
  PgmHeader hd;
  const PgmStatus s = parse_header(file.get(), size, path, hd, error);
  if (s != PgmStatus::Ok) return s;
  const std::size_t n = static_cast<std::size_t>(hd.width) * static_cast<std::size_t>(hd.height);
  if (n > capacity) {
    error.set("%s: %dx%d image exceeds the capacity of %zu pixels", path, hd.width, hd.height,
              capacity);
    return PgmStatus::TooLarge;
  }
  const std::size_t got = std::fread(pixels, 1, n, file.get());
  if (got != n) {  // the file shrank since fstat
    error.set("%s: truncated raster: %zu of %zu bytes", path, got, n);
    return PgmStatus::Truncated;
  }
  width = hd.width;
  height = hd.height;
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
