#include "aarvis/io/regular_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace aarvis::io {

const char* file_kind(unsigned st_mode) noexcept {
  const auto m = static_cast<mode_t>(st_mode);
  if (S_ISREG(m)) return "a regular file";
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "a special file";
}

int open_regular_file(const char* path, const char* what, ErrorText& error) noexcept {
  // O_NONBLOCK: opening a FIFO for reading must not wait for a writer.
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-vararg)
  const int fd = ::open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    error.set("%s: cannot open the %s (%s)", path, what, std::strerror(errno));
    return -1;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    error.set("%s: cannot open the %s (%s)", path, what, std::strerror(errno));
    (void)::close(fd);
    return -1;
  }
  if (!S_ISREG(st.st_mode)) {
    error.set("%s: the %s is %s, not a regular file", path, what,
              file_kind(static_cast<unsigned>(st.st_mode)));
    (void)::close(fd);
    return -1;
  }
  // A regular file: ordinary blocking reads from here on.
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-vararg)
  const int flags = ::fcntl(fd, F_GETFL);
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-vararg)
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
    error.set("%s: cannot open the %s (%s)", path, what, std::strerror(errno));
    (void)::close(fd);
    return -1;
  }
  return fd;
}

std::FILE* fopen_regular_file(const char* path, const char* what, ErrorText& error) noexcept {
  const int fd = open_regular_file(path, what, error);
  if (fd < 0) return nullptr;
  std::FILE* f = ::fdopen(fd, "rb");
  if (f == nullptr) {
    error.set("%s: cannot open the %s (%s)", path, what, std::strerror(errno));
    (void)::close(fd);
  }
  return f;
}

}  // namespace aarvis::io
