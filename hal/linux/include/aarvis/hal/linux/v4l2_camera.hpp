#pragma once
// V4L2 capture driver (aarvis::hal::Camera).
//  - mmap streaming with a fixed number of buffers requested at start();
//  - GREY (Y8) or YUYV (luma exposed with pixel_step 2);
//  - frame rate set with VIDIOC_S_PARM; driver timestamps (the monotonic
//    clock for every current driver; others are restamped at dequeue);
//  - sequence numbers -> dropped-frame counter;
//  - ppoll()-based acquisition with a caller-given timeout (the cycle budget);
//    acquire_latest() drains the queue to the newest buffer and re-queues the
//    older ones (counted in stale_skipped);
//  - recovers, with a status code and a counter, from EAGAIN (Timeout), a
//    dequeue error or a corrupted buffer (Error), a lost device (ENODEV:
//    DeviceLost, reopened every reopen_period_ns) and a format change
//    (V4L2_EVENT_SOURCE_CHANGE or a short buffer: WrongFormat, stream
//    restarted). acquire_latest() always returns; the loop never stops.
// No heap: the buffer table is fixed (kMaxV4l2Buffers); the mappings are the
// driver's memory, made in start() (and again after a reopen).
#include <cstddef>
#include <cstdint>

#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/linux/camera_logic.hpp"

namespace aarvis::hal::lnx {

constexpr int kMaxV4l2Buffers = 8;

struct V4l2Config {
  char device[64] = "/dev/video0";
  PixelFormat format = PixelFormat::Grey8;
  int width = 640;
  int height = 480;
  int fps = 60;                                 // VIDIOC_S_PARM 1/fps; 0: driver default
  int buffer_count = 4;                         // 2..kMaxV4l2Buffers
  int input = -1;                               // >= 0: VIDIOC_S_INPUT first
  std::int64_t reopen_period_ns = 500'000'000;  // after DeviceLost
};

// Which start() step failed last (for logs and the status frame).
enum class V4l2Step : std::uint8_t {
  None,
  Open,
  QueryCap,
  NotCapture,
  SetInput,
  SetFormat,
  FormatMismatch,
  SetRate,
  RequestBuffers,
  QueryBuffer,
  Map,
  Queue,
  StreamOn,
};

struct V4l2Extra {
  V4l2Step failed_step = V4l2Step::None;
  int failed_errno = 0;
  std::uint32_t device_lost_events = 0;
  std::uint32_t format_changes = 0;
  std::uint32_t restarts = 0;        // successful (re)starts
  std::uint32_t buffer_errors = 0;   // buffers flagged V4L2_BUF_FLAG_ERROR
  std::uint32_t dequeue_errors = 0;  // VIDIOC_DQBUF failures other than EAGAIN
  std::uint32_t restamped = 0;       // frames without a monotonic driver stamp
  int frame_interval_num = 0;        // achieved by S_PARM (0: unknown)
  int frame_interval_den = 0;
  int buffers = 0;                       // buffers granted by the driver
  bool timestamps_end_of_frame = false;  // driver stamps at end of frame
};

class V4l2Camera final : public Camera {
 public:
  explicit V4l2Camera(const V4l2Config& config) noexcept;
  ~V4l2Camera() override;
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;
  V4l2Camera(V4l2Camera&&) = delete;
  V4l2Camera& operator=(V4l2Camera&&) = delete;

  // Ok, WrongFormat (the driver will not give the configured size/format),
  // DeviceLost (cannot open: retried by acquire_latest), Error.
  CameraStatus start() noexcept override;
  void stop() noexcept override;
  CameraStatus acquire_latest(Frame& out, std::int64_t timeout_ns) noexcept override;
  void release(const Frame& frame) noexcept override;
  CameraCounters counters() const noexcept override { return counters_; }
  V4l2Extra extra() const noexcept { return extra_; }
  bool streaming() const noexcept { return streaming_; }

 private:
  struct Buffer {
    std::uint8_t* data = nullptr;
    std::size_t length = 0;
    bool queued = false;
  };
  CameraStatus open_and_stream() noexcept;
  CameraStatus fail(V4l2Step step, int err, CameraStatus status) noexcept;
  void teardown() noexcept;
  void lose_device(int err) noexcept;
  CameraStatus handle_events() noexcept;
  CameraStatus try_reopen() noexcept;
  bool queue(int index) noexcept;
  // Dequeues without blocking: 1 got `index`, 0 nothing ready, -1 error.
  int dequeue(int& index, std::uint32_t& sequence, std::int64_t& stamp_ns,
              std::uint32_t& bytes_used) noexcept;

  V4l2Config config_;
  int fd_ = -1;
  bool started_ = false;  // start() was called (and not stop())
  bool streaming_ = false;
  bool lost_ = false;
  std::int64_t last_reopen_ns_ = 0;
  Buffer buffers_[kMaxV4l2Buffers];
  int buffer_count_ = 0;
  std::ptrdiff_t bytes_per_line_ = 0;
  std::size_t image_bytes_ = 0;
  CameraCounters counters_{};
  V4l2Extra extra_{};
  SequenceTracker sequence_;
};

const char* to_string(V4l2Step step) noexcept;

}  // namespace aarvis::hal::lnx
