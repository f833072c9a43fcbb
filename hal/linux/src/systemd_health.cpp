#include "aarvis/hal/linux/systemd_health.hpp"

#include <sys/socket.h>
#include <sys/types.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace aarvis::hal::lnx {
namespace {

constexpr char kWatchdog[] = "WATCHDOG=1";
constexpr char kReady[] = "READY=1";
constexpr char kStatus[] = "STATUS=";

// Bounded strlen: at most `max` + 1 characters are read.
std::size_t bounded_length(const char* s, std::size_t max) noexcept {
  std::size_t n = 0;
  while (n <= max && s[n] != '\0') ++n;
  return n;
}

// A positive decimal integer that fits in int64 (WATCHDOG_PID, WATCHDOG_USEC).
bool parse_positive(const char* text, std::int64_t& out) noexcept {
  if (text == nullptr || text[0] == '\0') return false;
  constexpr std::int64_t kMax = 0x7fffffffffffffffLL;
  std::int64_t v = 0;
  int i = 0;
  for (; i < 20 && text[i] != '\0'; ++i) {
    const char c = text[i];
    if (c < '0' || c > '9') return false;
    const std::int64_t d = c - '0';
    if (v > (kMax - d) / 10) return false;  // overflow
    v = v * 10 + d;
  }
  if (text[i] != '\0') return false;  // more digits than an int64 holds
  if (v <= 0) return false;
  out = v;
  return true;
}

}  // namespace

std::int64_t parse_watchdog_usec(const char* text) noexcept {
  std::int64_t us = 0;
  if (!parse_positive(text, us)) return 0;
  if (us > 0x7fffffffffffffffLL / 1000) return 0;
  return us * 1000;
}

SystemdHealth::~SystemdHealth() { close(); }

void SystemdHealth::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

NotifyStatus SystemdHealth::init() noexcept {
  return init(std::getenv("NOTIFY_SOCKET"), std::getenv("WATCHDOG_USEC"),
              std::getenv("WATCHDOG_PID"));
}

NotifyStatus SystemdHealth::init(const char* notify_socket, const char* watchdog_usec,
                                 const char* watchdog_pid) noexcept {
  close();
  counters_ = SystemdHealthCounters{};
  healthy_ = -1;
  addr_ = sockaddr_un{};
  addr_len_ = 0;

  watchdog_ns_ = parse_watchdog_usec(watchdog_usec);
  if (watchdog_pid != nullptr && watchdog_pid[0] != '\0') {
    std::int64_t pid = 0;
    if (!parse_positive(watchdog_pid, pid) || pid != static_cast<std::int64_t>(::getpid())) {
      watchdog_ns_ = 0;  // sd_watchdog_enabled(): the watchdog is another process's
    }
  }

  if (notify_socket == nullptr || notify_socket[0] == '\0') {
    init_status_ = NotifyStatus::NoSocket;
    return init_status_;
  }
  constexpr std::size_t kPathMax = sizeof(addr_.sun_path);
  const std::size_t len = bounded_length(notify_socket, kPathMax);
  addr_.sun_family = AF_UNIX;
  if (notify_socket[0] == '/') {
    // Pathname socket: sun_path holds the path and its terminating NUL.
    if (len >= kPathMax) {
      init_status_ = NotifyStatus::BadAddress;
      return init_status_;
    }
    std::memcpy(addr_.sun_path, notify_socket, len);
    addr_len_ = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len + 1);
  } else if (notify_socket[0] == '@') {
    // Abstract socket: a leading NUL, then the name (no terminator; the
    // address length delimits it).
    if (len < 2 || len > kPathMax) {
      init_status_ = NotifyStatus::BadAddress;
      return init_status_;
    }
    addr_.sun_path[0] = '\0';
    std::memcpy(addr_.sun_path + 1, notify_socket + 1, len - 1);
    addr_len_ = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len);
  } else {
    init_status_ = NotifyStatus::BadAddress;  // e.g. "vsock:" (not supported here)
    return init_status_;
  }

  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    counters_.last_errno = errno;
    init_status_ = NotifyStatus::SocketFailed;
    return init_status_;
  }
  fd_ = fd;
  init_status_ = NotifyStatus::Ok;
  return init_status_;
}

bool SystemdHealth::send(const char* message, std::size_t length) noexcept {
  // Unconnected sendto() to the stored address: the kernel resolves the
  // socket on each send, so a notify socket re-created by systemd (daemon
  // re-exec) is found again. MSG_NOSIGNAL: never SIGPIPE.
  const ssize_t n = ::sendto(fd_, message, length, MSG_NOSIGNAL | MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(&addr_), addr_len_);
  if (n == static_cast<ssize_t>(length)) return true;
  ++counters_.send_failures;
  counters_.last_errno = n < 0 ? errno : EMSGSIZE;
  return false;
}

void SystemdHealth::kick_watchdog() noexcept {
  ++counters_.kicks;
  if (fd_ < 0) return;
  if (send(kWatchdog, sizeof(kWatchdog) - 1)) ++counters_.kicks_sent;
}

void SystemdHealth::set_healthy(bool healthy) noexcept {
  const int value = healthy ? 1 : 0;
  if (value == healthy_) return;
  if (healthy_ >= 0) ++counters_.healthy_changes;
  healthy_ = value;
}

bool SystemdHealth::notify_ready() noexcept {
  if (fd_ < 0) return false;
  return send(kReady, sizeof(kReady) - 1);
}

bool SystemdHealth::notify_status(const char* text) noexcept {
  if (fd_ < 0 || text == nullptr) return false;
  constexpr std::size_t kPrefix = sizeof(kStatus) - 1;
  std::memcpy(status_buf_, kStatus, kPrefix);
  std::size_t n = bounded_length(text, kMaxStatusText);
  if (n > kMaxStatusText) {
    n = kMaxStatusText;
    ++counters_.status_truncated;
  }
  std::memcpy(status_buf_ + kPrefix, text, n);
  status_buf_[kPrefix + n] = '\0';
  if (!send(status_buf_, kPrefix + n)) return false;
  ++counters_.status_sent;
  return true;
}

const char* to_string(NotifyStatus s) noexcept {
  switch (s) {
    case NotifyStatus::Ok:
      return "ok";
    case NotifyStatus::NoSocket:
      return "NOTIFY_SOCKET not set (not started by systemd with a notify socket)";
    case NotifyStatus::BadAddress:
      return "NOTIFY_SOCKET is neither an absolute path nor an abstract '@' name of usable length";
    case NotifyStatus::SocketFailed:
      return "socket(AF_UNIX, SOCK_DGRAM) failed";
  }
  return "unknown";
}

}  // namespace aarvis::hal::lnx
