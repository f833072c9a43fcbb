#include "aarvis/io/template_bank.hpp"

#include <dirent.h>

#include <cstdio>
#include <cstring>

#include "aarvis/io/pgm.hpp"

namespace aarvis::io {
namespace {

// Closes the directory on every return path.
class Dir {
 public:
  explicit Dir(const char* path) noexcept : d_(opendir(path)) {}
  ~Dir() {
    if (d_ != nullptr) (void)closedir(d_);
  }
  Dir(const Dir&) = delete;
  Dir& operator=(const Dir&) = delete;
  Dir(Dir&&) = delete;
  Dir& operator=(Dir&&) = delete;
  DIR* get() const noexcept { return d_; }

 private:
  DIR* d_;
};

bool has_pgm_suffix(const char* name, std::size_t len) noexcept {
  if (len < 5) return false;
  const char* s = name + len - 4;
  return s[0] == '.' && (s[1] == 'p' || s[1] == 'P') && (s[2] == 'g' || s[2] == 'G') &&
         (s[3] == 'm' || s[3] == 'M');
}

// Bound on directory entries examined (the bank directory is small; this
// only keeps the loop finite on a huge or looping directory).
constexpr int kMaxDirEntries = 1 << 16;

}  // namespace

const char* to_string(BankStatus s) noexcept {
  switch (s) {
    case BankStatus::Ok:
      return "ok";
    case BankStatus::OpenDirFailed:
      return "cannot open directory";
    case BankStatus::Empty:
      return "no .pgm template";
    case BankStatus::TooMany:
      return "too many templates";
    case BankStatus::NameTooLong:
      return "file name too long";
    case BankStatus::TooLarge:
      return "template too large";
    case BankStatus::Unreadable:
      return "unreadable template";
  }
  return "?";
}

imaging::ConstImageU8 TemplateBank::image(int i) const noexcept {
  if (i < 0 || i >= count_) return imaging::ConstImageU8{};
  return images_[i].view();
}

const char* TemplateBank::name(int i) const noexcept {
  if (i < 0 || i >= count_) return "";
  return names_[i];
}

BankStatus load_template_bank(const char* dir, TemplateBank& bank, ErrorText& error) noexcept {
  bank.count_ = 0;
  error.clear();
  Dir d(dir);
  if (d.get() == nullptr) {
    error.set("%s: cannot open the template directory", dir);
    return BankStatus::OpenDirFailed;
  }
  // Collect the .pgm names (insertion into sorted order).
  int n = 0;
  for (int guard = 0; guard < kMaxDirEntries; ++guard) {
    const dirent* e = readdir(d.get());
    if (e == nullptr) break;
    const std::size_t len = std::strlen(e->d_name);
    if (!has_pgm_suffix(e->d_name, len)) continue;
    if (len > static_cast<std::size_t>(kMaxTemplateNameLength)) {
      error.set("%s/%s: file name longer than %d characters", dir, e->d_name,
                kMaxTemplateNameLength);
      return BankStatus::NameTooLong;
    }
    if (n == kMaxBankTemplates) {
      error.set("%s: more than %d .pgm templates", dir, kMaxBankTemplates);
      return BankStatus::TooMany;
    }
    int pos = n;
    while (pos > 0 && std::strcmp(bank.names_[pos - 1], e->d_name) > 0) {
      std::memcpy(bank.names_[pos], bank.names_[pos - 1], sizeof bank.names_[pos]);
      --pos;
    }
    std::memcpy(bank.names_[pos], e->d_name, len + 1);
    ++n;
  }
  if (n == 0) {
    error.set("%s: no .pgm template in the directory", dir);
    return BankStatus::Empty;
  }
  char path[4096];
  for (int i = 0; i < n; ++i) {
    const int w = std::snprintf(path, sizeof path, "%s/%s", dir, bank.names_[i]);
    if (w < 0 || static_cast<std::size_t>(w) >= sizeof path) {
      error.set("%s/%s: path too long", dir, bank.names_[i]);
      return BankStatus::NameTooLong;
    }
    const PgmStatus s = read_pgm(path, bank.images_[i], error);
    if (s == PgmStatus::TooLarge) {
      // Say the limit in sides and why, after what the reader found.
      const char* what = error.empty() ? path : error.c_str();
      char found[ErrorText::kCapacity];
      std::size_t len = 0;
      for (; len + 1 < sizeof found && what[len] != '\0'; ++len) found[len] = what[len];
      found[len] = '\0';
      error.set("%s (a template is at most %dx%d px: the detector's fixed template storage)",
                found, kMaxBankTemplateSide, kMaxBankTemplateSide);
      return BankStatus::TooLarge;
    }
    if (s != PgmStatus::Ok) {
      if (error.empty()) error.set("%s: %s", path, to_string(s));
      return BankStatus::Unreadable;
    }
  }
  bank.count_ = n;
  return BankStatus::Ok;
}

}  // namespace aarvis::io
