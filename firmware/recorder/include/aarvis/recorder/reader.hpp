#pragma once
// Reads a segment record by record (format.hpp) into the caller's buffer:
// no heap. Each record is checked before it is handed out: its frame's
// magic, its length, that all its bytes are there, its CRC. A segment cut by
// a power loss ends in Truncated ("truncated at record N, byte B"), a
// corrupt record is CrcError / BadMagic at its byte offset; the records
// before either are intact and were handed out. Record 0 is the header.
#include <cstdint>
#include <cstdio>

#include "aarvis/io/error_text.hpp"
#include "aarvis/recorder/format.hpp"

namespace aarvis::recorder {

enum class ReadStatus : std::uint8_t {
  Ok,         // a record in buf
  End,        // the segment ended after a complete record
  Truncated,  // the last record is cut short: its frame or payload is incomplete
  BadMagic,   // no record frame where one must start
  TooLarge,   // the frame's length is beyond kMaxPayload or the caller's buffer
  CrcError,   // the payload's CRC-32 is not the frame's
  IoError,
};

class SegmentReader {
 public:
  SegmentReader() noexcept = default;
  ~SegmentReader();
  SegmentReader(const SegmentReader&) = delete;
  SegmentReader& operator=(const SegmentReader&) = delete;
  SegmentReader(SegmentReader&&) = delete;
  SegmentReader& operator=(SegmentReader&&) = delete;

  bool open(const char* path, io::ErrorText& error) noexcept;
  // The next record: its frame, and its payload in buf (cap bytes).
  ReadStatus next(RecordFrame& frame, std::uint8_t* buf, std::uint32_t cap) noexcept;
  // The header (record 0), read and checked: false with the reason.
  bool read_header(SegmentHeader& out, io::ErrorText& error) noexcept;
  // The byte offset and number of the record last looked at.
  std::uint64_t record_offset() const noexcept { return offset_; }
  std::uint32_t record_number() const noexcept { return number_; }
  // "PATH: truncated at record N, byte B (...)" and the others.
  void describe(ReadStatus s, io::ErrorText& error) const noexcept;
  const char* path() const noexcept { return path_; }

 private:
  std::FILE* f_ = nullptr;
  char path_[1024] = {};
  std::uint64_t pos_ = 0;     // bytes consumed
  std::uint64_t offset_ = 0;  // start of the record last looked at
  std::uint32_t number_ = 0;
  std::uint32_t next_number_ = 0;
  std::uint64_t have_ = 0;    // bytes of that record present (Truncated)
  std::uint64_t want_ = 0;    // bytes it should have
  RecordFrame last_{};
  std::uint32_t got_crc_ = 0;
};

}  // namespace aarvis::recorder
