// vivid_feeder: the ground test's camera stimulus inside the emulated ARM
// computer (tests/vm/firmware_ground_test.sh). Plays a recorded Y8 sequence
// into vivid's video output node at the camera rate, so that vivid's
// loopback hands it to the capture node the firmware reads through the real
// V4L2 driver (YUYV 640x480, the luma from the frames, chroma 128).
//
// The sequence is a raw Y8 stream (file or block device): COUNT frames of
// WIDTH * HEIGHT bytes back to back, as v4l2-ctl --stream-to writes a GREY
// capture (tests/vm/mkframes.py writes it from PGM frames; aarvis-replay
// --raw plays the same bytes on the host).
// Frames are chosen by time, as a camera would see the world: frame k =
// floor((now - t0) * fps), so a slow guest skips frames instead of slowing
// the world down. Prints "AARVIS-FEED: ..." lines with CLOCK_REALTIME stamps
// (the candump log's clock) so the host can tell which frame was on show.
//
//   vivid_feeder CAPTURE_DEV OUTPUT_DEV FRAMES WIDTH HEIGHT COUNT FPS [--gap START_S:LEN_S]
//                [--slowdown S]   the world runs S times slower: frame k = (t - t0) * FPS / S
//   vivid_feeder --now      prints CLOCK_REALTIME (the guest script's event stamps)
// --gap: stop the feed (output streaming off) for LEN_S seconds at START_S;
// SIGUSR1 stops and restarts it (the "camera stops" fault of the ground test).
// Test tool: host rules (std library).
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_paused = 0;
extern "C" void on_signal(int /*sig*/) { g_stop = 1; }
extern "C" void on_pause(int /*sig*/) { g_paused = g_paused == 0 ? 1 : 0; }

double mono_s() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}
double real_s() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) * 1e-9;
}

int xioctl(int fd, unsigned long req, void* arg) {
  int r = 0;
  do {
    r = ioctl(fd, req, arg);
  } while (r != 0 && errno == EINTR);
  return r;
}

int die(const char* what) {
  std::printf("AARVIS-FEED: ERROR %s: %s\n", what, std::strerror(errno));
  std::fflush(stdout);
  return 1;
}

bool set_ctrl(int fd, const char* name, int value) {
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  for (int i = 0; i < 400 && xioctl(fd, VIDIOC_QUERYCTRL, &q) == 0; ++i) {
    if (std::strcmp(reinterpret_cast<const char*>(q.name), name) == 0) {
      v4l2_control c{};
      c.id = q.id;
      c.value = value;
      return xioctl(fd, VIDIOC_S_CTRL, &c) == 0;
    }
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--now") == 0) {
    // The guest's event stamps: CLOCK_REALTIME in s.ns (busybox date has no %N).
    std::printf("%.6f\n", real_s());
    return 0;
  }
  if (argc < 8) {
    std::fprintf(stderr,
                 "usage: vivid_feeder CAPTURE_DEV OUTPUT_DEV FRAMES WIDTH HEIGHT COUNT FPS "
                 "[--gap START_S:LEN_S]\n");
    return 2;
  }
  const char* cap_dev = argv[1];
  const char* out_dev = argv[2];
  const char* frames_path = argv[3];
  const int w = std::atoi(argv[4]);
  const int h = std::atoi(argv[5]);
  const int n = std::atoi(argv[6]);
  const double fps = std::atof(argv[7]);
  if (w <= 0 || h <= 0 || n <= 0 || fps <= 0.0) {
    std::fprintf(stderr, "vivid_feeder: bad WIDTH HEIGHT COUNT FPS\n");
    return 2;
  }
  double gap_start = -1.0, gap_len = 0.0, slowdown = 1.0;
  for (int i = 8; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--gap") == 0 &&
        std::sscanf(argv[i + 1], "%lf:%lf", &gap_start, &gap_len) == 2) {
      continue;
    }
    if (std::strcmp(argv[i], "--slowdown") == 0 &&
        std::sscanf(argv[i + 1], "%lf", &slowdown) == 1 && slowdown >= 1.0) {
      continue;
    }
    std::fprintf(stderr, "vivid_feeder: bad option %s\n", argv[i]);
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGUSR1, on_pause);

  const int src = open(frames_path, O_RDONLY);
  if (src < 0) return die("open frames");
  const std::size_t frame_bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<std::uint8_t> luma(frame_bytes);

  // Loopback: capture input 3 (HDMI 0) shows output 1 (HDMI 0) when
  // "Loop Video" is on; no OSD text over the frames.
  {
    const int fd = open(cap_dev, O_RDWR);
    if (fd < 0) return die("open capture");
    int input = 3;
    if (xioctl(fd, VIDIOC_S_INPUT, &input) != 0) return die("capture S_INPUT 3");
    if (!set_ctrl(fd, "Loop Video", 1)) return die("capture control Loop Video");
    if (!set_ctrl(fd, "OSD Text Mode", 2)) return die("capture control OSD Text Mode");
    close(fd);
  }
  const int fd = open(out_dev, O_RDWR);
  if (fd < 0) return die("open output");
  int output = 1;
  if (xioctl(fd, VIDIOC_S_OUTPUT, &output) != 0) return die("output S_OUTPUT 1");
  v4l2_format fmt{};
  fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  fmt.fmt.pix.width = static_cast<std::uint32_t>(w);
  fmt.fmt.pix.height = static_cast<std::uint32_t>(h);
  fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
  fmt.fmt.pix.field = V4L2_FIELD_NONE;
  if (xioctl(fd, VIDIOC_S_FMT, &fmt) != 0) return die("output S_FMT YUYV");
  if (fmt.fmt.pix.width != static_cast<std::uint32_t>(w) ||
      fmt.fmt.pix.height != static_cast<std::uint32_t>(h)) {
    std::printf("AARVIS-FEED: ERROR output format %ux%u, wanted %dx%d\n", fmt.fmt.pix.width,
                fmt.fmt.pix.height, w, h);
    return 1;
  }
  v4l2_streamparm parm{};
  parm.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  parm.parm.output.timeperframe = {1, static_cast<std::uint32_t>(std::lround(fps))};
  (void)xioctl(fd, VIDIOC_S_PARM, &parm);
  const std::size_t stride = fmt.fmt.pix.bytesperline;
  v4l2_requestbuffers req{};
  req.count = 4;
  req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  req.memory = V4L2_MEMORY_MMAP;
  if (xioctl(fd, VIDIOC_REQBUFS, &req) != 0 || req.count < 2) return die("output REQBUFS");
  std::vector<std::uint8_t*> maps(req.count, nullptr);
  std::vector<std::size_t> lens(req.count, 0);
  for (unsigned i = 0; i < req.count; ++i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    if (xioctl(fd, VIDIOC_QUERYBUF, &b) != 0) return die("output QUERYBUF");
    lens[i] = b.length;
    void* p = mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset);
    if (p == MAP_FAILED) return die("output mmap");
    maps[i] = static_cast<std::uint8_t*>(p);
  }

  // The world's frame rate: the sequence's rate, divided by --slowdown.
  const double world_fps = fps / slowdown;
  std::vector<int> shown(req.count, -1);  // frame in each buffer (refill only when it changes)
  const double t0_mono = mono_s();
  const double t0_real = real_s();
  int last_k = -1;
  long fed = 0, repeated = 0, skipped = 0;
  // Fills buffer i with the frame on show now; false at the end of the sequence.
  auto fill = [&](unsigned i) {
    const double t = mono_s() - t0_mono;
    int k = static_cast<int>(std::floor(t * world_fps));
    if (k >= n) return false;
    if (k == last_k) ++repeated;
    if (last_k >= 0 && k > last_k + 1) skipped += k - last_k - 1;
    last_k = k;
    if (shown[i] == k) return true;
    shown[i] = k;
    const off_t at = static_cast<off_t>(k) * static_cast<off_t>(frame_bytes);
    if (pread(src, luma.data(), frame_bytes, at) != static_cast<ssize_t>(frame_bytes)) {
      std::printf("AARVIS-FEED: ERROR short read of frame %d\n", k);
      return false;
    }
    for (int y = 0; y < h; ++y) {
      std::uint8_t* row = maps[i] + static_cast<std::size_t>(y) * stride;
      const std::uint8_t* l =
          luma.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      for (int x = 0; x < w; ++x) {
        row[2 * x] = l[x];
        row[2 * x + 1] = 128;
      }
    }
    return true;
  };
  auto qbuf = [&](unsigned i) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = i;
    b.bytesused = static_cast<std::uint32_t>(stride * static_cast<std::size_t>(h));
    b.field = V4L2_FIELD_NONE;
    if (xioctl(fd, VIDIOC_QBUF, &b) != 0) return false;
    ++fed;
    return true;
  };
  for (unsigned i = 0; i < req.count; ++i) {
    if (!fill(i) || !qbuf(i)) return die("output first QBUF");
  }
  int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
  if (xioctl(fd, VIDIOC_STREAMON, &type) != 0) return die("output STREAMON");
  std::printf("AARVIS-FEED: start t0_real=%.6f fps=%g world_fps=%g frames=%d size=%dx%d\n", t0_real,
              fps, world_fps, n, w, h);
  std::fflush(stdout);

  double next_report = 1.0;
  bool in_gap = false;
  bool ended = false;
  while (g_stop == 0 && !ended) {
    const double t = mono_s() - t0_mono;
    const bool gap =
        (gap_start >= 0.0 && t >= gap_start && t < gap_start + gap_len) || g_paused != 0;
    if (gap != in_gap) {
      in_gap = gap;
      // The feed stops: output streaming off (with nothing queued vivid's
      // loopback would keep showing the last frame, which no camera does);
      // vivid's capture then shows its own pattern instead of the scene.
      // It resumes with every buffer queued again and streaming on.
      if (gap) {
        (void)xioctl(fd, VIDIOC_STREAMOFF, &type);
      } else {
        for (unsigned i = 0; i < req.count; ++i) {
          if (!fill(i) || !qbuf(i)) return die("output QBUF after the gap");
        }
        if (xioctl(fd, VIDIOC_STREAMON, &type) != 0) return die("output STREAMON after the gap");
      }
      std::printf("AARVIS-FEED: gap %s t=%.3f real=%.6f\n", gap ? "begin" : "end", t, real_s());
      std::fflush(stdout);
    }
    if (t >= next_report) {
      std::printf("AARVIS-FEED: t=%.1f real=%.6f k=%d fed=%ld repeated=%ld skipped=%ld\n", t,
                  real_s(), last_k, fed, repeated, skipped);
      std::fflush(stdout);
      next_report += 1.0;
    }
    if (gap) {
      usleep(5000);
      continue;
    }
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    b.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd, VIDIOC_DQBUF, &b) == 0) {
      if (!fill(b.index)) {
        ended = true;
        break;
      }
      if (!qbuf(b.index)) return die("output QBUF");
    } else if (errno == EAGAIN || errno == EINVAL) {
      usleep(2000);
    } else {
      usleep(2000);
    }
  }
  std::printf("AARVIS-FEED: stop t=%.3f k=%d fed=%ld repeated=%ld skipped=%ld%s\n",
              mono_s() - t0_mono, last_k, fed, repeated, skipped,
              ended ? " (end of sequence)" : "");
  std::fflush(stdout);
  (void)xioctl(fd, VIDIOC_STREAMOFF, &type);
  for (unsigned i = 0; i < req.count; ++i) munmap(maps[i], lens[i]);
  close(fd);
  close(src);
  return 0;
}
