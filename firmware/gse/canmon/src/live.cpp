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
#include <cstdio>
#include <cstdlib>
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
std::int64_t realtime_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
std::string time_text_now() {
  char b[48];
  const std::int64_t us = realtime_ns() / 1000;
  (void)std::snprintf(b, sizeof b, "%lld.%06lld", static_cast<long long>(us / 1000000),
                      static_cast<long long>(us % 1000000));
  return b;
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
  const int on = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);  // kernel RX time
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

// Reads one frame (kernel receive time, CLOCK_REALTIME like candump -l).
// 1 frame, 0 nothing/error frame, -1 socket error (errno kept).
int read_frame(int fd, hal::CanFrame& f) {
  can_frame cf{};
  iovec iov{&cf, sizeof cf};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))] = {};
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t got = ::recvmsg(fd, &msg, MSG_DONTWAIT);
  if (got < 0) return errno == EAGAIN || errno == EWOULDBLOCK ? 0 : -1;
  if (got != static_cast<ssize_t>(sizeof cf) || (cf.can_id & CAN_ERR_FLAG) != 0U) return 0;
  f = hal::CanFrame{};
  f.extended = (cf.can_id & CAN_EFF_FLAG) != 0U;
  f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.dlc = (cf.can_id & CAN_RTR_FLAG) != 0U
              ? 0
              : static_cast<std::uint8_t>(cf.can_dlc > 8 ? 8 : cf.can_dlc);
  std::memcpy(f.data, cf.data, f.dlc);
  f.timestamp_ns = realtime_ns();  // without a kernel stamp: the time of reading
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      f.timestamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
    }
  }
  return 1;
}

}  // namespace

int run_live(const std::string& iface, Monitor& mon, std::ostream* line, std::ostream* csv,
             bool view, std::ostream& out, std::string& error) {
  const int fd = open_can(iface, error);
  if (fd < 0) return 1;
  (void)std::signal(SIGINT, on_signal);
  (void)std::signal(SIGTERM, on_signal);
  std::int64_t last_view = 0;
  bool down = false;
  std::uint64_t down_events = 0;
  while (g_stop == 0) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, 100);
    if (n < 0 && errno != EINTR) {
      error = std::string("poll on ") + iface + ": " + std::strerror(errno);
      ::close(fd);
      return 1;
    }
    // A socket error (the interface went down: ENETDOWN) is reported by
    // POLLERR until read; reading it clears it. Without this the loop spun
    // at 100 % CPU for as long as the interface was down.
    if (n > 0 && (p.revents & (POLLIN | POLLERR)) != 0) {
      for (int k = 0; k < 64; ++k) {  // drain what is there, bounded
        hal::CanFrame f;
        const int r = read_frame(fd, f);
        if (r < 0) {
          const int e = errno;
          if (e != ENETDOWN && e != ENXIO && e != ENODEV) {
            error = std::string("read on ") + iface + ": " + std::strerror(e);
            ::close(fd);
            return 1;
          }
          if (!down) {
            down = true;
            ++down_events;
            if (line != nullptr) {
              *line << time_text_now() << " " << iface << " down (" << std::strerror(e)
                    << "), waiting\n";
            }
          }
          ::usleep(50000);
          break;
        }
        if (r == 0) break;
        if (down) {
          down = false;
          if (line != nullptr) *line << time_text_now() << " " << iface << " up again\n";
        }
        mon.on_frame(f, line, csv);
      }
    }
    if (view && now_ns() - last_view > 250000000) {
      last_view = now_ns();
      out << "\033[H\033[2J"
          << "live: " << iface << (down ? " DOWN" : "") << " (Ctrl-C to stop)\n";
      mon.write_summary(out);
      out.flush();
    }
  }
  if (line != nullptr && down_events > 0) {
    *line << "live: " << iface << " went down " << down_events << " time(s)\n";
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

namespace {

std::string counter_file(const std::string& iface) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/aarvis-canmon." + iface +
         ".counter";
}

// Waits up to `ms` for a STATUS_B frame; true with its counters.
bool wait_status_b(int fd, const icd::IdMap& ids, int ms, icd::StatusB& out) {
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(ms) * 1000000;
  const std::uint32_t id = ids.id(icd::MessageType::StatusB);
  while (now_ns() < end) {
    pollfd p{fd, POLLIN, 0};
    const int left = static_cast<int>((end - now_ns()) / 1000000) + 1;
    if (::poll(&p, 1, left) <= 0) continue;
    hal::CanFrame f;
    const int r = read_frame(fd, f);
    if (r < 0) ::usleep(20000);
    if (r == 1 && !f.extended && f.id == id && icd::decode(f, out) == icd::DecodeStatus::Ok) {
      return true;
    }
  }
  return false;
}

}  // namespace

int live_command(const std::string& iface, icd::Command command, int counter, const icd::IdMap& ids,
                 int confirm_ms, std::ostream& out, std::string& error) {
  const int fd = open_can(iface, error);
  if (fd < 0) return 1;
  if (counter < 0) {
    int last = 0;  // none sent yet: start at 1 (the firmware accepts any first counter)
    if (std::FILE* f = std::fopen(counter_file(iface).c_str(), "r")) {
      char text[16] = {};
      if (std::fgets(text, sizeof text, f) != nullptr) {
        char* end = nullptr;
        const long v = std::strtol(text, &end, 10);
        last = end != text && v >= 0 && v <= 15 ? static_cast<int>(v) : 0;
      }
      (void)std::fclose(f);
    }
    counter = (last + 1) % 16;
  }
  icd::StatusB before{};
  // STATUS_B comes at the status rate (5 Hz; slower when the loop overruns).
  const bool have_before = wait_status_b(fd, ids, 4000, before);
  hal::CanFrame f;
  icd::encode(command, static_cast<std::uint8_t>(counter), ids, f);
  can_frame cf{};
  cf.can_id = f.id;
  cf.can_dlc = f.dlc;
  std::memcpy(cf.data, f.data, f.dlc);
  if (::write(fd, &cf, sizeof cf) != static_cast<ssize_t>(sizeof cf)) {
    error = "cannot send on " + iface + ": " + std::strerror(errno);
    ::close(fd);
    return 1;
  }
  if (std::FILE* s = std::fopen(counter_file(iface).c_str(), "w")) {
    (void)std::fprintf(s, "%d\n", counter);
    (void)std::fclose(s);
  }
  out << "sent " << icd::to_string(command) << " (alive counter " << counter << ") on " << iface
      << " at " << time_text_now() << "\n";
  if (!have_before) {
    out << "no STATUS_B on " << iface << " within 4 s before sending: is the firmware running "
        << "(base ID 0x" << std::hex << ids.base_id << std::dec << ")? not confirmed\n";
    ::close(fd);
    return 4;
  }
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(confirm_ms) * 1000000;
  int rc = 4;
  bool verdict = false;
  icd::StatusB after{};
  while (now_ns() < end) {
    const int left = static_cast<int>((end - now_ns()) / 1000000) + 1;
    if (!wait_status_b(fd, ids, left, after)) break;
    if (after.commands_accepted != before.commands_accepted) {
      out << "firmware: accepted (STATUS_B commands accepted " << before.commands_accepted << " -> "
          << after.commands_accepted << ")\n";
      rc = 0;
      verdict = true;
      break;
    }
    if (after.commands_rejected != before.commands_rejected) {
      out << "firmware: REJECTED (STATUS_B commands rejected " << before.commands_rejected << " -> "
          << after.commands_rejected << "): a repeated or old alive counter? retry "
          << "with --counter " << (counter + 8) % 16;
      if (command == icd::Command::RecordStart) {
        out << "; or the sensor has no recorder ([recorder] enabled = false: its summary "
            << "counts the record-start as \"no recorder\")";
      }
      out << "\n";
      verdict = true;
      break;
    }
  }
  if (!verdict) {
    out << "firmware: no verdict in STATUS_B within " << confirm_ms << " ms (not confirmed)\n";
  }
  ::close(fd);
  return rc;
}

}  // namespace aarvis::canmon
