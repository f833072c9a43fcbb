#include "aarvis/recorder/reader.hpp"

#include <cerrno>
#include <cstring>

namespace aarvis::recorder {

SegmentReader::~SegmentReader() {
  if (f_ != nullptr) (void)std::fclose(f_);
}

bool SegmentReader::open(const char* path, io::ErrorText& error) noexcept {
  (void)std::snprintf(path_, sizeof path_, "%s", path);
  f_ = std::fopen(path, "rb");
  if (f_ == nullptr) {
    error.set("%s: cannot open the recording segment (%s)", path, std::strerror(errno));
    return false;
  }
  return true;
}

ReadStatus SegmentReader::next(RecordFrame& frame, std::uint8_t* buf, std::uint32_t cap) noexcept {
  offset_ = pos_;
  number_ = next_number_;
  have_ = 0;
  want_ = sizeof frame;
  const std::size_t n = std::fread(&frame, 1, sizeof frame, f_);
  if (n == 0 && std::feof(f_) != 0) return ReadStatus::End;
  if (std::ferror(f_) != 0) return ReadStatus::IoError;
  pos_ += n;
  have_ = n;
  if (n < sizeof frame) return ReadStatus::Truncated;
  last_ = frame;
  if (frame.magic != kRecordMagic) return ReadStatus::BadMagic;
  want_ = sizeof frame + static_cast<std::uint64_t>(frame.length);
  if (frame.length > kMaxPayload || frame.length > cap) return ReadStatus::TooLarge;
  const std::size_t p = std::fread(buf, 1, frame.length, f_);
  if (std::ferror(f_) != 0) return ReadStatus::IoError;
  pos_ += p;
  have_ += p;
  if (p < frame.length) return ReadStatus::Truncated;
  got_crc_ = crc32(buf, frame.length);
  if (got_crc_ != frame.crc) return ReadStatus::CrcError;
  ++next_number_;
  return ReadStatus::Ok;
}

bool SegmentReader::read_header(SegmentHeader& out, io::ErrorText& error) noexcept {
  RecordFrame fr;
  alignas(8) std::uint8_t buf[sizeof(SegmentHeader)];
  const ReadStatus s = next(fr, buf, sizeof buf);
  if (s == ReadStatus::End) {
    error.set("%s: empty segment (no header)", path_);
    return false;
  }
  if (s != ReadStatus::Ok) {
    describe(s, error);
    return false;
  }
  if (fr.type != kTypeHeader || fr.length != sizeof(SegmentHeader)) {
    error.set("%s: record 0 at byte 0 is not a segment header (type %u, %u bytes)", path_, fr.type,
              fr.length);
    return false;
  }
  std::memcpy(&out, buf, sizeof out);
  if (out.format_version != kFormatVersion) {
    error.set("%s: segment format version %u, this reader reads %u", path_, out.format_version,
              kFormatVersion);
    return false;
  }
  out.build_id[kIdCapacity - 1] = '\0';
  out.board[sizeof out.board - 1] = '\0';
  out.config_path[kTextCapacity - 1] = '\0';
  out.scenario_dir[kTextCapacity - 1] = '\0';
  return true;
}

void SegmentReader::describe(ReadStatus s, io::ErrorText& error) const noexcept {
  const auto off = static_cast<unsigned long long>(offset_);
  switch (s) {
    case ReadStatus::Ok:
    case ReadStatus::End:
      error.set("%s: complete", path_);
      break;
    case ReadStatus::Truncated:
      error.set("%s: truncated at record %u, byte %llu (%llu of its %llu bytes present)", path_,
                number_, off, static_cast<unsigned long long>(have_),
                static_cast<unsigned long long>(want_));
      break;
    case ReadStatus::BadMagic:
      error.set("%s: record %u at byte %llu: no record marker (0x%08X): not a record boundary",
                path_, number_, off, last_.magic);
      break;
    case ReadStatus::TooLarge:
      error.set("%s: record %u at byte %llu: length %u is beyond the largest record", path_,
                number_, off, last_.length);
      break;
    case ReadStatus::CrcError:
      error.set("%s: record %u at byte %llu: CRC error (payload bytes %llu..%llu, CRC 0x%08X, the "
                "frame says 0x%08X)",
                path_, number_, off, off + sizeof(RecordFrame),
                off + sizeof(RecordFrame) + last_.length - 1U, got_crc_, last_.crc);
      break;
    case ReadStatus::IoError:
      error.set("%s: read error at byte %llu (%s)", path_, off, std::strerror(errno));
      break;
  }
}

}  // namespace aarvis::recorder
