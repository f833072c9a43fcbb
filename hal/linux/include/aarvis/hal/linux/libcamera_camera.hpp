#pragma once
// libcamera capture driver (aarvis::hal::Camera) on Debian 12's libcamera
// 0.0.3. Design note: hal/linux/README.md, "libcamera camera".
//  - start() (init): camera manager, camera (by id, or the first), one
//    stream of the configured size and format, `buffer_count` frame buffers
//    and as many requests, the buffers mapped, a luma plane for RGB formats,
//    the requeue thread, all requests queued. libcamera's API allocates
//    (std containers, shared_ptr, its messages): that is confined to start(),
//    stop() and the two libcamera-side threads.
//  - acquire_latest()/release() (the 60 Hz loop): lock-free and allocation-
//    free; they never call libcamera. Completed requests arrive through a
//    single-producer ring (RequestHandoff); the loop waits on an eventfd
//    with ppoll for at most the timeout; released requests go back through a
//    second ring to the requeue thread, which calls Request::reuse() and
//    Camera::queueRequest().
//  - the same status codes and counters as V4l2Camera: Timeout, Error (a
//    failed or cancelled request), DeviceLost (the camera disconnected),
//    WrongFormat (libcamera will not give the configured format, or the size
//    unless allow_size_adjust), NotStarted; drops from frame sequence gaps,
//    stale_skipped for older completed frames given back unused.
#include <cstddef>
#include <cstdint>

#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/linux/libcamera_handoff.hpp"

namespace aarvis::hal::lnx {

// Pixel formats the backend accepts from libcamera. R8 and YUYV are passed
// through (pixel_step 1 or 2); RGB888/BGR888 (all that vimc offers) are
// converted to luma (BT.601 weights) into a plane reserved at start.
enum class LibcameraFormat : std::uint8_t { R8, Yuyv, Rgb888, Bgr888 };

struct LibcameraConfig {
  char camera_id[96] = "";  // "" = first camera; else a camera whose id contains it
  LibcameraFormat format = LibcameraFormat::R8;
  int width = 640;
  int height = 480;
  int buffer_count = 4;            // 2..kMaxLibcameraRequests (the pipeline may raise it)
  int fps = 60;                    // FrameDurationLimits if the camera has it; 0: default
  bool allow_size_adjust = false;  // accept the size libcamera adjusts to (<= configured)
  // No completed request for this long while streaming: DeviceLost (a
  // camera that vanished without a udev remove event completes nothing).
  // 0: off. Cleared by the next frame.
  std::int64_t stall_ns = 1'000'000'000;
};

enum class LibcameraStep : std::uint8_t {
  None,
  Manager,
  NoCamera,
  Acquire,
  Configure,
  FormatMismatch,
  Allocate,
  Map,
  Request,
  Thread,
  Start,
  Queue,
};

struct LibcameraExtra {
  LibcameraStep failed_step = LibcameraStep::None;
  int failed_errno = 0;
  char camera_id[96] = "";  // the camera in use
  int width = 0;            // configured by libcamera
  int height = 0;
  int stride = 0;
  int buffers = 0;  // requests (= frame buffers) in use
  bool size_adjusted = false;
  bool frame_rate_set = false;  // FrameDurationLimits applied
  std::uint32_t failed_requests = 0;
  std::uint32_t requeue_errors = 0;  // queueRequest failures (retried)
  std::uint32_t disconnects = 0;
  std::uint32_t stalls = 0;   // episodes of no completion for stall_ns (DeviceLost)
  std::uint32_t wakeups = 0;  // eventfd wake-ups of the loop
  HandoffCounters handoff{};
};

class LibcameraCamera final : public Camera {
 public:
  explicit LibcameraCamera(const LibcameraConfig& config) noexcept;
  ~LibcameraCamera() override;
  LibcameraCamera(const LibcameraCamera&) = delete;
  LibcameraCamera& operator=(const LibcameraCamera&) = delete;
  LibcameraCamera(LibcameraCamera&&) = delete;
  LibcameraCamera& operator=(LibcameraCamera&&) = delete;

  // Ok; DeviceLost (no such camera); WrongFormat; Error (extra().failed_step).
  CameraStatus start() noexcept override;
  void stop() noexcept override;
  CameraStatus acquire_latest(Frame& out, std::int64_t timeout_ns) noexcept override;
  void release(const Frame& frame) noexcept override;
  CameraCounters counters() const noexcept override;
  LibcameraExtra extra() const noexcept;
  bool streaming() const noexcept { return streaming_; }
  // A new configuration for the next start(); refused (false) unless stopped.
  bool reconfigure(const LibcameraConfig& config) noexcept;

  struct Impl;  // libcamera objects (src/libcamera/libcamera_camera.cpp)

 private:
  CameraStatus fail(LibcameraStep step, int err, CameraStatus status) noexcept;
  void teardown() noexcept;
  Frame make_frame(int index, const CompletedRequest& meta) noexcept;

  LibcameraConfig config_;
  Impl* impl_ = nullptr;  // made in start(), freed in stop()
  bool streaming_ = false;
  int held_ = -1;                        // request index the loop holds
  std::int64_t last_completion_ns_ = 0;  // start, or the last request taken
  bool stalled_ = false;
  int wake_fd_ = -1;              // eventfd: completion -> loop
  std::uint8_t* luma_ = nullptr;  // RGB -> luma plane (mmap'd at start)
  std::size_t luma_bytes_ = 0;
  RequestHandoff handoff_;
  CameraCounters counters_{};
  LibcameraExtra extra_{};
};

// For a board's camera factory (e.g. the arm64-mc board's libcamera hook):
// the caller's `camera` (init-time storage that outlives its users, e.g. the
// entry point's one camera) stopped, given `config` and started once to
// check that the camera gives the configured format and size, then stopped
// (the loop starts it). Returns &camera, or nullptr with the start() status
// and the failed step in `extra`. A second call replaces the configuration
// (init only).
Camera* open_libcamera(LibcameraCamera& camera, const LibcameraConfig& config, CameraStatus& status,
                       LibcameraExtra& extra) noexcept;

const char* to_string(LibcameraStep step) noexcept;
const char* to_string(LibcameraFormat format) noexcept;

}  // namespace aarvis::hal::lnx
