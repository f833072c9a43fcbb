#include "aarvis/hal/linux/can_logic.hpp"

#include <linux/can.h>
#include <linux/can/error.h>

#include <cerrno>

namespace aarvis::hal::lnx {

CanControllerState apply_error_frame(CanControllerState current, std::uint32_t can_id,
                                     const std::uint8_t (&data)[8]) noexcept {
  if ((can_id & CAN_ERR_BUSOFF) != 0U) {
    return CanControllerState::BusOff;
  }
  CanControllerState next = current;
  if ((can_id & CAN_ERR_RESTARTED) != 0U) {
    next = CanControllerState::ErrorActive;
  }
  if ((can_id & CAN_ERR_CRTL) != 0U) {
    const std::uint8_t ctrl = data[1];
    if ((ctrl & CAN_ERR_CRTL_ACTIVE) != 0U) {
      next = CanControllerState::ErrorActive;
    }
    if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0U) {
      next = CanControllerState::ErrorPassive;
    }
  }
  // Error counters (kernel >= 6.0 sets CAN_ERR_CNT): TEC data[6], REC data[7].
  if ((can_id & CAN_ERR_CNT) != 0U && next == CanControllerState::ErrorActive &&
      (data[6] >= 128U || data[7] >= 128U)) {
    next = CanControllerState::ErrorPassive;
  }
  return next;
}

CanTxResult classify_send_errno(int err) noexcept {
  if (err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK) {
    return CanTxResult::QueueFull;
  }
  return CanTxResult::Error;
}

bool is_link_down_errno(int err) noexcept {
  return err == ENETDOWN || err == ENODEV || err == ENXIO || err == ENETUNREACH;
}

std::int64_t realtime_to_monotonic(std::int64_t realtime_stamp_ns, std::int64_t realtime_now_ns,
                                   std::int64_t monotonic_now_ns) noexcept {
  const std::int64_t offset = realtime_now_ns - monotonic_now_ns;
  const std::int64_t mono = realtime_stamp_ns - offset;
  return mono > monotonic_now_ns ? monotonic_now_ns : mono;
}

}  // namespace aarvis::hal::lnx
