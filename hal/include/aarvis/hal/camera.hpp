#pragma once
// Camera interface: the 60 Hz loop asks for the newest frame, uses it, and
// gives it back. Implementations: V4L2 and libcamera (hal/linux), the
// scenario player (hal/sim).
#include <cstddef>
#include <cstdint>

namespace aarvis::hal {

enum class PixelFormat : std::uint8_t { Grey8, Yuyv };

enum class CameraStatus : std::uint8_t {
  Ok,
  Timeout,      // no frame arrived within the timeout
  DeviceLost,   // the device went away; the driver keeps trying to reopen it
  WrongFormat,  // the frame's size or format is not the configured one
  NotStarted,
  Error,        // any other driver error (errno kept in the counters)
};


// One captured frame. The luma plane is always exposed as 8-bit grey: a YUYV
// driver points `luma` at Y with a pixel step of 2 bytes.
struct Frame {
  const std::uint8_t* luma = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride_bytes = 0;  // bytes from one row to the next
  int pixel_step = 1;               // bytes from one pixel to the next (1 or 2)
  PixelFormat format = PixelFormat::Grey8;
  std::int64_t exposure_ns = 0;     // monotonic clock, start of exposure
  std::uint32_t sequence = 0;       // driver sequence number; gaps = drops
  int buffer_index = -1;            // opaque to the caller; for release()
};

struct CameraCounters {
  std::uint32_t frames = 0;         // frames handed out
  std::uint32_t dropped = 0;        // sequence gaps seen by the driver
  std::uint32_t stale_skipped = 0;  // older queued frames discarded for a newer one
  std::uint32_t timeouts = 0;
  std::uint32_t errors = 0;
  std::uint32_t reopen_attempts = 0;
  int last_errno = 0;
};

class Camera {
 public:
  virtual ~Camera() = default;
  // Interfaces are used through references to one board-owned object.
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;
  Camera(Camera&&) = delete;
  Camera& operator=(Camera&&) = delete;

 protected:
  Camera() = default;

 public:
  virtual CameraStatus start() noexcept = 0;
  virtual void stop() noexcept = 0;
  // Waits at most timeout_ns for a frame and returns the newest one; frames
  // older than it are released, never queued for later cycles.
  virtual CameraStatus acquire_latest(Frame& out, std::int64_t timeout_ns) noexcept = 0;
  // Gives the frame's buffer back to the driver.
  virtual void release(const Frame& frame) noexcept = 0;
  virtual CameraCounters counters() const noexcept = 0;
};

}  // namespace aarvis::hal
