#include "aarvis/hal/linux/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

#include "aarvis/hal/linux/can_logic.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"

namespace aarvis::hal::lnx {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

bool set_opt(int fd, int level, int name, const void* value, socklen_t len) noexcept {
  return setsockopt(fd, level, name, value, len) == 0;
}

std::size_t name_length(const char (&name)[16]) noexcept {
  std::size_t n = 0;
  while (n < sizeof(name) && name[n] != '\0') {
    ++n;
  }
  return n;
}

// Reads the two clocks as close together as possible: the tightest of three
// monotonic/realtime/monotonic brackets (a preemption between the reads
// would otherwise shift the offset by the time it took).
void sample_clock_offset(std::int64_t& realtime_ns, std::int64_t& monotonic_ns) noexcept {
  std::int64_t best_gap = -1;
  for (int i = 0; i < 3; ++i) {
    const std::int64_t m0 = monotonic_now_ns();
    const std::int64_t rt = realtime_now_ns();
    const std::int64_t m1 = monotonic_now_ns();
    if (best_gap < 0 || m1 - m0 < best_gap) {
      best_gap = m1 - m0;
      realtime_ns = rt;
      monotonic_ns = m0 + (m1 - m0) / 2;
    }
  }
}

}  // namespace

SocketCanBus::SocketCanBus(const SocketCanConfig& config) noexcept : config_(config) {
  config_.interface[sizeof(config_.interface) - 1] = '\0';
}

SocketCanBus::~SocketCanBus() { close(); }

void SocketCanBus::close() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  counters_.link_up = false;
}

CanOpenStatus SocketCanBus::open() noexcept {
  close();
  calls_since_reopen_ = 0;
  const std::size_t len = name_length(config_.interface);
  if (len == 0 || len >= sizeof(config_.interface) || config_.rx_id_count > kMaxCanRxFilters) {
    open_status_ = CanOpenStatus::BadConfig;
    return open_status_;
  }
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    counters_.last_errno = errno;
    open_status_ = CanOpenStatus::NoSocketCan;
    return open_status_;
  }
  const unsigned index = if_nametoindex(config_.interface);
  if (index == 0U) {
    counters_.last_errno = errno;
    ::close(fd);
    open_status_ = CanOpenStatus::NoInterface;
    return open_status_;
  }
  bool ok = true;
  if (config_.rx_id_count > 0) {
    can_filter filters[kMaxCanRxFilters] = {};
    for (std::size_t i = 0; i < config_.rx_id_count; ++i) {
      const std::uint32_t id = config_.rx_ids[i];
      const bool ext = (id & kCanExtendedId) != 0U;
      filters[i].can_id = ext ? ((id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (id & CAN_SFF_MASK);
      // Match the ID, the frame format and "not RTR".
      filters[i].can_mask = (ext ? CAN_EFF_MASK : CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    ok = ok && set_opt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters,
                       static_cast<socklen_t>(sizeof(can_filter) * config_.rx_id_count));
  }
  if (config_.error_frames) {
    const can_err_mask_t mask = CAN_ERR_MASK;
    ok = ok && set_opt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof(mask));
  }
  if (config_.receive_own) {
    const int on = 1;
    ok = ok && set_opt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &on, sizeof(on));
  }
  if (config_.kernel_timestamps) {
    const int on = 1;
    ok = ok && set_opt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on));
  }
  if (config_.sndbuf_bytes > 0) {
    ok = ok && set_opt(fd, SOL_SOCKET, SO_SNDBUF, &config_.sndbuf_bytes, sizeof(int));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  ok = ok && bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
  if (!ok) {
    counters_.last_errno = errno;
    ::close(fd);
    open_status_ = CanOpenStatus::SetupFailed;
    return open_status_;
  }
  fd_ = fd;
  counters_.link_up = true;
  status_.state = CanControllerState::ErrorActive;
  open_status_ = CanOpenStatus::Ok;
  return open_status_;
}

void SocketCanBus::note_link_down(int err) noexcept {
  ++counters_.link_down_errors;
  counters_.last_errno = err;
  counters_.link_up = false;
  // A controller brought down and up again restarts error-active; until then
  // link_up = false tells the caller the bus is unusable.
  status_.state = CanControllerState::ErrorActive;
  // ENODEV: the interface was unregistered and the socket unbound; rebind.
  if (err == ENODEV) {
    close();
  }
}

void SocketCanBus::maybe_reopen() noexcept {
  if (fd_ >= 0) {
    return;
  }
  if (++calls_since_reopen_ < config_.reopen_interval_calls) {
    return;
  }
  ++counters_.reopen_attempts;
  static_cast<void>(open());
}

CanTxResult SocketCanBus::send(const CanFrame& frame) noexcept {
  maybe_reopen();
  if (fd_ < 0) {
    ++status_.tx_dropped;
    return CanTxResult::Error;
  }
  if (status_.state == CanControllerState::BusOff) {
    ++status_.tx_dropped;
    return CanTxResult::BusOff;
  }
  can_frame f{};
  f.can_id =
      frame.extended ? ((frame.id & CAN_EFF_MASK) | CAN_EFF_FLAG) : (frame.id & CAN_SFF_MASK);
  f.len = frame.dlc > CAN_MAX_DLEN ? static_cast<std::uint8_t>(CAN_MAX_DLEN) : frame.dlc;
  std::memcpy(f.data, frame.data, sizeof(f.data));
  const ssize_t n = ::write(fd_, &f, sizeof(f));
  if (n == static_cast<ssize_t>(sizeof(f))) {
    ++status_.tx_frames;
    status_.tx_queue_full = false;
    counters_.link_up = true;
    return CanTxResult::Sent;
  }
  const int err = n < 0 ? errno : EIO;
  counters_.last_errno = err;
  ++status_.tx_dropped;
  const CanTxResult r = classify_send_errno(err);
  if (r == CanTxResult::QueueFull) {
    status_.tx_queue_full = true;
    return r;
  }
  if (is_link_down_errno(err)) {
    note_link_down(err);
  } else {
    ++counters_.tx_errors;
  }
  return CanTxResult::Error;
}

bool SocketCanBus::receive(CanFrame& out) noexcept {
  maybe_reopen();
  if (fd_ < 0) {
    return false;
  }
  for (std::uint32_t i = 0; i < config_.max_reads_per_receive; ++i) {
    can_frame f{};
    iovec iov{&f, sizeof(f)};
    alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timespec))] = {};
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EAGAIN || err == EWOULDBLOCK || err == EINTR) {
        return false;
      }
      if (is_link_down_errno(err)) {
        note_link_down(err);
      } else {
        ++counters_.rx_errors;
        counters_.last_errno = err;
      }
      return false;
    }
    if (n != static_cast<ssize_t>(sizeof(f))) {
      ++counters_.rx_errors;  // CAN FD frame on a classic socket cannot happen; be safe
      continue;
    }
    counters_.link_up = true;
    if ((f.can_id & CAN_ERR_FLAG) != 0U) {
      ++status_.error_frames;
      const CanControllerState before = status_.state;
      status_.state = apply_error_frame(before, f.can_id, f.data);
      if (status_.state != before) {
        if (status_.state == CanControllerState::BusOff) {
          ++counters_.bus_off_events;
        } else if (status_.state == CanControllerState::ErrorPassive) {
          ++counters_.error_passive_events;
        }
      }
      continue;
    }
    const std::int64_t mono_now = monotonic_now_ns();
    std::int64_t stamp = mono_now;
    bool stamped = false;
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        const std::int64_t rt = static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec;
        std::int64_t rt_now = 0;
        std::int64_t mono_at = 0;
        sample_clock_offset(rt_now, mono_at);
        stamp = realtime_to_monotonic(rt, rt_now, mono_at);
        stamped = true;
      }
    }
    if (!stamped) {
      ++counters_.unconverted_timestamps;
    }
    out.extended = (f.can_id & CAN_EFF_FLAG) != 0U;
    out.id = out.extended ? (f.can_id & CAN_EFF_MASK) : (f.can_id & CAN_SFF_MASK);
    out.dlc = f.len > CAN_MAX_DLEN ? static_cast<std::uint8_t>(CAN_MAX_DLEN) : f.len;
    std::memcpy(out.data, f.data, sizeof(out.data));
    out.timestamp_ns = stamp;
    ++status_.rx_frames;
    return true;
  }
  return false;
}

const char* to_string(CanOpenStatus s) noexcept {
  switch (s) {
    case CanOpenStatus::Ok:
      return "ok";
    case CanOpenStatus::NoSocketCan:
      return "no-socketcan";
    case CanOpenStatus::NoInterface:
      return "no-interface";
    case CanOpenStatus::BadConfig:
      return "bad-config";
    case CanOpenStatus::SetupFailed:
      return "setup-failed";
  }
  return "unknown";
}

}  // namespace aarvis::hal::lnx
