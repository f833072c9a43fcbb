#pragma once
// The arm64-mc board: the aarch64 mission computer's devices from hal/linux,
// built from the configuration's [board], [camera] and [can] tables at init:
// V4l2Camera (or a libcamera camera from the factory the libcamera variant
// hands in), SocketCanBus on the named interface with its RX ID filter,
// PosixClock, the systemd watchdog and status line (SystemdHealth and
// ServiceStatus, no-ops without NOTIFY_SOCKET), and the real-time set-up (apply_realtime, each step
// degrading with a warning). Every bad value or missing device is an error
// before the loop.
#include <cstdint>
#include <optional>

#include "aarvis/app/board_port.hpp"
#include "aarvis/bsp/service_status.hpp"
#include "aarvis/config/config.hpp"
#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/can_bus.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"
#include "aarvis/hal/linux/realtime.hpp"
#include "aarvis/hal/linux/socketcan_bus.hpp"
#include "aarvis/hal/linux/systemd_health.hpp"
#include "aarvis/hal/linux/v4l2_camera.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::bsp {

// camera_backend = "libcamera": the libcamera firmware variant (built with
// AARVIS_WITH_LIBCAMERA) constructs the board with a factory. It returns a
// camera that lives for the process (init-time storage), or null with the
// reason in `error`. Without one, the board refuses the backend.
// `storage` is the context the board was given with the factory (the
// variant's camera object, owned by its main()).
using LibcameraFactory = hal::Camera* (*)(void* storage, const config::Config& config,
                                          io::ErrorText& error) noexcept;

class Arm64McBoard final : public app::BoardPort {
 public:
  explicit Arm64McBoard(LibcameraFactory libcamera = nullptr,
                        void* libcamera_storage = nullptr) noexcept
      : libcamera_(libcamera), libcamera_storage_(libcamera_storage) {}

  const char* name() const noexcept override { return "arm64-mc"; }
  int check_options(const app::Options& /*options*/,
                    io::ErrorText& /*error*/) const noexcept override {
    return 0;
  }
  // Refuses the simulator's options (real devices only).
  bool prepare(const app::Options& options, io::ErrorText& error) noexcept override;
  // Real-time set-up (unless --no-rt), clock, CAN bus, camera, watchdog. The
  // camera is started once to check the device gives the configured format
  // and size, and stopped again (the loop starts it).
  bool open(const app::Options& options, const config::Config& config,
            io::ErrorText& error) noexcept override;
  hal::Board hal() noexcept override { return hal::Board{clock_, *camera_, *can_, health_}; }
  // --duration is time on the monotonic clock: a cycle that overruns skips
  // periods, so a cycle count would run longer than asked.
  void plan_run(const app::Options& options, const config::Config& config, std::int64_t& max_cycles,
                std::int64_t& run_ns) const noexcept override;
  // Init lines (devices, real-time steps) and the end-of-run driver counters.
  void describe(const app::Options& options, const app::InitFacts& facts) const noexcept override;
  // READY=1 to systemd (a no-op without NOTIFY_SOCKET): init succeeded, the
  // camera and CAN are up, the loop starts next.
  void ready() noexcept override;
  // STATUS=<track state ...> to systemd once a second (ServiceStatus).
  void after_cycle(const executive::CycleRecord& record) noexcept override;
  // The recorder's dropped records go on the STATUS= line.
  void recorder_ready(const recorder::Recorder& recorder) noexcept override {
    recorder_ = &recorder;
  }
  void print_summary(const app::Options& options) const noexcept override;

 private:
  bool open_camera(const config::Config& c, io::ErrorText& error) noexcept;
  bool open_can(const config::Config& c, io::ErrorText& error) noexcept;

  const config::Config* config_ = nullptr;
  LibcameraFactory libcamera_ = nullptr;
  void* libcamera_storage_ = nullptr;
  hal::lnx::PosixClock clock_;
  hal::lnx::SystemdHealth health_;
  ServiceStatus status_;
  const recorder::Recorder* recorder_ = nullptr;  // the firmware's, when [recorder] is on
  std::optional<hal::lnx::V4l2Camera> v4l2_;
  std::optional<hal::lnx::SocketCanBus> can_;
  hal::Camera* camera_ = nullptr;
  hal::lnx::RealtimeReport rt_;
  bool realtime_ = false;
};

}  // namespace aarvis::bsp
