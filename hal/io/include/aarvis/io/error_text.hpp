#pragma once
// A fixed-size error message: what went wrong, naming the file and the field,
// without heap allocation. Written with printf-style formatting.
#include <cstdarg>
#include <cstdio>

namespace aarvis::io {

class ErrorText {
 public:
  static constexpr int kCapacity = 320;

  // C varargs on purpose: the format attribute lets the compiler check every
  // call's arguments against its format, which a parameter pack would not.
  // NOLINTNEXTLINE(cert-dcl50-cpp)
  __attribute__((format(printf, 2, 3))) void set(const char* fmt, ...) noexcept {
    va_list args;
    va_start(args, fmt);
    (void)std::vsnprintf(text_, sizeof text_, fmt, args);
    va_end(args);
  }
  const char* c_str() const noexcept { return text_; }
  bool empty() const noexcept { return text_[0] == '\0'; }
  void clear() noexcept { text_[0] = '\0'; }

 private:
  char text_[kCapacity] = {};
};

}  // namespace aarvis::io
