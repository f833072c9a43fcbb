#include "live.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <ostream>

#include "monitor.hpp"

namespace aarvis::canmon {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int /*sig*/) { g_stop = 1; }

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Opens a raw CAN socket bound to `iface`; -1 and `error` on failure.
int open_can(const std::string& iface, std::string& error) {
  if (iface.empty() || iface.size() >= IFNAMSIZ) {
    error = "bad SocketCAN interface name '" + iface + "'";
    return -1;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    error = "cannot open a SocketCAN socket for " + iface + ": " + std::strerror(errno) +
            " (is the can/can_raw kernel module available?)";
    return -1;
  }
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    error = "no CAN interface " + iface + ": " + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    error = "cannot bind to " + iface + ": " + std::strerror(errno);
    ::close(fd);
    return -1;
  }
  return fd;
}

}  // namespace

int run_live(const std::string& iface, Monitor& mon, std::ostream* line, std::ostream* csv,
             bool view, std::ostream& out, std::string& error) {
  const int fd = open_can(iface, error);
  if (fd < 0) return 1;
  (void)std::signal(SIGINT, on_signal);
  (void)std::signal(SIGTERM, on_signal);
  std::int64_t last_view = 0;
  while (g_stop == 0) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, 100);
    if (n < 0 && errno != EINTR) {
      error = std::string("poll on ") + iface + ": " + std::strerror(errno);
      ::close(fd);
      return 1;
    }
    if (n > 0 && (p.revents & POLLIN) != 0) {
      can_frame cf{};
      const ssize_t got = ::read(fd, &cf, sizeof cf);
      if (got == static_cast<ssize_t>(sizeof cf) && (cf.can_id & CAN_ERR_FLAG) == 0U) {
        hal::CanFrame f;
        f.extended = (cf.can_id & CAN_EFF_FLAG) != 0U;
        f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
        f.dlc = (cf.can_id & CAN_RTR_FLAG) != 0U
                    ? 0
                    : static_cast<std::uint8_t>(cf.can_dlc > 8 ? 8 : cf.can_dlc);
        std::memcpy(f.data, cf.data, f.dlc);
        f.timestamp_ns = now_ns();
        mon.on_frame(f, line, csv);
      }
    }
    if (view && now_ns() - last_view > 250000000) {
      last_view = now_ns();
      out << "\033[H\033[2J"
          << "live: " << iface << " (Ctrl-C to stop)\n";
      mon.write_summary(out);
      out.flush();
    }
  }
  ::close(fd);
  return 0;
}

bool live_send(const std::string& iface, const hal::CanFrame& frame, std::string& error) {
  const int fd = open_can(iface, error);
  if (fd < 0) return false;
  can_frame cf{};
  cf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U);
  cf.can_dlc = frame.dlc;
  std::memcpy(cf.data, frame.data, frame.dlc);
  const ssize_t n = ::write(fd, &cf, sizeof cf);
  const int e = errno;
  ::close(fd);
  if (n != static_cast<ssize_t>(sizeof cf)) {
    error = "cannot send on " + iface + ": " + std::strerror(e);
    return false;
  }
  return true;
}

}  // namespace aarvis::canmon
