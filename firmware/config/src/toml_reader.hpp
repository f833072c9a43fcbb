#pragma once
// The board files' TOML reader (config.cpp, drogue_model_file.cpp): typed,
// ranged lookups whose first failure names the file, the line and the key.
// Private to firmware/config (toml++ is not on anyone else's include path).
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string_view>

// toml++ without exceptions (TOML_EXCEPTIONS 0: toml::parse_result): an
// init-only library that keeps the flight rules.
#ifndef TOML_EXCEPTIONS
#define TOML_EXCEPTIONS 0
#endif
#include <toml++/toml.h>

#include "aarvis/config/config.hpp"
#include "aarvis/io/error_text.hpp"
#include "aarvis/io/regular_file.hpp"
#include "toml_subset.hpp"

namespace aarvis::config::detail {

inline int line_of(const toml::node& n) noexcept { return static_cast<int>(n.source().begin.line); }

inline const char* type_name(toml::node_type t) noexcept {
  switch (t) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    default:
      return "a date/time";
  }
}

class Reader {
 public:
  Reader(const char* file, io::ErrorText& err) noexcept : file_(file), err_(err) {}
  bool ok() const noexcept { return ok_; }

  const toml::table* table(const toml::table& root, const char* name) noexcept {
    if (!ok_) return nullptr;
    const toml::node* n = root.get(std::string_view(name));
    if (n == nullptr) {
      fail("%s: missing table [%s]", file_, name);
      return nullptr;
    }
    if (!n->is_table()) {
      fail("%s:%d: '%s' must be a table, got %s", file_, line_of(*n), name, type_name(n->type()));
      return nullptr;
    }
    return n->as_table();
  }

  // Only the listed keys may appear in table `name` (root if name is null).
  void only(const toml::table& t, const char* name, const char* const* keys, int n) noexcept {
    if (!ok_) return;
    for (const auto& kv : t) {
      bool known = false;
      for (int i = 0; i < n && !known; ++i) known = kv.first.str() == keys[i];
      if (!known) {
        const int line = static_cast<int>(kv.first.source().begin.line);
        if (name == nullptr) {
          fail("%s:%d: unknown table or key '%.*s'", file_, line,
               static_cast<int>(kv.first.str().size()), kv.first.str().data());
        } else {
          fail("%s:%d: unknown key '%s.%.*s'", file_, line, name,
               static_cast<int>(kv.first.str().size()), kv.first.str().data());
        }
        return;
      }
    }
  }

  bool integer(const toml::table& t, const char* tn, const char* key, std::int64_t lo,
               std::int64_t hi, const char* unit, std::int64_t& out) noexcept {
    const toml::node* n = find(t, tn, key, "an integer");
    if (n == nullptr) return false;
    if (!n->is_integer()) return wrong(*n, tn, key, "an integer");
    const std::int64_t v = n->as_integer()->get();
    if (v < lo || v > hi) {
      return fail("%s:%d: '%s.%s' = %lld is out of range [%lld, %lld] %s", file_, line_of(*n), tn,
                  key, static_cast<long long>(v), static_cast<long long>(lo),
                  static_cast<long long>(hi), unit);
    }
    out = v;
    return true;
  }
  bool integer(const toml::table& t, const char* tn, const char* key, int lo, int hi,
               const char* unit, int& out) noexcept {
    std::int64_t v = 0;
    if (!integer(t, tn, key, lo, hi, unit, v)) return false;
    out = static_cast<int>(v);
    return true;
  }
  // Accepts a float or an integer (60 means 60.0); refuses nan and inf.
  bool real(const toml::table& t, const char* tn, const char* key, double lo, double hi,
            const char* unit, double& out, int* line = nullptr) noexcept {
    const toml::node* n = find(t, tn, key, "a number");
    if (n == nullptr) return false;
    if (line != nullptr) *line = line_of(*n);
    double v = 0.0;
    if (n->is_floating_point()) {
      v = n->as_floating_point()->get();
    } else if (n->is_integer()) {
      v = static_cast<double>(n->as_integer()->get());
    } else {
      return wrong(*n, tn, key, "a number");
    }
    if (!std::isfinite(v)) {
      return fail("%s:%d: '%s.%s' must be a finite number, got %g", file_, line_of(*n), tn, key, v);
    }
    if (v < lo || v > hi) {
      return fail("%s:%d: '%s.%s' = %g is out of range [%g, %g] %s", file_, line_of(*n), tn, key, v,
                  lo, hi, unit);
    }
    out = v;
    return true;
  }
  bool boolean(const toml::table& t, const char* tn, const char* key, bool& out) noexcept {
    const toml::node* n = find(t, tn, key, "a boolean");
    if (n == nullptr) return false;
    if (!n->is_boolean()) return wrong(*n, tn, key, "a boolean");
    out = n->as_boolean()->get();
    return true;
  }
  bool string(const toml::table& t, const char* tn, const char* key, char* out, int cap,
              int* line = nullptr) noexcept {
    const toml::node* n = find(t, tn, key, "a string");
    if (n == nullptr) return false;
    if (!n->is_string()) return wrong(*n, tn, key, "a string");
    const std::string_view s = n->as_string()->get();
    if (s.empty()) return fail("%s:%d: '%s.%s' must not be empty", file_, line_of(*n), tn, key);
    if (s.size() >= static_cast<std::size_t>(cap)) {
      return fail("%s:%d: '%s.%s' is longer than %d characters", file_, line_of(*n), tn, key,
                  cap - 1);
    }
    std::memcpy(out, s.data(), s.size());
    out[s.size()] = '\0';
    if (line != nullptr) *line = line_of(*n);
    return true;
  }

  // An array of 1..cap distinct 11-bit CAN IDs.
  void id_array(const toml::table& t, const char* tn, const char* key, int cap, std::uint32_t* out,
                int& count) noexcept {
    const toml::node* n = find(t, tn, key, "an array of CAN IDs");
    if (n == nullptr) return;
    const toml::array* a = n->as_array();
    if (a == nullptr) {
      (void)wrong(*n, tn, key, "an array of CAN IDs");
      return;
    }
    if (a->empty() || a->size() > static_cast<std::size_t>(cap)) {
      (void)fail("%s:%d: '%s.%s' must hold 1 .. %d IDs, has %zu", file_, line_of(*n), tn, key, cap,
                 a->size());
      return;
    }
    int k = 0;
    for (const toml::node& e : *a) {
      if (!e.is_integer()) {
        (void)fail("%s:%d: '%s.%s' element %d must be an integer, got %s", file_, line_of(*n), tn,
                   key, k, type_name(e.type()));
        return;
      }
      const std::int64_t id = e.as_integer()->get();
      if (id < 0 || id > 0x7FF) {
        (void)fail("%s:%d: '%s.%s' element %d = %lld is not an 11-bit CAN ID [0, 0x7FF]", file_,
                   line_of(*n), tn, key, k, static_cast<long long>(id));
        return;
      }
      for (int j = 0; j < k; ++j) {
        if (out[j] == static_cast<std::uint32_t>(id)) {
          (void)fail("%s:%d: '%s.%s' lists 0x%03llX twice", file_, line_of(*n), tn, key,
                     static_cast<unsigned long long>(id));
          return;
        }
      }
      out[k++] = static_cast<std::uint32_t>(id);
    }
    count = k;
  }

  // C varargs for the format attribute (compile-time checked formats).
  // NOLINTNEXTLINE(cert-dcl50-cpp)
  __attribute__((format(printf, 2, 3))) bool fail(const char* fmt, ...) noexcept {
    if (!ok_) return false;
    ok_ = false;
    char buf[io::ErrorText::kCapacity];
    va_list args;
    va_start(args, fmt);
    (void)std::vsnprintf(buf, sizeof buf, fmt, args);
    va_end(args);
    err_.set("%s", buf);
    return false;
  }

 private:
  const toml::node* find(const toml::table& t, const char* tn, const char* key,
                         const char* what) noexcept {
    if (!ok_) return nullptr;
    const toml::node* n = t.get(std::string_view(key));
    if (n == nullptr) {
      fail("%s:%d: [%s] is missing key '%s' (%s)", file_, line_of(t), tn, key, what);
    }
    return n;
  }
  bool wrong(const toml::node& n, const char* tn, const char* key, const char* want) noexcept {
    return fail("%s:%d: '%s.%s' must be %s, got %s", file_, line_of(n), tn, key, want,
                type_name(n.type()));
  }

  const char* file_;
  io::ErrorText& err_;
  bool ok_ = true;
};

// Reads a regular file (a FIFO would block fread until someone writes)
// into text and checks it against the strict TOML subset; n: its length.
inline bool read_checked_text(const char* path, const char* what, ConfigText& text,
                              std::size_t& n, io::ErrorText& error) noexcept {
  std::FILE* f = io::fopen_regular_file(path, what, error);
  if (f == nullptr) return false;
  n = std::fread(text.bytes, 1, sizeof text.bytes, f);
  const bool read_error = std::ferror(f) != 0;
  (void)std::fclose(f);
  if (read_error) {
    error.set("%s: cannot read the %s", path, what);
    return false;
  }
  if (n == sizeof text.bytes) {
    error.set("%s: larger than %zu bytes", path, sizeof text.bytes - 1);
    return false;
  }
  return check_toml_subset(path, text.bytes, n, error);
}

}  // namespace aarvis::config::detail
