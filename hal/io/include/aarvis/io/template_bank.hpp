#pragma once
// The detector's reference templates: K grey drogue crops, one 8-bit PGM file
// each, in one directory (see docs/templates.md). Read at init into fixed
// storage; the firmware then hands each image to Detector::add_template.
//
// Files ending in ".pgm" are loaded in byte-wise sorted name order (so
// "t01.pgm" < "t02.pgm"); other files are ignored. Refused, with a message
// naming the directory or the file: a directory that cannot be opened, one
// with no .pgm file, more than kMaxBankTemplates files, a file name longer
// than kMaxTemplateNameLength, a template larger than kMaxBankTemplateSide on
// either side, and any unreadable or malformed PGM.
#include <cstdint>

#include "aarvis/imaging/image.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::io {

// Match aarvis::detector::kMaxTemplates / kMaxTemplateSide (the io library
// does not depend on the detector; the detector refuses larger ones again).
inline constexpr int kMaxBankTemplates = 16;
inline constexpr int kMaxBankTemplateSide = 512;
inline constexpr int kMaxTemplateNameLength = 127;

enum class BankStatus : std::uint8_t {
  Ok,
  OpenDirFailed,
  Empty,
  TooMany,
  NameTooLong,
  TooLarge,
  Unreadable
};

const char* to_string(BankStatus s) noexcept;

class TemplateBank {
 public:
  int count() const noexcept { return count_; }
  // Image i (0 <= i < count()), or an empty view.
  imaging::ConstImageU8 image(int i) const noexcept;
  // File name of image i (without the directory), or "".
  const char* name(int i) const noexcept;

 private:
  friend BankStatus load_template_bank(const char* dir, TemplateBank& bank,
                                       ErrorText& error) noexcept;
  imaging::FixedImage<std::uint8_t, kMaxBankTemplateSide, kMaxBankTemplateSide>
      images_[kMaxBankTemplates];
  char names_[kMaxBankTemplates][kMaxTemplateNameLength + 1] = {};
  int count_ = 0;
};

// Loads every .pgm file of dir into bank (replacing its contents). On any
// error the bank is left empty and error says what and where.
BankStatus load_template_bank(const char* dir, TemplateBank& bank, ErrorText& error) noexcept;

}  // namespace aarvis::io
