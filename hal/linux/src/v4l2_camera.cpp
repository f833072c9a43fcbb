#include "aarvis/hal/linux/v4l2_camera.hpp"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>

#include "aarvis/hal/linux/posix_clock.hpp"

namespace aarvis::hal::lnx {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kNsPerUs = 1000;

// ioctl, retried on EINTR a bounded number of times.
int xioctl(int fd, unsigned long request, void* arg) noexcept {
  int rc = -1;
  for (int i = 0; i < 8; ++i) {
    rc = ioctl(fd, request, arg);
    if (rc != -1 || errno != EINTR) {
      break;
    }
  }
  return rc;
}

std::uint32_t fourcc(PixelFormat f) noexcept {
  return f == PixelFormat::Yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_GREY;
}

bool is_lost_errno(int err) noexcept { return err == ENODEV || err == ENXIO || err == EBADF; }

}  // namespace

V4l2Camera::V4l2Camera(const V4l2Config& config) noexcept : config_(config) {
  config_.device[sizeof(config_.device) - 1] = '\0';
}

V4l2Camera::~V4l2Camera() { stop(); }

CameraStatus V4l2Camera::fail(V4l2Step step, int err, CameraStatus status) noexcept {
  extra_.failed_step = step;
  extra_.failed_errno = err;
  counters_.last_errno = err;
  teardown();
  if (is_lost_errno(err) || err == ENOENT) {
    lost_ = true;
    return CameraStatus::DeviceLost;
  }
  return status;
}

void V4l2Camera::teardown() noexcept {
  if (fd_ >= 0 && streaming_) {
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    static_cast<void>(xioctl(fd_, VIDIOC_STREAMOFF, &type));
  }
  streaming_ = false;
  for (int i = 0; i < buffer_count_; ++i) {
    if (buffers_[i].data != nullptr) {
      munmap(buffers_[i].data, buffers_[i].length);
    }
    buffers_[i] = Buffer{};
  }
  if (fd_ >= 0 && buffer_count_ > 0) {
    v4l2_requestbuffers req{};
    req.count = 0;
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    static_cast<void>(xioctl(fd_, VIDIOC_REQBUFS, &req));
  }
  buffer_count_ = 0;
  if (fd_ >= 0) {
    close(fd_);
    fd_ = -1;
  }
}

CameraStatus V4l2Camera::open_and_stream() noexcept {
  teardown();
  const int fd = open(config_.device, O_RDWR | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return fail(V4l2Step::Open, errno, CameraStatus::DeviceLost);
  }
  fd_ = fd;
  v4l2_capability cap{};
  if (xioctl(fd_, VIDIOC_QUERYCAP, &cap) != 0) {
    return fail(V4l2Step::QueryCap, errno, CameraStatus::Error);
  }
  const std::uint32_t caps =
      (cap.capabilities & V4L2_CAP_DEVICE_CAPS) != 0U ? cap.device_caps : cap.capabilities;
  if ((caps & V4L2_CAP_VIDEO_CAPTURE) == 0U || (caps & V4L2_CAP_STREAMING) == 0U) {
    return fail(V4l2Step::NotCapture, ENOTTY, CameraStatus::Error);
  }
  if (config_.input >= 0) {
    int input = config_.input;
    if (xioctl(fd_, VIDIOC_S_INPUT, &input) != 0) {
      return fail(V4l2Step::SetInput, errno, CameraStatus::Error);
    }
  }
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(config_.width);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(config_.height);
  fmt.fmt.pix.pixelformat = fourcc(config_.format);
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd_, VIDIOC_S_FMT, &fmt) != 0) {
    return fail(V4l2Step::SetFormat, errno, CameraStatus::Error);
  }
  const int min_line = config_.width * (config_.format == PixelFormat::Yuyv ? 2 : 1);
  if (fmt.fmt.pix.pixelformat != fourcc(config_.format) ||
      fmt.fmt.pix.width != static_cast<std::uint32_t>(config_.width) ||
      fmt.fmt.pix.height != static_cast<std::uint32_t>(config_.height) ||
      static_cast<int>(fmt.fmt.pix.bytesperline) < min_line) {
    return fail(V4l2Step::FormatMismatch, EINVAL, CameraStatus::WrongFormat);
  }
  bytes_per_line_ = static_cast<std::ptrdiff_t>(fmt.fmt.pix.bytesperline);
  image_bytes_ = min_image_bytes(config_.format, config_.height, bytes_per_line_);
  if (config_.fps > 0) {
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    parm.parm.capture.timeperframe.numerator = 1;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(config_.fps);
    if (xioctl(fd_, VIDIOC_S_PARM, &parm) == 0) {
      extra_.frame_interval_num = static_cast<int>(parm.parm.capture.timeperframe.numerator);
      extra_.frame_interval_den = static_cast<int>(parm.parm.capture.timeperframe.denominator);
    } else {
      // Not fatal: a driver without frame-rate control runs at its own rate.
      extra_.failed_step = V4l2Step::SetRate;
      extra_.failed_errno = errno;
      extra_.frame_interval_num = 0;
      extra_.frame_interval_den = 0;
    }
  }
  int wanted = config_.buffer_count;
  wanted = wanted < 2 ? 2 : (wanted > kMaxV4l2Buffers ? kMaxV4l2Buffers : wanted);
  v4l2_requestbuffers req{};
  req.count = static_cast<std::uint32_t>(wanted);
  req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_REQBUFS, &req) != 0) {
    return fail(V4l2Step::RequestBuffers, errno, CameraStatus::Error);
  }
  if (req.count < 2U || req.count > static_cast<std::uint32_t>(kMaxV4l2Buffers)) {
    buffer_count_ = 1;  // so teardown() frees what the driver granted
    return fail(V4l2Step::RequestBuffers, ENOMEM, CameraStatus::Error);
  }
  buffer_count_ = static_cast<int>(req.count);
  extra_.buffers = buffer_count_;
  for (int i = 0; i < buffer_count_; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = static_cast<std::uint32_t>(i);
    if (xioctl(fd_, VIDIOC_QUERYBUF, &b) != 0) {
      return fail(V4l2Step::QueryBuffer, errno, CameraStatus::Error);
    }
    if (b.length < image_bytes_) {
      return fail(V4l2Step::QueryBuffer, EINVAL, CameraStatus::WrongFormat);
    }
    void* p = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_,
                   static_cast<off_t>(b.m.offset));
    if (p == MAP_FAILED) {
      return fail(V4l2Step::Map, errno, CameraStatus::Error);
    }
    buffers_[i].data = static_cast<std::uint8_t*>(p);
    buffers_[i].length = b.length;
    extra_.timestamps_end_of_frame =
        (b.flags & V4L2_BUF_FLAG_TSTAMP_SRC_MASK) == V4L2_BUF_FLAG_TSTAMP_SRC_EOF;
  }
  for (int i = 0; i < buffer_count_; ++i) {
    if (!queue(i)) {
      return fail(V4l2Step::Queue, counters_.last_errno, CameraStatus::Error);
    }
  }
  // Format/source changes arrive as events (POLLPRI); a driver without them
  // still shows a change as short buffers.
  v4l2_event_subscription sub{};
  sub.type = V4L2_EVENT_SOURCE_CHANGE;
  static_cast<void>(xioctl(fd_, VIDIOC_SUBSCRIBE_EVENT, &sub));
  int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (xioctl(fd_, VIDIOC_STREAMON, &type) != 0) {
    return fail(V4l2Step::StreamOn, errno, CameraStatus::Error);
  }
  streaming_ = true;
  lost_ = false;
  sequence_.reset();
  ++extra_.restarts;
  return CameraStatus::Ok;
}

CameraStatus V4l2Camera::start() noexcept {
  started_ = true;
  last_reopen_ns_ = monotonic_now_ns();
  return open_and_stream();
}

void V4l2Camera::stop() noexcept {
  started_ = false;
  lost_ = false;
  teardown();
}

bool V4l2Camera::queue(int index) noexcept {
  if (index < 0 || index >= buffer_count_ || fd_ < 0) {
    return false;
  }
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  b.index = static_cast<std::uint32_t>(index);
  if (xioctl(fd_, VIDIOC_QBUF, &b) != 0) {
    counters_.last_errno = errno;
    return false;
  }
  buffers_[index].queued = true;
  return true;
}

int V4l2Camera::dequeue(int& index, std::uint32_t& sequence, std::int64_t& stamp_ns,
                        std::uint32_t& bytes_used) noexcept {
  v4l2_buffer b{};
  b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  b.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd_, VIDIOC_DQBUF, &b) != 0) {
    const int err = errno;
    if (err == EAGAIN) {
      return 0;
    }
    counters_.last_errno = err;
    return -1;
  }
  if (b.index >= static_cast<std::uint32_t>(buffer_count_)) {
    counters_.last_errno = EINVAL;
    return -1;
  }
  index = static_cast<int>(b.index);
  buffers_[index].queued = false;
  sequence = b.sequence;
  bytes_used = b.bytesused;
  if ((b.flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
    stamp_ns = static_cast<std::int64_t>(b.timestamp.tv_sec) * kNsPerS +
               static_cast<std::int64_t>(b.timestamp.tv_usec) * kNsPerUs;
  } else {
    stamp_ns = monotonic_now_ns();
    ++extra_.restamped;
  }
  if ((b.flags & V4L2_BUF_FLAG_ERROR) != 0U) {
    ++extra_.buffer_errors;
    static_cast<void>(queue(index));
    return 2;  // a corrupted frame: given back, not used
  }
  return 1;
}

void V4l2Camera::lose_device(int err) noexcept {
  ++extra_.device_lost_events;
  counters_.last_errno = err;
  teardown();
  lost_ = true;
  last_reopen_ns_ = monotonic_now_ns();
}

CameraStatus V4l2Camera::try_reopen() noexcept {
  const std::int64_t now = monotonic_now_ns();
  if (now - last_reopen_ns_ < config_.reopen_period_ns) {
    return CameraStatus::DeviceLost;
  }
  last_reopen_ns_ = now;
  ++counters_.reopen_attempts;
  return open_and_stream();
}

CameraStatus V4l2Camera::handle_events() noexcept {
  CameraStatus result = CameraStatus::Ok;
  for (int i = 0; i < 4; ++i) {
    v4l2_event ev{};
    if (xioctl(fd_, VIDIOC_DQEVENT, &ev) != 0) {
      break;
    }
    if (ev.type == V4L2_EVENT_SOURCE_CHANGE &&
        (ev.u.src_change.changes & V4L2_EVENT_SRC_CH_RESOLUTION) != 0U) {
      result = CameraStatus::WrongFormat;
    }
  }
  if (result == CameraStatus::WrongFormat) {
    ++extra_.format_changes;
    // Restart the stream with the configured format; the next cycles see
    // WrongFormat until the driver accepts it again (retried like a reopen).
    if (open_and_stream() != CameraStatus::Ok) {
      lost_ = true;
      last_reopen_ns_ = monotonic_now_ns();
    }
  }
  return result;
}

CameraStatus V4l2Camera::acquire_latest(Frame& out, std::int64_t timeout_ns) noexcept {
  if (!started_) {
    return CameraStatus::NotStarted;
  }
  if (lost_ || !streaming_) {
    const CameraStatus s = try_reopen();
    if (s != CameraStatus::Ok) {
      return s;
    }
  }
  const std::int64_t deadline = monotonic_now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  int newest = -1;
  std::uint32_t newest_seq = 0;
  std::int64_t newest_stamp = 0;
  std::uint32_t newest_used = 0;
  bool had_error = false;
  // Each round drains every ready buffer, then waits once; bounded by the
  // buffer count and a few wake-ups (spurious or event-only) per call.
  for (int round = 0; round < 4; ++round) {
    for (int k = 0; k <= kMaxV4l2Buffers; ++k) {
      int index = -1;
      std::uint32_t seq = 0;
      std::uint32_t used = 0;
      std::int64_t stamp = 0;
      const int got = dequeue(index, seq, stamp, used);
      if (got == 0) {
        break;
      }
      if (got < 0) {
        const int err = counters_.last_errno;
        if (is_lost_errno(err)) {
          lose_device(err);
          return CameraStatus::DeviceLost;
        }
        ++extra_.dequeue_errors;
        ++counters_.errors;
        had_error = true;
        break;
      }
      static_cast<void>(sequence_.update(seq));
      if (got == 2) {
        had_error = true;
        continue;
      }
      if (newest >= 0) {
        static_cast<void>(queue(newest));
        ++counters_.stale_skipped;
      }
      newest = index;
      newest_seq = seq;
      newest_stamp = stamp;
      newest_used = used;
    }
    if (newest >= 0) {
      break;
    }
    const std::int64_t left = deadline - monotonic_now_ns();
    if (left <= 0) {
      break;
    }
    pollfd p{fd_, static_cast<short>(POLLIN | POLLPRI), 0};
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(left / kNsPerS);
    ts.tv_nsec = static_cast<long>(left % kNsPerS);
    const int rc = ppoll(&p, 1, &ts, nullptr);
    if (rc == 0) {
      break;
    }
    if (rc < 0) {
      if (errno != EINTR) {
        counters_.last_errno = errno;
        ++counters_.errors;
        return CameraStatus::Error;
      }
      continue;
    }
    if ((p.revents & POLLPRI) != 0) {
      const CameraStatus ev = handle_events();
      if (ev != CameraStatus::Ok) {
        return ev;
      }
    }
    if ((p.revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 && (p.revents & POLLIN) == 0) {
      // The next DQBUF tells why (ENODEV for a vanished device).
      int index = -1;
      std::uint32_t seq = 0;
      std::uint32_t used = 0;
      std::int64_t stamp = 0;
      if (dequeue(index, seq, stamp, used) < 0 || (p.revents & POLLNVAL) != 0) {
        const int err = (p.revents & POLLNVAL) != 0 ? EBADF : counters_.last_errno;
        lose_device(is_lost_errno(err) ? err : ENODEV);
        return CameraStatus::DeviceLost;
      }
      if (index >= 0) {
        static_cast<void>(queue(index));  // rare: keep it simple, wait again
      }
    }
  }
  if (newest < 0) {
    counters_.dropped = sequence_.total_dropped();
    if (had_error) {
      return CameraStatus::Error;
    }
    ++counters_.timeouts;
    return CameraStatus::Timeout;
  }
  counters_.dropped = sequence_.total_dropped();
  if (newest_used != 0U && newest_used < image_bytes_) {
    // The driver changed the format under us: give the buffer back, restart.
    static_cast<void>(queue(newest));
    ++extra_.format_changes;
    if (open_and_stream() != CameraStatus::Ok) {
      lost_ = true;
      last_reopen_ns_ = monotonic_now_ns();
    }
    return CameraStatus::WrongFormat;
  }
  out = make_luma_frame(buffers_[newest].data, config_.format, config_.width, config_.height,
                        bytes_per_line_);
  // Frame::exposure_ns is the start of exposure: a driver that stamps the
  // end of the frame (V4L2_BUF_FLAG_TSTAMP_SRC_EOF) is moved back by one
  // frame interval, the longest an exposure plus readout can take at this rate.
  if (extra_.timestamps_end_of_frame && extra_.frame_interval_den > 0) {
    newest_stamp -=
        static_cast<std::int64_t>(extra_.frame_interval_num) * kNsPerS / extra_.frame_interval_den;
  }
  out.exposure_ns = newest_stamp;
  out.sequence = newest_seq;
  out.buffer_index = newest;
  ++counters_.frames;
  return CameraStatus::Ok;
}

void V4l2Camera::release(const Frame& frame) noexcept {
  const int i = frame.buffer_index;
  if (!streaming_ || i < 0 || i >= buffer_count_ || buffers_[i].queued) {
    return;
  }
  if (!queue(i) && is_lost_errno(counters_.last_errno)) {
    lose_device(counters_.last_errno);
  }
}

const char* to_string(V4l2Step step) noexcept {
  switch (step) {
    case V4l2Step::None:
      return "none";
    case V4l2Step::Open:
      return "open";
    case V4l2Step::QueryCap:
      return "querycap";
    case V4l2Step::NotCapture:
      return "not-a-capture-device";
    case V4l2Step::SetInput:
      return "s-input";
    case V4l2Step::SetFormat:
      return "s-fmt";
    case V4l2Step::FormatMismatch:
      return "format-mismatch";
    case V4l2Step::SetRate:
      return "s-parm";
    case V4l2Step::RequestBuffers:
      return "reqbufs";
    case V4l2Step::QueryBuffer:
      return "querybuf";
    case V4l2Step::Map:
      return "mmap";
    case V4l2Step::Queue:
      return "qbuf";
    case V4l2Step::StreamOn:
      return "streamon";
  }
  return "unknown";
}

}  // namespace aarvis::hal::lnx
