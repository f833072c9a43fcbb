#pragma once
// systemd watchdog and status through the sd_notify datagram protocol,
// written by hand (no libsystemd: the aarch64 executables are static).
//  - init() reads NOTIFY_SOCKET once and resolves it into a socket address
//    ("/path": a pathname socket; "@name": an abstract one, leading NUL), and
//    opens one non-blocking AF_UNIX datagram socket; it also reads
//    WATCHDOG_USEC (and WATCHDOG_PID: a watchdog meant for another process
//    is not ours) so the board can check its loop period against it;
//  - kick_watchdog() sends "WATCHDOG=1" with one sendto(): no getenv, no
//    allocation, never blocks (a full queue is a counted send failure);
//  - set_healthy() only keeps the value (and counts its changes): the one
//    status line systemd shows is the board's, once a second, through
//    notify_status() ("STATUS=<text>", the track state; a second writer of
//    STATUS= would overwrite it between two lines);
//  - without NOTIFY_SOCKET (not started by systemd, or no Type=notify /
//    WatchdogSec) every call is a no-op: enabled() says so, and the calls are
//    still counted.
// A send failure (no such socket, systemd gone, queue full) is counted and
// the errno kept; nothing aborts and the next kick tries again.
#include <sys/socket.h>
#include <sys/un.h>

#include <cstddef>
#include <cstdint>

#include "aarvis/hal/health.hpp"

namespace aarvis::hal::lnx {

enum class NotifyStatus : std::uint8_t {
  Ok,            // socket open, address resolved
  NoSocket,      // NOTIFY_SOCKET unset or empty: disabled (no-op)
  BadAddress,    // neither "/path" nor "@name", or too long for sun_path
  SocketFailed,  // socket(AF_UNIX, SOCK_DGRAM) failed (errno in counters)
};

struct SystemdHealthCounters {
  std::uint32_t kicks = 0;            // kick_watchdog() calls (also when disabled)
  std::uint32_t kicks_sent = 0;       // "WATCHDOG=1" datagrams accepted by the kernel
  std::uint32_t status_sent = 0;      // "STATUS=..." datagrams accepted by the kernel
  std::uint32_t status_truncated = 0;  // notify_status() texts cut to kMaxStatusText
  std::uint32_t send_failures = 0;    // sendto() failures, any message
  std::uint32_t healthy_changes = 0;  // set_healthy() values that differed from the last one
  int last_errno = 0;                 // of the last failure (init or send)
};

// WATCHDOG_USEC as systemd writes it: a positive decimal count of
// microseconds. Returns the period in ns, or 0 for null, empty, zero, not a
// number, trailing characters or overflow.
std::int64_t parse_watchdog_usec(const char* text) noexcept;

class SystemdHealth final : public Health {
 public:
  SystemdHealth() noexcept = default;
  ~SystemdHealth() override;
  SystemdHealth(const SystemdHealth&) = delete;
  SystemdHealth& operator=(const SystemdHealth&) = delete;
  SystemdHealth(SystemdHealth&&) = delete;
  SystemdHealth& operator=(SystemdHealth&&) = delete;

  // Init (not on the 60 Hz path): reads NOTIFY_SOCKET, WATCHDOG_USEC and
  // WATCHDOG_PID from the environment. Safe to call again (closes first).
  NotifyStatus init() noexcept;
  // The same with the values given (tests; null = unset). watchdog_pid is
  // WATCHDOG_PID's text: when set and not this process's pid, the period is 0.
  NotifyStatus init(const char* notify_socket, const char* watchdog_usec,
                    const char* watchdog_pid = nullptr) noexcept;
  void close() noexcept;

  // True after a successful init: kicks are sent.
  bool enabled() const noexcept { return fd_ >= 0; }
  NotifyStatus init_status() const noexcept { return init_status_; }
  // WATCHDOG_USEC in ns (0: systemd set no watchdog for this process). The
  // kicks must come well inside it: systemd advises half the period.
  std::int64_t watchdog_period_ns() const noexcept { return watchdog_ns_; }

  void kick_watchdog() noexcept override;
  void set_healthy(bool healthy) noexcept override;
  // Sends "READY=1" (Type=notify units: start-up is complete). Returns false
  // when disabled or the send failed.
  bool notify_ready() noexcept;
  // Sends "STATUS=<text>" (what `systemctl status` shows), the text cut to
  // kMaxStatusText characters (counted) and built in a member buffer: no
  // allocation, one sendto(). Returns false when disabled or the send failed.
  static constexpr std::size_t kMaxStatusText = 200;
  bool notify_status(const char* text) noexcept;

  bool healthy() const noexcept { return healthy_ == 1; }
  SystemdHealthCounters counters() const noexcept { return counters_; }

 private:
  bool send(const char* message, std::size_t length) noexcept;

  int fd_ = -1;
  sockaddr_un addr_{};
  socklen_t addr_len_ = 0;
  std::int64_t watchdog_ns_ = 0;
  int healthy_ = -1;  // -1: never set
  char status_buf_[sizeof("STATUS=") + kMaxStatusText] = {};
  NotifyStatus init_status_ = NotifyStatus::NoSocket;
  SystemdHealthCounters counters_{};
};

const char* to_string(NotifyStatus s) noexcept;

}  // namespace aarvis::hal::lnx
