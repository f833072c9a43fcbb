#pragma once
// The arm64-mc board (bsp/arm64-mc): the aarch64 mission computer's devices
// from hal/linux, built from the configuration's [board], [camera] and [can]
// tables at init: V4l2Camera (or a libcamera camera from the factory hook),
// SocketCanBus on the named interface with its RX ID filter, PosixClock, and
// the real-time set-up (apply_realtime, each step degrading with a warning).
// Every bad value or missing device is an error before the loop.
#include <cstdint>
#include <optional>

#include "aarvis/config/config.hpp"
#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/can_bus.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"
#include "aarvis/hal/linux/realtime.hpp"
#include "aarvis/hal/linux/socketcan_bus.hpp"
#include "aarvis/hal/linux/v4l2_camera.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::app {

// camera_backend = "libcamera": the libcamera firmware variant (built with
// AARVIS_WITH_LIBCAMERA) registers a factory before app::run(). It returns a
// camera that lives for the process (init-time storage), or null with the
// reason in `error`. Without one, the board refuses the backend.
using LibcameraFactory = hal::Camera* (*)(const config::Config& config,
                                          io::ErrorText& error) noexcept;
void register_libcamera_factory(LibcameraFactory factory) noexcept;

class Arm64McBoard {
 public:
  // Real-time set-up (unless `realtime` is false), clock, CAN bus, camera.
  // The camera is started once to check the device gives the configured
  // format and size, and stopped again (the loop starts it).
  bool open(const config::Config& config, bool realtime, io::ErrorText& error) noexcept;

  hal::Clock& clock() noexcept { return clock_; }
  hal::Camera& camera() noexcept { return *camera_; }
  hal::CanBus& can() noexcept { return *can_; }

  // Init lines (devices, real-time steps) and the end-of-run driver counters.
  void describe() const noexcept;
  void print_summary() const noexcept;

 private:
  bool open_camera(const config::Config& c, io::ErrorText& error) noexcept;
  bool open_can(const config::Config& c, io::ErrorText& error) noexcept;

  const config::Config* config_ = nullptr;
  hal::lnx::PosixClock clock_;
  std::optional<hal::lnx::V4l2Camera> v4l2_;
  std::optional<hal::lnx::SocketCanBus> can_;
  hal::Camera* camera_ = nullptr;
  hal::lnx::RealtimeReport rt_;
  bool realtime_ = false;
};

}  // namespace aarvis::app
