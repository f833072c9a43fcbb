#pragma once
// SocketCAN driver (CAN_RAW), non-blocking in both directions.
//  - error frames on (CAN_RAW_ERR_FILTER = CAN_ERR_MASK), mapped to
//    error-active / error-passive / bus-off (see can_logic.hpp);
//  - a full TX queue (ENOBUFS/EAGAIN) or bus-off drops and counts the frame;
//  - RX filtered in the kernel by a fixed list of IDs (CAN_RAW_FILTER);
//  - kernel receive timestamps (SO_TIMESTAMPNS, CLOCK_REALTIME) converted to
//    CLOCK_MONOTONIC at reception (realtime_to_monotonic);
//  - interface down (ENETDOWN): counted, the socket stays bound and traffic
//    resumes when the link is up again; interface gone (ENODEV): the driver
//    re-resolves and rebinds every `reopen_interval_calls` calls.
// No heap: the socket and its fixed filter table are set up in open().
#include <cstddef>
#include <cstdint>

#include "aarvis/hal/can_bus.hpp"

namespace aarvis::hal::lnx {

constexpr std::size_t kMaxCanRxFilters = 16;
// Set in a filter ID for a 29-bit identifier (same bit as Linux CAN_EFF_FLAG).
constexpr std::uint32_t kCanExtendedId = 0x80000000U;

struct SocketCanConfig {
  char interface[16] = "can0";                  // IFNAMSIZ
  std::uint32_t rx_ids[kMaxCanRxFilters] = {};  // exact IDs accepted (| kCanExtendedId)
  std::size_t rx_id_count = 0;                  // 0: accept every ID
  bool error_frames = true;                     // CAN_RAW_ERR_FILTER
  bool kernel_timestamps = true;                // SO_TIMESTAMPNS
  bool receive_own = false;                     // CAN_RAW_RECV_OWN_MSGS (tests)
  int sndbuf_bytes = 0;                         // > 0: SO_SNDBUF (bounds the TX backlog)
  std::uint32_t reopen_interval_calls = 60;     // rebind attempts when the interface is gone
  std::uint32_t max_reads_per_receive = 32;     // bound of the error-frame skip loop
};

enum class CanOpenStatus : std::uint8_t {
  Ok,
  NoSocketCan,  // socket(PF_CAN) failed (EAFNOSUPPORT: no can/can-raw in the kernel)
  NoInterface,  // if_nametoindex failed: no such interface (yet)
  BadConfig,    // interface name too long / empty, too many filters
  SetupFailed,  // setsockopt/bind failed (errno in counters)
};

struct SocketCanCounters {
  std::uint32_t link_down_errors = 0;  // ENETDOWN/ENODEV/ENXIO seen on send/receive
  std::uint32_t reopen_attempts = 0;
  std::uint32_t rx_errors = 0;  // recvmsg errors other than EAGAIN
  std::uint32_t tx_errors = 0;  // send errors other than a full queue
  std::uint32_t bus_off_events = 0;
  std::uint32_t error_passive_events = 0;
  std::uint32_t unconverted_timestamps = 0;  // frames without a kernel stamp
  bool link_up = false;                      // false after a link-down error until traffic works
  int last_errno = 0;
};

class SocketCanBus final : public CanBus {
 public:
  explicit SocketCanBus(const SocketCanConfig& config) noexcept;
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;
  SocketCanBus(SocketCanBus&&) = delete;
  SocketCanBus& operator=(SocketCanBus&&) = delete;

  // Init: socket, options, bind. Safe to call again (closes first). A failing
  // open leaves the bus usable: send() returns Error, receive() false, and
  // the driver retries (every reopen_interval_calls calls).
  CanOpenStatus open() noexcept;
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }

  CanTxResult send(const CanFrame& frame) noexcept override;
  // Returns the next data frame that passed the filter. Error frames read on
  // the way update the state and are not returned. Never blocks.
  bool receive(CanFrame& out) noexcept override;
  CanStatus status() const noexcept override { return status_; }
  SocketCanCounters counters() const noexcept { return counters_; }
  CanOpenStatus last_open_status() const noexcept { return open_status_; }

 private:
  void note_link_down(int err) noexcept;
  void maybe_reopen() noexcept;

  SocketCanConfig config_;
  int fd_ = -1;
  CanStatus status_{};
  SocketCanCounters counters_{};
  CanOpenStatus open_status_ = CanOpenStatus::NoSocketCan;
  std::uint32_t calls_since_reopen_ = 0;
};

const char* to_string(CanOpenStatus s) noexcept;

}  // namespace aarvis::hal::lnx
