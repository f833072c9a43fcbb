#pragma once
// Names of the HAL's status values, for logs and the ground tools.
#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/can_bus.hpp"

namespace aarvis::hal {

inline const char* to_string(CameraStatus s) noexcept {
  switch (s) {
    case CameraStatus::Ok: return "ok";
    case CameraStatus::Timeout: return "timeout";
    case CameraStatus::DeviceLost: return "device-lost";
    case CameraStatus::WrongFormat: return "wrong-format";
    case CameraStatus::NotStarted: return "not-started";
    case CameraStatus::Error: return "error";
  }
  return "unknown";
}

inline const char* to_string(CanControllerState s) noexcept {
  switch (s) {
    case CanControllerState::ErrorActive: return "error-active";
    case CanControllerState::ErrorPassive: return "error-passive";
    case CanControllerState::BusOff: return "bus-off";
  }
  return "unknown";
}

}  // namespace aarvis::hal
