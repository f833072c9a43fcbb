#pragma once
// CAN bus interface: classic CAN, non-blocking in both directions.
// Implementations: SocketCAN (hal/linux), candump-log writer (hal/sim).
#include <cstdint>

namespace aarvis::hal {

struct CanFrame {
  std::uint32_t id = 0;          // 11-bit (or 29-bit if extended)
  bool extended = false;
  std::uint8_t dlc = 0;          // 0..8
  std::uint8_t data[8] = {};
  std::int64_t timestamp_ns = 0; // monotonic: send time, or kernel receive time
};

enum class CanTxResult : std::uint8_t {
  Sent,
  QueueFull,  // TX queue full (ENOBUFS): the frame is dropped and counted
  BusOff,     // controller is bus-off: dropped and counted
  Error,
};

enum class CanControllerState : std::uint8_t { ErrorActive, ErrorPassive, BusOff };

struct CanStatus {
  CanControllerState state = CanControllerState::ErrorActive;
  bool tx_queue_full = false;   // the last send found the queue full
  std::uint32_t tx_frames = 0;
  std::uint32_t tx_dropped = 0; // frames dropped for a full queue or bus-off
  std::uint32_t rx_frames = 0;
  std::uint32_t error_frames = 0;
  bool link_up = true;               // the interface is up (SocketCAN: IFF_UP)
  std::uint32_t link_down_errors = 0;  // sends refused because the link was down
};


class CanBus {
 public:
  virtual ~CanBus() = default;
  // Interfaces are used through references to one board-owned object.
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;
  CanBus(CanBus&&) = delete;
  CanBus& operator=(CanBus&&) = delete;

 protected:
  CanBus() = default;

 public:
  virtual CanTxResult send(const CanFrame& frame) noexcept = 0;
  // Returns true and fills `out` if a frame was waiting; never blocks.
  virtual bool receive(CanFrame& out) noexcept = 0;
  virtual CanStatus status() const noexcept = 0;
};

}  // namespace aarvis::hal
