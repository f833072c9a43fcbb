#include "toml_subset.hpp"

namespace aarvis::config {

namespace {

constexpr std::size_t kMaxNumberChars = 32;

bool is_digit(char c) noexcept { return c >= '0' && c <= '9'; }
bool is_hex(char c) noexcept {
  return is_digit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
bool is_bare(char c) noexcept {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || is_digit(c) || c == '_' || c == '-';
}
bool is_space(char c) noexcept { return c == ' ' || c == '\t'; }
// Printable 7-bit ASCII.
bool is_print(char c) noexcept {
  const auto u = static_cast<unsigned char>(c);
  return u >= 0x20U && u < 0x7FU;
}

// One pass over the text; every loop advances the cursor, so the scan is
// bounded by the text's length.
class Scanner {
 public:
  Scanner(const char* s, std::size_t n) noexcept : s_(s), n_(n) {}

  bool run() noexcept {
    while (i_ < n_) {
      if (!line()) return false;
    }
    return true;
  }
  int line_number() const noexcept { return line_; }
  int column() const noexcept { return static_cast<int>(i_ - line_start_) + 1; }
  const char* what() const noexcept { return what_; }

 private:
  char peek(std::size_t ahead = 0) const noexcept {
    return i_ + ahead < n_ ? s_[i_ + ahead] : '\0';
  }
  bool at_end() const noexcept { return i_ >= n_; }
  bool fail(const char* what) noexcept {
    what_ = what;
    return false;
  }
  void skip_space() noexcept {
    while (!at_end() && is_space(s_[i_])) ++i_;
  }

  // One line, including its end of line.
  bool line() noexcept {
    skip_space();
    const char c = peek();
    if (c == '[') {
      if (!header()) return false;
    } else if (is_bare(c)) {
      if (!key_value()) return false;
    } else if (c != '#' && c != '\r' && c != '\n' && !at_end()) {
      return fail(is_print(c) ? "expected a key, a [table] header or a comment"
                              : "a byte that is not printable ASCII");
    }
    skip_space();
    if (peek() == '#' && !comment()) return false;
    return end_of_line();
  }

  bool end_of_line() noexcept {
    if (at_end()) return true;
    if (peek() == '\r' && peek(1) == '\n') ++i_;
    if (peek() != '\n') {
      return fail(is_print(peek()) ? "unexpected text after the value (one key = value per line)"
                                   : "a byte that is not printable ASCII");
    }
    ++i_;
    ++line_;
    line_start_ = i_;
    return true;
  }

  bool comment() noexcept {
    ++i_;  // '#'
    while (!at_end() && (is_print(s_[i_]) || s_[i_] == '\t')) ++i_;
    return true;  // end_of_line() judges what stopped it
  }

  bool key() noexcept {
    if (!is_bare(peek())) return fail("expected a bare key [A-Za-z0-9_-]");
    while (!at_end() && is_bare(s_[i_])) ++i_;
    return true;
  }

  bool header() noexcept {
    ++i_;  // '['
    if (peek() == '[') return fail("arrays of tables [[...]] are not used by the configuration");
    skip_space();
    if (!key()) return false;
    skip_space();
    if (peek() != ']') return fail("a table header is [name], one bare key");
    ++i_;
    return true;
  }

  bool key_value() noexcept {
    if (!key()) return false;
    skip_space();
    if (peek() != '=') return fail("expected '=' after the key (bare keys only, not dotted)");
    ++i_;
    skip_space();
    if (peek() == '[') return array();
    return scalar();
  }

  bool array() noexcept {
    ++i_;  // '['
    skip_space();
    if (peek() == ']') {
      ++i_;
      return true;
    }
    // Each element advances the cursor by at least one character.
    while (!at_end()) {
      if (!scalar()) return false;
      skip_space();
      if (peek() == ',') {
        ++i_;
        skip_space();
      } else if (peek() != ']') {
        return fail("expected ',' or ']' in a one-line array of scalars");
      }
      if (peek() == ']') {
        ++i_;
        return true;
      }
    }
    return fail("unterminated array");
  }

  bool scalar() noexcept {
    const char c = peek();
    if (c == '"') return basic_string();
    if (c == '\'') return literal_string();
    if (word("true") || word("false") || word("inf") || word("nan")) return terminated();
    if (c == '+' || c == '-' || is_digit(c)) return number();
    if (at_end() || c == '\r' || c == '\n')
      return fail("missing value (an array closes on its line)");
    return fail(c == '[' ? "nested arrays are not used by the configuration"
                         : "expected a value: \"string\", 'string', true, false or a number");
  }

  // The keyword at the cursor, followed by a value terminator.
  bool word(const char* w) noexcept {
    std::size_t k = 0;
    for (; w[k] != '\0'; ++k) {
      if (peek(k) != w[k]) return false;
    }
    i_ += k;
    return true;
  }
  // After a scalar: a space, ',', ']', '#', or the end of the line.
  bool terminated() noexcept {
    const char c = peek();
    if (at_end() || is_space(c) || c == ',' || c == ']' || c == '#' || c == '\r' || c == '\n') {
      return true;
    }
    return fail("malformed value");
  }

  bool basic_string() noexcept {
    ++i_;  // '"'
    if (peek() == '"' && peek(1) == '"') return fail("multi-line strings are not used");
    while (!at_end()) {
      const char c = s_[i_];
      if (c == '"') {
        ++i_;
        return terminated();
      }
      if (c == '\\') {
        const char e = peek(1);
        if (e != 'b' && e != 't' && e != 'n' && e != 'f' && e != 'r' && e != '"' && e != '\\') {
          return fail("string escape other than \\b \\t \\n \\f \\r \\\" \\\\");
        }
        i_ += 2;
        continue;
      }
      if (!is_print(c) && c != '\t') return fail("unterminated string, or a non-ASCII byte in it");
      ++i_;
    }
    return fail("unterminated string");
  }

  bool literal_string() noexcept {
    ++i_;  // '\''
    if (peek() == '\'' && peek(1) == '\'') return fail("multi-line strings are not used");
    while (!at_end()) {
      const char c = s_[i_];
      if (c == '\'') {
        ++i_;
        return terminated();
      }
      if (!is_print(c) && c != '\t') return fail("unterminated string, or a non-ASCII byte in it");
      ++i_;
    }
    return fail("unterminated string");
  }

  // digits := [0-9] ('_'? [0-9])*, at the cursor; false if none.
  bool digits(bool hex) noexcept {
    auto ok = [hex](char c) { return hex ? is_hex(c) : is_digit(c); };
    if (!ok(peek())) return false;
    while (!at_end()) {
      if (ok(s_[i_])) {
        ++i_;
      } else if (s_[i_] == '_' && ok(peek(1))) {
        i_ += 2;
      } else {
        break;
      }
    }
    return true;
  }

  bool number() noexcept {
    const std::size_t start = i_;
    const bool sign = peek() == '+' || peek() == '-';
    if (sign) {
      ++i_;
      if (word("inf") || word("nan")) return terminated();
    }
    if (!sign && peek() == '0' && peek(1) == 'x') {
      i_ += 2;
      if (!digits(true)) return fail("malformed hexadecimal integer");
    } else {
      const bool leading_zero = peek() == '0';
      if (!digits(false)) return fail("malformed number");
      if (leading_zero && i_ - start - (sign ? 1U : 0U) > 1U) {
        return fail("leading zeros in a number");
      }
      if (peek() == '.') {
        ++i_;
        if (!digits(false)) return fail("malformed number: digits must follow '.'");
      }
      if (peek() == 'e' || peek() == 'E') {
        ++i_;
        if (peek() == '+' || peek() == '-') ++i_;
        if (!digits(false)) return fail("malformed number: digits must follow the exponent");
      }
    }
    if (i_ - start > kMaxNumberChars) return fail("number longer than 32 characters");
    return terminated();
  }

  const char* s_;
  std::size_t n_;
  std::size_t i_ = 0;
  std::size_t line_start_ = 0;
  int line_ = 1;
  const char* what_ = "";
};

}  // namespace

bool check_toml_subset(const char* name, const char* text, std::size_t n,
                       io::ErrorText& error) noexcept {
  Scanner scan(text, n);
  if (scan.run()) return true;
  error.set("%s:%d: TOML syntax error: %s (column %d)", name, scan.line_number(), scan.what(),
            scan.column());
  return false;
}

}  // namespace aarvis::config
