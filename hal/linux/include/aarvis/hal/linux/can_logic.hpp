#pragma once
// Pure parts of the SocketCAN driver, kept apart so they are unit-tested on a
// build machine without AF_CAN: error-frame -> controller-state mapping,
// errno -> TX result, kernel (realtime) receive timestamp -> monotonic.
#include <cstdint>

#include "aarvis/hal/can_bus.hpp"

namespace aarvis::hal::lnx {

// The controller state that follows an error frame (can_id with CAN_ERR_FLAG,
// data[8] as in <linux/can/error.h>), starting from `current`:
//  - CAN_ERR_BUSOFF                          -> BusOff
//  - CAN_ERR_RESTARTED, CAN_ERR_CRTL_ACTIVE  -> ErrorActive
//  - CAN_ERR_CRTL_{RX,TX}_PASSIVE            -> ErrorPassive
//  - CAN_ERR_CNT with a counter >= 128       -> ErrorPassive (only raises)
//  - warnings, protocol, ACK, arbitration, transceiver errors: unchanged.
CanControllerState apply_error_frame(CanControllerState current, std::uint32_t can_id,
                                     const std::uint8_t (&data)[8]) noexcept;

// What a failed write(2) on a CAN_RAW socket means for the caller.
//  ENOBUFS, EAGAIN/EWOULDBLOCK -> QueueFull (drop, count, never block)
//  anything else (ENETDOWN, ENXIO, ENODEV, EBADF...) -> Error
CanTxResult classify_send_errno(int err) noexcept;

// True for the errnos that mean the interface is down or gone (keep trying).
bool is_link_down_errno(int err) noexcept;

// SO_TIMESTAMPNS stamps are CLOCK_REALTIME. Converts one to CLOCK_MONOTONIC
// with the offset sampled now (realtime_now - monotonic_now). The result is
// clamped to [.., monotonic_now]: a receive time cannot be in the future (a
// wall-clock step between the frame and the conversion would otherwise move
// it there). Error: the wall-clock slew/step between reception and now.
std::int64_t realtime_to_monotonic(std::int64_t realtime_stamp_ns, std::int64_t realtime_now_ns,
                                   std::int64_t monotonic_now_ns) noexcept;

}  // namespace aarvis::hal::lnx
