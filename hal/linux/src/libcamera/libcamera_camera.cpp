// libcamera capture driver. Flight rules are relaxed, with `flight-ok:`
// markers, only where libcamera's own API needs its std types: start() and
// stop() (init and shutdown), the completion callback (libcamera's thread)
// and the requeue thread (ours, libcamera-side). acquire_latest() and
// release() run on the flight loop and touch only the handoff rings, an
// eventfd and the mapped buffers. See hal/linux/README.md.
#include "aarvis/hal/linux/libcamera_camera.hpp"

#include <poll.h>
#include <pthread.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/control_ids.h>
#include <libcamera/controls.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <memory>
#include <new>

#include "aarvis/hal/linux/camera_logic.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"

namespace aarvis::hal::lnx {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

libcamera::PixelFormat to_pixel_format(LibcameraFormat f) noexcept {
  switch (f) {
    case LibcameraFormat::Yuyv:
      return libcamera::formats::YUYV;
    case LibcameraFormat::Rgb888:
      return libcamera::formats::RGB888;
    case LibcameraFormat::Bgr888:
      return libcamera::formats::BGR888;
    case LibcameraFormat::R8:
      break;
  }
  return libcamera::formats::R8;
}

bool is_rgb(LibcameraFormat f) noexcept {
  return f == LibcameraFormat::Rgb888 || f == LibcameraFormat::Bgr888;
}

void wake(int fd) noexcept {
  if (fd >= 0) {
    const std::uint64_t one = 1;
    // Non-blocking eventfd: never blocks; a saturated counter still wakes.
    static_cast<void>(write(fd, &one, sizeof one));
  }
}

void drain(int fd) noexcept {
  std::uint64_t v = 0;
  static_cast<void>(read(fd, &v, sizeof v));
}

}  // namespace

// The libcamera objects. Made in start(), destroyed in stop().
struct LibcameraCamera::Impl {
  std::unique_ptr<libcamera::CameraManager> manager;
  std::shared_ptr<libcamera::Camera> camera;  // flight-ok: libcamera's handle (init/stop only)
  std::unique_ptr<libcamera::CameraConfiguration> configuration;
  std::unique_ptr<libcamera::FrameBufferAllocator> allocator;
  std::unique_ptr<libcamera::Request> requests[kMaxLibcameraRequests];
  libcamera::FrameBuffer* buffers[kMaxLibcameraRequests] = {};
  void* maps[kMaxLibcameraRequests] = {};
  std::size_t map_bytes[kMaxLibcameraRequests] = {};
  const std::uint8_t* planes[kMaxLibcameraRequests] = {};
  libcamera::Stream* stream = nullptr;
  int count = 0;
  bool manager_started = false;
  bool acquired = false;
  bool connected = false;
  bool camera_started = false;

  // Shared with the loop (read-only there) and the two libcamera-side threads.
  RequestHandoff* handoff = nullptr;
  int wake_fd = -1;     // completion -> loop
  int requeue_fd = -1;  // loop -> requeue thread
  pthread_t thread{};
  bool thread_started = false;
  std::atomic<bool> stop_thread{false};
  std::atomic<bool> disconnected{false};
  std::atomic<std::uint32_t> requeue_errors{0};
  std::atomic<std::uint32_t> disconnects{0};
  std::atomic<int> last_requeue_errno{0};

  // libcamera's thread: record, publish, wake the loop. No lock, no heap.
  void on_request_completed(libcamera::Request* request) {
    const std::uint64_t cookie = request->cookie();
    const int index = cookie < static_cast<std::uint64_t>(count) ? static_cast<int>(cookie) : -1;
    CompletedRequest m;
    if (index >= 0 && buffers[index] != nullptr) {
      const libcamera::FrameMetadata& md = buffers[index]->metadata();
      m.sequence = md.sequence;
      m.timestamp_ns = static_cast<std::int64_t>(md.timestamp);
      const auto md_planes = md.planes();
      m.bytes_used = md_planes.empty() ? 0U : md_planes[0].bytesused;
      m.ok = request->status() == libcamera::Request::RequestComplete &&
             md.status == libcamera::FrameMetadata::FrameSuccess;
    }
    static_cast<void>(handoff->complete(index, m));
    wake(wake_fd);
  }

  void on_disconnected() {
    disconnected.store(true, std::memory_order_release);
    disconnects.fetch_add(1, std::memory_order_relaxed);
    wake(wake_fd);
  }

  // The requeue thread: gives released requests back to libcamera.
  // Request::reuse() and Camera::queueRequest() allocate (libcamera fills a
  // set and posts a message to its thread): that is why this is not done on
  // the flight loop.
  void requeue_loop() {
    int pending[kMaxLibcameraRequests] = {};
    int n_pending = 0;
    while (!stop_thread.load(std::memory_order_acquire)) {
      pollfd p{requeue_fd, POLLIN, 0};
      // 50 ms: re-check stop and retry a failed queueRequest.
      const int rc = poll(&p, 1, 50);
      if (rc > 0) {
        drain(requeue_fd);
      }
      if (stop_thread.load(std::memory_order_acquire)) {
        break;
      }
      int index = -1;
      for (std::uint32_t k = 0; k < IndexRing::kCapacity && n_pending < kMaxLibcameraRequests &&
                                handoff->next_to_requeue(index);
           ++k) {
        pending[n_pending++] = index;
      }
      int kept = 0;
      for (int k = 0; k < n_pending; ++k) {
        libcamera::Request* r = requests[pending[k]].get();
        r->reuse(libcamera::Request::ReuseBuffers);
        const int q = camera->queueRequest(r);
        if (q < 0) {
          requeue_errors.fetch_add(1, std::memory_order_relaxed);
          last_requeue_errno.store(-q, std::memory_order_relaxed);
          pending[kept++] = pending[k];  // retried on the next round
        }
      }
      n_pending = kept;
    }
  }

  static void* requeue_main(void* arg) {
    static_cast<Impl*>(arg)->requeue_loop();
    return nullptr;
  }
};

LibcameraCamera::LibcameraCamera(const LibcameraConfig& config) noexcept : config_(config) {
  config_.camera_id[sizeof(config_.camera_id) - 1] = '\0';
}

LibcameraCamera::~LibcameraCamera() { stop(); }

CameraStatus LibcameraCamera::fail(LibcameraStep step, int err, CameraStatus status) noexcept {
  extra_.failed_step = step;
  extra_.failed_errno = err;
  counters_.last_errno = err;
  teardown();
  return status;
}

CameraStatus LibcameraCamera::start() noexcept {
  if (streaming_) {
    return CameraStatus::Ok;
  }
  teardown();
  extra_ = LibcameraExtra{};
  const LibcameraConfig& c = config_;
  if (c.buffer_count < 2 || c.buffer_count > kMaxLibcameraRequests || c.width < 2 || c.height < 2 ||
      c.width > 8192 || c.height > 8192 || c.fps < 0) {
    return fail(LibcameraStep::Configure, EINVAL, CameraStatus::Error);
  }
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) {
    return fail(LibcameraStep::Thread, errno, CameraStatus::Error);
  }
  impl_ = new (std::nothrow) Impl;  // flight-ok: init (start), freed in stop()
  if (impl_ == nullptr) {
    return fail(LibcameraStep::Manager, ENOMEM, CameraStatus::Error);
  }
  Impl& s = *impl_;
  s.handoff = &handoff_;
  s.wake_fd = wake_fd_;
  s.manager = std::make_unique<libcamera::CameraManager>();  // flight-ok: init
  int rc = s.manager->start();
  if (rc < 0) {
    return fail(LibcameraStep::Manager, -rc, CameraStatus::Error);
  }
  s.manager_started = true;
  for (const auto& cam : s.manager->cameras()) {  // flight-ok: init (a std::vector copy)
    // cppcheck-suppress useStlAlgorithm -- a first-match loop is clearer here
    if (c.camera_id[0] == '\0' || std::strstr(cam->id().c_str(), c.camera_id) != nullptr) {
      s.camera = cam;
      break;
    }
  }
  if (!s.camera) {
    return fail(LibcameraStep::NoCamera, ENODEV, CameraStatus::DeviceLost);
  }
  std::strncpy(extra_.camera_id, s.camera->id().c_str(), sizeof(extra_.camera_id) - 1);
  rc = s.camera->acquire();
  if (rc < 0) {
    return fail(LibcameraStep::Acquire, -rc, CameraStatus::Error);
  }
  s.acquired = true;
  s.camera->disconnected.connect(impl_, &Impl::on_disconnected);
  s.camera->requestCompleted.connect(impl_, &Impl::on_request_completed);
  s.connected = true;

  // flight-ok: init (libcamera takes a std::vector of roles)
  s.configuration = s.camera->generateConfiguration({libcamera::StreamRole::VideoRecording});
  if (!s.configuration || s.configuration->empty()) {
    return fail(LibcameraStep::Configure, EINVAL, CameraStatus::WrongFormat);
  }
  libcamera::StreamConfiguration& sc = s.configuration->at(0);
  const libcamera::PixelFormat want = to_pixel_format(c.format);
  sc.pixelFormat = want;
  sc.size = libcamera::Size(static_cast<unsigned>(c.width), static_cast<unsigned>(c.height));
  sc.bufferCount = static_cast<unsigned>(c.buffer_count);
  if (s.configuration->validate() == libcamera::CameraConfiguration::Invalid) {
    return fail(LibcameraStep::Configure, EINVAL, CameraStatus::WrongFormat);
  }
  if (sc.pixelFormat != want) {
    return fail(LibcameraStep::FormatMismatch, EINVAL, CameraStatus::WrongFormat);
  }
  const bool same_size = sc.size.width == static_cast<unsigned>(c.width) &&
                         sc.size.height == static_cast<unsigned>(c.height);
  const bool smaller = sc.size.width <= static_cast<unsigned>(c.width) &&
                       sc.size.height <= static_cast<unsigned>(c.height) && sc.size.width >= 2 &&
                       sc.size.height >= 2;
  if (!same_size && !(c.allow_size_adjust && smaller)) {
    return fail(LibcameraStep::FormatMismatch, EINVAL, CameraStatus::WrongFormat);
  }
  if (sc.bufferCount > static_cast<unsigned>(kMaxLibcameraRequests)) {
    return fail(LibcameraStep::Configure, ENOBUFS, CameraStatus::Error);
  }
  extra_.size_adjusted = !same_size;
  rc = s.camera->configure(s.configuration.get());
  if (rc < 0) {
    return fail(LibcameraStep::Configure, -rc, CameraStatus::WrongFormat);
  }
  s.stream = sc.stream();
  extra_.width = static_cast<int>(sc.size.width);
  extra_.height = static_cast<int>(sc.size.height);
  extra_.stride = static_cast<int>(sc.stride);
  const std::size_t min_bytes =
      is_rgb(c.format) ? static_cast<std::size_t>(sc.stride) * sc.size.height
                       : min_image_bytes(c.format == LibcameraFormat::Yuyv ? PixelFormat::Yuyv
                                                                           : PixelFormat::Grey8,
                                         extra_.height, static_cast<std::ptrdiff_t>(sc.stride));

  s.allocator = std::make_unique<libcamera::FrameBufferAllocator>(s.camera);  // flight-ok: init
  rc = s.allocator->allocate(s.stream);
  if (rc < 0) {
    return fail(LibcameraStep::Allocate, -rc, CameraStatus::Error);
  }
  const auto& buffers = s.allocator->buffers(s.stream);  // flight-ok: init
  const std::size_t n = buffers.size();
  if (n < 1 || n > static_cast<std::size_t>(kMaxLibcameraRequests)) {
    return fail(LibcameraStep::Allocate, ENOBUFS, CameraStatus::Error);
  }
  s.count = static_cast<int>(n);
  for (int i = 0; i < s.count; ++i) {
    libcamera::FrameBuffer* fb = buffers[static_cast<std::size_t>(i)].get();
    s.buffers[i] = fb;
    const auto& planes = fb->planes();  // flight-ok: init
    if (planes.empty()) {
      return fail(LibcameraStep::Map, EINVAL, CameraStatus::Error);
    }
    const libcamera::FrameBuffer::Plane& p = planes[0];
    const std::size_t offset =
        p.offset == libcamera::FrameBuffer::Plane::kInvalidOffset ? 0U : p.offset;
    if (p.length < min_bytes) {
      return fail(LibcameraStep::Map, EINVAL, CameraStatus::WrongFormat);
    }
    const std::size_t bytes = offset + p.length;
    void* m = mmap(nullptr, bytes, PROT_READ, MAP_SHARED, p.fd.get(), 0);
    if (m == MAP_FAILED) {
      return fail(LibcameraStep::Map, errno, CameraStatus::Error);
    }
    s.maps[i] = m;
    s.map_bytes[i] = bytes;
    s.planes[i] = static_cast<const std::uint8_t*>(m) + offset;
    s.requests[i] = s.camera->createRequest(static_cast<std::uint64_t>(i));
    if (!s.requests[i]) {
      return fail(LibcameraStep::Request, ENOMEM, CameraStatus::Error);
    }
    rc = s.requests[i]->addBuffer(s.stream, fb);
    if (rc < 0) {
      return fail(LibcameraStep::Request, -rc, CameraStatus::Error);
    }
  }
  extra_.buffers = s.count;
  if (is_rgb(c.format)) {
    luma_bytes_ = static_cast<std::size_t>(extra_.width) * static_cast<std::size_t>(extra_.height);
    void* l = mmap(nullptr, luma_bytes_, PROT_READ | PROT_WRITE,
                   MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
    if (l == MAP_FAILED) {
      luma_bytes_ = 0;
      return fail(LibcameraStep::Map, errno, CameraStatus::Error);
    }
    luma_ = static_cast<std::uint8_t*>(l);
  }
  handoff_.reset(s.count);

  s.requeue_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (s.requeue_fd < 0) {
    return fail(LibcameraStep::Thread, errno, CameraStatus::Error);
  }
  rc = pthread_create(&s.thread, nullptr, &Impl::requeue_main, impl_);
  if (rc != 0) {
    return fail(LibcameraStep::Thread, rc, CameraStatus::Error);
  }
  s.thread_started = true;

  libcamera::ControlList controls(s.camera->controls());
  if (c.fps > 0 && s.camera->controls().count(libcamera::controls::FrameDurationLimits.id()) > 0) {
    const std::int64_t us = 1'000'000 / c.fps;
    const std::int64_t limits[2] = {us, us};
    controls.set(libcamera::controls::FrameDurationLimits,
                 libcamera::Span<const std::int64_t, 2>(limits));
    extra_.frame_rate_set = true;
  }
  rc = s.camera->start(&controls);
  if (rc < 0) {
    return fail(LibcameraStep::Start, -rc, CameraStatus::Error);
  }
  s.camera_started = true;
  for (int i = 0; i < s.count; ++i) {
    rc = s.camera->queueRequest(s.requests[i].get());
    if (rc < 0) {
      return fail(LibcameraStep::Queue, -rc, CameraStatus::Error);
    }
  }
  streaming_ = true;
  last_completion_ns_ = monotonic_now_ns();
  stalled_ = false;
  return CameraStatus::Ok;
}

void LibcameraCamera::teardown() noexcept {
  if (impl_ != nullptr) {
    Impl& s = *impl_;
    if (s.thread_started) {
      s.stop_thread.store(true, std::memory_order_release);
      wake(s.requeue_fd);
      static_cast<void>(pthread_join(s.thread, nullptr));
      s.thread_started = false;
    }
    if (s.camera_started) {
      // Completes the queued requests as cancelled (through the callback).
      static_cast<void>(s.camera->stop());
      s.camera_started = false;
    }
    if (s.connected) {
      s.camera->requestCompleted.disconnect(impl_);
      s.camera->disconnected.disconnect(impl_);
      s.connected = false;
    }
    extra_.requeue_errors += s.requeue_errors.load(std::memory_order_relaxed);
    extra_.disconnects += s.disconnects.load(std::memory_order_relaxed);
    for (int i = 0; i < kMaxLibcameraRequests; ++i) {
      s.requests[i].reset();
      if (s.maps[i] != nullptr) {
        munmap(s.maps[i], s.map_bytes[i]);
      }
    }
    s.allocator.reset();
    s.configuration.reset();
    if (s.acquired) {
      static_cast<void>(s.camera->release());
    }
    s.camera.reset();
    if (s.manager_started) {
      s.manager->stop();
    }
    s.manager.reset();
    if (s.requeue_fd >= 0) {
      close(s.requeue_fd);
    }
    delete impl_;  // flight-ok: stop (shutdown)
    impl_ = nullptr;
  }
  if (luma_ != nullptr) {
    munmap(luma_, luma_bytes_);
    luma_ = nullptr;
    luma_bytes_ = 0;
  }
  if (wake_fd_ >= 0) {
    close(wake_fd_);
    wake_fd_ = -1;
  }
  streaming_ = false;
  held_ = -1;
}

void LibcameraCamera::stop() noexcept {
  if (impl_ != nullptr) {
    extra_.handoff = handoff_.counters();
  }
  teardown();
}

Frame LibcameraCamera::make_frame(int index, const CompletedRequest& meta) noexcept {
  const std::uint8_t* plane = impl_->planes[index];
  const auto stride = static_cast<std::ptrdiff_t>(extra_.stride);
  Frame f;
  switch (config_.format) {
    case LibcameraFormat::Rgb888:
    case LibcameraFormat::Bgr888:
      rgb_to_luma(plane, stride, config_.format == LibcameraFormat::Bgr888, extra_.width,
                  extra_.height, luma_, extra_.width);
      f = make_luma_frame(luma_, PixelFormat::Grey8, extra_.width, extra_.height, extra_.width);
      break;
    case LibcameraFormat::Yuyv:
      f = make_luma_frame(plane, PixelFormat::Yuyv, extra_.width, extra_.height, stride);
      break;
    case LibcameraFormat::R8:
      f = make_luma_frame(plane, PixelFormat::Grey8, extra_.width, extra_.height, stride);
      break;
  }
  f.exposure_ns = meta.timestamp_ns;
  f.sequence = meta.sequence;
  f.buffer_index = index;
  return f;
}

CameraStatus LibcameraCamera::acquire_latest(Frame& out, std::int64_t timeout_ns) noexcept {
  if (!streaming_ || impl_ == nullptr) {
    return CameraStatus::NotStarted;
  }
  if (held_ >= 0) {
    // The caller did not release the last frame: give it back now, so a
    // request can never leak out of the rotation.
    static_cast<void>(handoff_.release(held_));
    held_ = -1;
    wake(impl_->requeue_fd);
  }
  if (impl_->disconnected.load(std::memory_order_acquire)) {
    return CameraStatus::DeviceLost;
  }
  const std::int64_t deadline = monotonic_now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  const std::uint32_t failed_before = handoff_.counters().failed;
  // Each round takes every completed request, then waits once; bounded by a
  // few wake-ups (spurious, or failed requests only) per call.
  for (int round = 0; round < 4; ++round) {
    int index = -1;
    CompletedRequest meta;
    if (handoff_.take_newest(index, meta) > 0) {
      wake(impl_->requeue_fd);  // stale or failed requests were given back
      last_completion_ns_ = monotonic_now_ns();
      stalled_ = false;
    }
    if (index >= 0) {
      const std::uint32_t failed = handoff_.counters().failed - failed_before;
      counters_.errors += failed;
      extra_.failed_requests += failed;
      held_ = index;
      out = make_frame(index, meta);
      ++counters_.frames;
      return CameraStatus::Ok;
    }
    const std::int64_t left = deadline - monotonic_now_ns();
    if (left <= 0) {
      break;
    }
    pollfd p{wake_fd_, POLLIN, 0};
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(left / kNsPerS);
    ts.tv_nsec = static_cast<long>(left % kNsPerS);
    const int rc = ppoll(&p, 1, &ts, nullptr);
    if (rc > 0) {
      drain(wake_fd_);
      ++extra_.wakeups;
      if (impl_->disconnected.load(std::memory_order_acquire)) {
        return CameraStatus::DeviceLost;
      }
    } else if (rc == 0) {
      break;
    } else if (errno != EINTR) {
      counters_.last_errno = errno;
      ++counters_.errors;
      return CameraStatus::Error;
    }
  }
  const std::uint32_t failed = handoff_.counters().failed - failed_before;
  if (failed > 0) {
    counters_.errors += failed;
    extra_.failed_requests += failed;
    return CameraStatus::Error;
  }
  if (config_.stall_ns > 0 && monotonic_now_ns() - last_completion_ns_ > config_.stall_ns) {
    if (!stalled_) {
      stalled_ = true;
      ++extra_.stalls;
    }
    return CameraStatus::DeviceLost;
  }
  ++counters_.timeouts;
  return CameraStatus::Timeout;
}

void LibcameraCamera::release(const Frame& frame) noexcept {
  if (impl_ == nullptr || frame.buffer_index < 0 || frame.buffer_index != held_) {
    return;
  }
  static_cast<void>(handoff_.release(held_));
  held_ = -1;
  wake(impl_->requeue_fd);
}

CameraCounters LibcameraCamera::counters() const noexcept {
  CameraCounters c = counters_;
  const HandoffCounters h = impl_ != nullptr ? handoff_.counters() : extra_.handoff;
  c.dropped = h.dropped;
  c.stale_skipped = h.stale_skipped;
  return c;
}

LibcameraExtra LibcameraCamera::extra() const noexcept {
  LibcameraExtra e = extra_;
  if (impl_ != nullptr) {
    e.handoff = handoff_.counters();
    e.requeue_errors += impl_->requeue_errors.load(std::memory_order_relaxed);
    e.disconnects += impl_->disconnects.load(std::memory_order_relaxed);
  }
  return e;
}

bool LibcameraCamera::reconfigure(const LibcameraConfig& config) noexcept {
  if (impl_ != nullptr || streaming_) {
    return false;
  }
  config_ = config;
  config_.camera_id[sizeof(config_.camera_id) - 1] = '\0';
  return true;
}

Camera* open_libcamera(LibcameraCamera& camera, const LibcameraConfig& config, CameraStatus& status,
                       LibcameraExtra& extra) noexcept {
  camera.stop();
  static_cast<void>(camera.reconfigure(config));
  status = camera.start();
  extra = camera.extra();
  camera.stop();
  return status == CameraStatus::Ok ? &camera : nullptr;
}

const char* to_string(LibcameraStep step) noexcept {
  switch (step) {
    case LibcameraStep::None:
      return "none";
    case LibcameraStep::Manager:
      return "camera manager";
    case LibcameraStep::NoCamera:
      return "no camera";
    case LibcameraStep::Acquire:
      return "acquire";
    case LibcameraStep::Configure:
      return "configure";
    case LibcameraStep::FormatMismatch:
      return "format mismatch";
    case LibcameraStep::Allocate:
      return "allocate buffers";
    case LibcameraStep::Map:
      return "map buffers";
    case LibcameraStep::Request:
      return "create requests";
    case LibcameraStep::Thread:
      return "requeue thread";
    case LibcameraStep::Start:
      return "start";
    case LibcameraStep::Queue:
      return "queue requests";
  }
  return "?";
}

const char* to_string(LibcameraFormat format) noexcept {
  switch (format) {
    case LibcameraFormat::R8:
      return "R8";
    case LibcameraFormat::Yuyv:
      return "YUYV";
    case LibcameraFormat::Rgb888:
      return "RGB888";
    case LibcameraFormat::Bgr888:
      return "BGR888";
  }
  return "?";
}

}  // namespace aarvis::hal::lnx
