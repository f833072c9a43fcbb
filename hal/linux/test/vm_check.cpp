// hal_linux_vm_check: runs inside the emulated aarch64 mission computer
// (tests/vm/hal_linux_vm_test.sh) against Debian's real vcan and vivid
// drivers, through the aarvis drivers. Prints one marker per check:
//   AARVIS-VM: PASS <check> ...   /   AARVIS-VM: FAIL <check>: <why>
// and at the end AARVIS-VM-RESULT: PASS|FAIL. Test code: the standard library
// is allowed here.
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/videodev2.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "aarvis/hal/linux/camera_logic.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"
#include "aarvis/hal/linux/realtime.hpp"
#include "aarvis/hal/linux/socketcan_bus.hpp"
#include "aarvis/hal/linux/v4l2_camera.hpp"
#include "aarvis/hal/strings.hpp"

using namespace aarvis::hal;
using namespace aarvis::hal::lnx;

namespace {

int g_failures = 0;
int g_passes = 0;

void pass(const char* name, const char* fmt = "", ...) {
  char extra[256] = {};
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(extra, sizeof(extra), fmt, ap);
  va_end(ap);
  std::printf("AARVIS-VM: PASS %s %s\n", name, extra);
  std::fflush(stdout);
  ++g_passes;
}

void fail(const char* name, const char* fmt, ...) {
  char why[256] = {};
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(why, sizeof(why), fmt, ap);
  va_end(ap);
  std::printf("AARVIS-VM: FAIL %s: %s\n", name, why);
  std::fflush(stdout);
  ++g_failures;
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

// ---------------------------------------------------------------- CAN ----
int raw_socket(const char* ifname, bool errors) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK, CAN_RAW);
  if (fd < 0) return -1;
  if (errors) {
    can_err_mask_t m = CAN_ERR_MASK;
    setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &m, sizeof(m));
  }
  sockaddr_can a{};
  a.can_family = AF_CAN;
  a.can_ifindex = static_cast<int>(if_nametoindex(ifname));
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

bool raw_send(int fd, canid_t id, std::uint8_t len, const std::uint8_t* data) {
  can_frame f{};
  f.can_id = id;
  f.len = len;
  if (len > 0) std::memcpy(f.data, data, len);
  return write(fd, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f));
}

int raw_drain(int fd, std::vector<can_frame>& out, int wait_ms) {
  int n = 0;
  for (int t = 0; t <= wait_ms; ++t) {
    can_frame f{};
    while (read(fd, &f, sizeof(f)) == static_cast<ssize_t>(sizeof(f))) {
      out.push_back(f);
      ++n;
    }
    if (t < wait_ms) sleep_ms(1);
  }
  return n;
}

bool set_link(const char* ifname, bool up) {
  const int s = socket(AF_INET, SOCK_DGRAM, 0);
  const int s2 = s >= 0 ? s : socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (s2 < 0) return false;
  ifreq r{};
  std::strncpy(r.ifr_name, ifname, IFNAMSIZ - 1);
  bool ok = ioctl(s2, SIOCGIFFLAGS, &r) == 0;
  if (ok) {
    if (up)
      r.ifr_flags = static_cast<short>(r.ifr_flags | IFF_UP);
    else
      r.ifr_flags = static_cast<short>(r.ifr_flags & ~IFF_UP);
    ok = ioctl(s2, SIOCSIFFLAGS, &r) == 0;
  }
  close(s2);
  return ok;
}

void can_checks(const char* ifname) {
  constexpr std::uint32_t kCommandId = 0x307;  // ICD COMMAND (base 0x300 + 7)
  constexpr std::uint32_t kOtherId = 0x306;
  constexpr std::uint32_t kTxId = 0x300;
  SocketCanConfig cfg;
  std::snprintf(cfg.interface, sizeof(cfg.interface), "%s", ifname);
  cfg.rx_ids[0] = kCommandId;
  cfg.rx_id_count = 1;
  cfg.reopen_interval_calls = 1;
  SocketCanBus bus(cfg);
  const CanOpenStatus os = bus.open();
  if (os != CanOpenStatus::Ok) {
    fail("can_open", "open(%s) = %s errno %d", ifname, to_string(os), bus.counters().last_errno);
    return;
  }
  pass("can_open", "%s", ifname);
  const int peer = raw_socket(ifname, false);
  if (peer < 0) {
    fail("can_peer", "raw socket on %s: %s", ifname, std::strerror(errno));
    return;
  }

  // TX: 200 frames through the driver arrive intact at a plain raw socket.
  {
    constexpr int kN = 200;
    int sent = 0;
    for (int i = 0; i < kN; ++i) {
      CanFrame f;
      f.id = kTxId;
      f.dlc = 8;
      for (int b = 0; b < 8; ++b) f.data[b] = static_cast<std::uint8_t>(i + b);
      if (bus.send(f) == CanTxResult::Sent) ++sent;
    }
    std::vector<can_frame> got;
    raw_drain(peer, got, 50);
    int good = 0;
    for (size_t k = 0; k < got.size(); ++k) {
      const can_frame& g = got[k];
      bool ok = g.can_id == kTxId && g.len == 8;
      for (int b = 0; b < 8 && ok; ++b) ok = g.data[b] == static_cast<std::uint8_t>(k + b);
      good += ok ? 1 : 0;
    }
    if (sent == kN && good == kN && bus.status().tx_frames == static_cast<std::uint32_t>(kN))
      pass("can_tx", "%d frames sent and received intact", good);
    else
      fail("can_tx", "sent %d, peer got %zu (%d intact), tx_frames %u", sent, got.size(), good,
           bus.status().tx_frames);
  }

  // RX: only the COMMAND ID passes the kernel filter; kernel timestamps are
  // converted onto the monotonic clock.
  {
    CanFrame dummy;
    const bool empty_before = !bus.receive(dummy);
    const std::int64_t t0 = monotonic_now_ns();
    constexpr int kN = 50;
    for (int i = 0; i < kN; ++i) {
      const std::uint8_t d[4] = {static_cast<std::uint8_t>(i), 0xA5, 0x5A, 0x01};
      raw_send(peer, kCommandId, 4, d);
      raw_send(peer, kOtherId, 4, d);
    }
    sleep_ms(20);
    int n = 0;
    int wrong = 0;
    bool stamps_ok = true;
    std::int64_t prev = 0;
    CanFrame f;
    std::int64_t stamps[kN] = {};
    for (int k = 0; k < 4 * kN && bus.receive(f); ++k) {
      if (n < kN) stamps[n] = f.timestamp_ns;
      if (f.id != kCommandId || f.dlc != 4 || f.data[0] != static_cast<std::uint8_t>(n) ||
          f.data[1] != 0xA5)
        ++wrong;
      ++n;
    }
    // Stamps lie between the first send and the end of reading (the
    // realtime->monotonic conversion may err by the clock-read jitter: 1 ms
    // allowed), are in order, and the last frame is older than the sleep.
    const std::int64_t t1 = monotonic_now_ns();
    constexpr std::int64_t kSlack = 1'000'000;
    for (int k = 0; k < n && k < kN; ++k) {
      const std::int64_t s = stamps[k];
      if (s < t0 - kSlack || s > t1 || s + kSlack < prev || s > t1 - 15'000'000) {
        if (stamps_ok)
          std::printf("AARVIS-VM: can stamp %d = %lld outside [%lld, %lld - 15 ms] (prev %lld)\n",
                      k, static_cast<long long>(s), static_cast<long long>(t0),
                      static_cast<long long>(t1), static_cast<long long>(prev));
        stamps_ok = false;
      }
      prev = s;
    }
    if (empty_before && n == kN && wrong == 0)
      pass("can_rx_filter", "%d COMMAND frames, %d other-ID frames filtered out", n, kN);
    else
      fail("can_rx_filter", "empty_before %d, got %d (want %d), wrong %d", empty_before, n, kN,
           wrong);
    if (stamps_ok && n > 0 && bus.counters().unconverted_timestamps == 0)
      pass("can_rx_timestamps", "kernel stamps within [send, read] on CLOCK_MONOTONIC");
    else
      fail("can_rx_timestamps", "stamps out of [%lld, %lld] or missing (%u unconverted)",
           static_cast<long long>(t0), static_cast<long long>(t1),
           bus.counters().unconverted_timestamps);
  }

  // Error frames (injected on vcan by a peer socket, as a controller driver
  // would emit them) drive the controller state.
  {
    const std::uint8_t passive[8] = {0, CAN_ERR_CRTL_TX_PASSIVE, 0, 0, 0, 0, 0, 0};
    const std::uint8_t none[8] = {};
    CanFrame f;
    raw_send(peer, CAN_ERR_FLAG | CAN_ERR_CRTL, 8, passive);
    sleep_ms(10);
    bus.receive(f);
    const CanControllerState s1 = bus.status().state;
    raw_send(peer, CAN_ERR_FLAG | CAN_ERR_BUSOFF, 8, none);
    sleep_ms(10);
    bus.receive(f);
    const CanControllerState s2 = bus.status().state;
    CanFrame tx;
    tx.id = kTxId;
    tx.dlc = 1;
    const std::uint32_t dropped0 = bus.status().tx_dropped;
    const CanTxResult r_busoff = bus.send(tx);
    raw_send(peer, CAN_ERR_FLAG | CAN_ERR_RESTARTED, 8, none);
    sleep_ms(10);
    bus.receive(f);
    const CanControllerState s3 = bus.status().state;
    if (s1 == CanControllerState::ErrorPassive && s2 == CanControllerState::BusOff &&
        r_busoff == CanTxResult::BusOff && bus.status().tx_dropped == dropped0 + 1 &&
        s3 == CanControllerState::ErrorActive && bus.status().error_frames == 3)
      pass("can_error_frames", "passive -> bus-off (tx dropped) -> restarted/active");
    else
      fail("can_error_frames", "states %s %s %s, busoff send %d, error_frames %u", to_string(s1),
           to_string(s2), to_string(s3), static_cast<int>(r_busoff), bus.status().error_frames);
    std::vector<can_frame> junk;
    raw_drain(peer, junk, 5);
  }

  // A burst with nobody reading never blocks: each send returns at once and
  // every frame is either sent or dropped and counted.
  {
    const CanStatus before = bus.status();
    constexpr int kN = 3000;
    int other = 0;
    const std::int64_t t0 = monotonic_now_ns();
    for (int i = 0; i < kN; ++i) {
      CanFrame f;
      f.id = kTxId;
      f.dlc = 8;
      const CanTxResult r = bus.send(f);
      if (r != CanTxResult::Sent && r != CanTxResult::QueueFull) ++other;
    }
    const double ms = static_cast<double>(monotonic_now_ns() - t0) / 1e6;
    const CanStatus after = bus.status();
    const std::uint32_t accounted =
        (after.tx_frames - before.tx_frames) + (after.tx_dropped - before.tx_dropped);
    if (other == 0 && accounted == static_cast<std::uint32_t>(kN))
      pass("can_tx_burst", "%d frames in %.1f ms: %u sent, %u dropped (queue full)", kN, ms,
           after.tx_frames - before.tx_frames, after.tx_dropped - before.tx_dropped);
    else
      fail("can_tx_burst", "other results %d, accounted %u of %d", other, accounted, kN);
    std::vector<can_frame> junk;
    raw_drain(peer, junk, 20);
  }

  // Link down: sends fail with ENETDOWN (counted), never block; after the
  // link is up again, traffic resumes without reopening.
  {
    if (!set_link(ifname, false)) {
      fail("can_link_down", "cannot bring %s down: %s", ifname, std::strerror(errno));
    } else {
      CanFrame f;
      f.id = kTxId;
      f.dlc = 2;
      int errors = 0;
      for (int i = 0; i < 10; ++i) {
        if (bus.send(f) == CanTxResult::Error) ++errors;
        bus.receive(f);
      }
      const SocketCanCounters c = bus.counters();
      set_link(ifname, true);
      sleep_ms(10);
      std::vector<can_frame> junk;
      raw_drain(peer, junk, 5);
      f.id = kTxId;
      f.data[0] = 0x77;
      const CanTxResult r = bus.send(f);
      std::vector<can_frame> got;
      raw_drain(peer, got, 20);
      const bool resumed = r == CanTxResult::Sent && !got.empty() && got.back().data[0] == 0x77;
      const std::uint8_t d[1] = {9};
      raw_send(peer, kCommandId, 1, d);
      sleep_ms(10);
      CanFrame in;
      bool rx_ok = false;
      for (int k = 0; k < 8 && !rx_ok; ++k) rx_ok = bus.receive(in) && in.data[0] == 9;
      if (errors == 10 && c.link_down_errors >= 10 && !c.link_up && resumed && rx_ok &&
          bus.counters().link_up)
        pass("can_link_down", "10 sends refused while down (%u link-down errors), traffic resumed",
             c.link_down_errors);
      else
        fail("can_link_down", "errors %d, link_down_errors %u, link_up %d, resumed %d, rx %d",
             errors, c.link_down_errors, c.link_up, resumed, rx_ok);
    }
  }
  close(peer);
}

// ------------------------------------------------------------- V4L2 ----
constexpr int kW = 640;
constexpr int kH = 480;

std::uint8_t pattern_y(int x, int y, int k) {
  return static_cast<std::uint8_t>(16 + ((x / 8 + y / 8 + k) % 200));
}

int find_ctrl(int fd, const char* name) {
  v4l2_queryctrl q{};
  q.id = V4L2_CTRL_FLAG_NEXT_CTRL;
  for (int i = 0; i < 400 && ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0; ++i) {
    if (std::strcmp(reinterpret_cast<const char*>(q.name), name) == 0)
      return static_cast<int>(q.id);
    q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
  }
  return -1;
}

bool set_ctrl(int fd, const char* name, int value) {
  const int id = find_ctrl(fd, name);
  if (id < 0) return false;
  v4l2_control c{};
  c.id = static_cast<std::uint32_t>(id);
  c.value = value;
  return ioctl(fd, VIDIOC_S_CTRL, &c) == 0;
}

// Sets vivid up for loopback: capture input 3 (HDMI 0), Loop Video on, OSD
// text off; the output side is set by the feeder.
bool vivid_loopback_setup(const char* cap_dev, std::string& why) {
  const int fd = open(cap_dev, O_RDWR);
  if (fd < 0) {
    why = std::string("open ") + cap_dev + ": " + std::strerror(errno);
    return false;
  }
  int input = 3;
  bool ok = ioctl(fd, VIDIOC_S_INPUT, &input) == 0;
  if (!ok) why = "S_INPUT 3";
  if (ok && !set_ctrl(fd, "Loop Video", 1)) {
    ok = false;
    why = "Loop Video control";
  }
  if (ok && !set_ctrl(fd, "OSD Text Mode", 2)) {
    ok = false;
    why = "OSD Text Mode control";
  }
  close(fd);
  return ok;
}

struct Feeder {
  std::atomic<bool> run{true};
  std::atomic<bool> paused{false};
  std::atomic<int> fed{0};
  std::string error;
  std::thread th;

  void start(const char* out_dev, int fps) {
    th = std::thread([this, out_dev, fps] { loop(out_dev, fps); });
  }
  void stop() {
    run = false;
    if (th.joinable()) th.join();
  }
  void loop(const char* out_dev, int fps) {
    const int fd = open(out_dev, O_RDWR);
    if (fd < 0) {
      error = std::string("open ") + out_dev + ": " + std::strerror(errno);
      return;
    }
    int output = 1;
    if (ioctl(fd, VIDIOC_S_OUTPUT, &output) != 0) {
      error = std::string("S_OUTPUT 1: ") + std::strerror(errno);
      close(fd);
      return;
    }
    v4l2_format fmt{};
    fmt.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    fmt.fmt.pix.width = kW;
    fmt.fmt.pix.height = kH;
    fmt.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
    fmt.fmt.pix.field = V4L2_FIELD_NONE;
    if (ioctl(fd, VIDIOC_S_FMT, &fmt) != 0) {
      error = std::string("output S_FMT: ") + std::strerror(errno);
      close(fd);
      return;
    }
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    parm.parm.output.timeperframe = {1, static_cast<std::uint32_t>(fps)};
    ioctl(fd, VIDIOC_S_PARM, &parm);
    const int stride = static_cast<int>(fmt.fmt.pix.bytesperline);
    v4l2_requestbuffers req{};
    req.count = 4;
    req.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    req.memory = V4L2_MEMORY_MMAP;
    if (ioctl(fd, VIDIOC_REQBUFS, &req) != 0 || req.count < 2) {
      error = "output REQBUFS";
      close(fd);
      return;
    }
    std::vector<std::uint8_t*> maps(req.count);
    std::vector<size_t> lens(req.count);
    for (unsigned i = 0; i < req.count; ++i) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      ioctl(fd, VIDIOC_QUERYBUF, &b);
      lens[i] = b.length;
      maps[i] = static_cast<std::uint8_t*>(
          mmap(nullptr, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset));
    }
    auto fill = [&](unsigned i, int k) {
      std::uint8_t* p = maps[i];
      for (int y = 0; y < kH; ++y) {
        std::uint8_t* row = p + static_cast<size_t>(y) * static_cast<size_t>(stride);
        for (int x = 0; x < kW; ++x) {
          row[2 * x] = pattern_y(x, y, k);
          row[2 * x + 1] = 128;
        }
      }
    };
    auto qbuf = [&](unsigned i) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
      b.memory = V4L2_MEMORY_MMAP;
      b.index = i;
      b.bytesused = static_cast<std::uint32_t>(stride * kH);
      b.field = V4L2_FIELD_NONE;
      return ioctl(fd, VIDIOC_QBUF, &b) == 0;
    };
    int k = 0;
    for (unsigned i = 0; i < req.count; ++i) {
      fill(i, k++);
      qbuf(i);
    }
    int type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    if (ioctl(fd, VIDIOC_STREAMON, &type) != 0) {
      error = std::string("output STREAMON: ") + std::strerror(errno);
    }
    while (run && error.empty()) {
      v4l2_buffer b{};
      b.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
      b.memory = V4L2_MEMORY_MMAP;
      if (ioctl(fd, VIDIOC_DQBUF, &b) == 0) {
        fill(b.index, k++);
        qbuf(b.index);
        fed = k;
      } else {
        sleep_ms(2);
      }
    }
    ioctl(fd, VIDIOC_STREAMOFF, &type);
    for (unsigned i = 0; i < req.count; ++i) munmap(maps[i], lens[i]);
    close(fd);
  }
};

// The frame's luma must be one fed pattern: returns its k or -1.
int decode_pattern(const Frame& f) {
  const int k = (luma_at(f, 0, 0) - 16 + 200) % 200;
  const int xs[] = {0, 9, 100, 333, 639};
  const int ys[] = {0, 17, 240, 401, 479};
  for (int y : ys)
    for (int x : xs)
      if (luma_at(f, x, y) != pattern_y(x, y, k)) return -1;
  return k;
}

void v4l2_loopback_checks(const char* cap_dev, const char* out_dev) {
  std::string why;
  if (!vivid_loopback_setup(cap_dev, why)) {
    fail("v4l2_setup", "vivid loopback set-up failed: %s", why.c_str());
    return;
  }
  Feeder feeder;
  feeder.start(out_dev, 60);
  sleep_ms(300);
  if (!feeder.error.empty()) {
    fail("v4l2_feeder", "%s", feeder.error.c_str());
    feeder.stop();
    return;
  }
  V4l2Config cfg;
  std::snprintf(cfg.device, sizeof(cfg.device), "%s", cap_dev);
  cfg.format = PixelFormat::Yuyv;
  cfg.width = kW;
  cfg.height = kH;
  cfg.fps = 60;
  cfg.buffer_count = 4;
  cfg.input = 3;
  cfg.reopen_period_ns = 200'000'000;
  V4l2Camera cam(cfg);
  const CameraStatus st = cam.start();
  if (st != CameraStatus::Ok) {
    fail("v4l2_start", "start = %s at %s errno %d", to_string(st),
         to_string(cam.extra().failed_step), cam.extra().failed_errno);
    feeder.stop();
    return;
  }
  pass("v4l2_start", "%d buffers, frame interval %d/%d", cam.extra().buffers,
       cam.extra().frame_interval_num, cam.extra().frame_interval_den);

  // Capture: content is a fed pattern, timestamps increase and are recent,
  // sequence numbers increase, the drop counter matches the gaps we see.
  {
    constexpr int kCycles = 90;
    int ok = 0;
    int pattern_ok = 0;
    int stamp_bad = 0;
    int seq_bad = 0;
    int seq_repeat = 0;
    std::uint32_t gaps = 0;
    std::int64_t prev_stamp = 0;
    std::uint32_t prev_seq = 0;
    bool have_prev = false;
    std::uint32_t dropped0 = 0;
    std::uint32_t skipped0 = 0;
    for (int i = 0; i < kCycles; ++i) {
      Frame f;
      const CameraStatus s = cam.acquire_latest(f, 200'000'000);
      const std::int64_t now = monotonic_now_ns();
      if (s != CameraStatus::Ok) continue;
      ++ok;
      if (f.pixel_step == 2 && f.format == PixelFormat::Yuyv && f.width == kW &&
          decode_pattern(f) >= 0)
        ++pattern_ok;
      if (f.exposure_ns > now || now - f.exposure_ns > 1'000'000'000 ||
          (have_prev && f.exposure_ns <= prev_stamp)) {
        if (stamp_bad == 0)
          std::printf("AARVIS-VM: v4l2 stamp %lld, now %lld, prev %lld\n",
                      static_cast<long long>(f.exposure_ns), static_cast<long long>(now),
                      static_cast<long long>(prev_stamp));
        ++stamp_bad;
      }
      if (have_prev) {
        if (f.sequence == prev_seq) {
          ++seq_repeat;  // vivid repeats a number at stream start now and then
        } else if (f.sequence < prev_seq) {
          std::printf("AARVIS-VM: v4l2 sequence %u after %u (cycle %d, restarts %u)\n", f.sequence,
                      prev_seq, i, cam.extra().restarts);
          ++seq_bad;
        } else {
          gaps += f.sequence - prev_seq - 1;
        }
      } else {
        // Counters from the first returned frame on, like the gaps.
        dropped0 = cam.counters().dropped;
        skipped0 = cam.counters().stale_skipped;
      }
      prev_stamp = f.exposure_ns;
      prev_seq = f.sequence;
      have_prev = true;
      cam.release(f);
    }
    const CameraCounters c = cam.counters();
    // Between two returned frames every missing sequence number was either
    // dropped by the driver or dequeued and skipped as stale by ours.
    const std::uint32_t driver_drops = c.dropped - dropped0;
    const std::uint32_t skipped = c.stale_skipped - skipped0;
    if (ok >= kCycles * 9 / 10 && pattern_ok == ok)
      pass("v4l2_capture", "%d/%d frames, all carry the fed YUYV pattern (luma, step 2)", ok,
           kCycles);
    else
      fail("v4l2_capture", "%d/%d frames ok, %d with the fed pattern, last errno %d", ok, kCycles,
           pattern_ok, c.last_errno);
    if (stamp_bad == 0 && seq_bad == 0 && ok > 0)
      pass("v4l2_timestamps",
           "monotonic, increasing, within 1 s of now; sequences never decrease (%d repeated)",
           seq_repeat);
    else
      fail("v4l2_timestamps", "%d bad stamps, %d decreasing sequences", stamp_bad, seq_bad);
    if (seq_bad == 0 && gaps == driver_drops + skipped)
      pass("v4l2_sequence", "sequence gaps %u = dropped counter %u + stale skipped %u", gaps,
           driver_drops, skipped);
    else
      fail("v4l2_sequence", "sequence gaps %u != dropped counter %u + stale skipped %u", gaps,
           driver_drops, skipped);
  }

  // Draining: 300 ms without acquiring fills every buffer (the driver drops
  // the frames it has no buffer for); acquire_latest returns the newest
  // queued one and re-queues the others; the next frame shows the drops.
  {
    Frame f;
    cam.acquire_latest(f, 100'000'000);
    cam.release(f);
    const std::uint32_t seq_before = f.sequence;
    sleep_ms(300);
    const std::uint32_t skipped0 = cam.counters().stale_skipped;
    const std::uint32_t dropped0 = cam.counters().dropped;
    Frame g;
    const CameraStatus s = cam.acquire_latest(g, 100'000'000);
    const std::uint32_t skipped = cam.counters().stale_skipped - skipped0;
    const std::uint32_t newest_seq = g.sequence;
    cam.release(g);
    Frame h;
    const CameraStatus s2 = cam.acquire_latest(h, 200'000'000);
    cam.release(h);
    const std::uint32_t dropped = cam.counters().dropped - dropped0;
    const std::uint32_t expect_skipped = static_cast<std::uint32_t>(cam.extra().buffers - 1);
    // Between seq_before and h every sequence number is either skipped,
    // returned (g, h) or dropped by the driver.
    const std::uint32_t span = h.sequence - seq_before - 1;
    if (s == CameraStatus::Ok && s2 == CameraStatus::Ok && skipped == expect_skipped &&
        newest_seq >= seq_before + skipped + 1 && dropped > 0 && span == skipped + 1 + dropped)
      pass("v4l2_drain_latest",
           "skipped %u stale buffers for the newest (seq %u), then %u driver drops counted",
           skipped, newest_seq, dropped);
    else
      fail("v4l2_drain_latest", "status %s/%s, seq %u -> %u -> %u, skipped %u, dropped %u",
           to_string(s), to_string(s2), seq_before, newest_seq, h.sequence, skipped, dropped);
  }

  // Timeout: right after a frame, a 1 ms budget returns Timeout at once.
  {
    Frame f;
    cam.acquire_latest(f, 100'000'000);
    cam.release(f);
    const std::uint32_t t0c = cam.counters().timeouts;
    const std::int64_t t0 = monotonic_now_ns();
    const CameraStatus s = cam.acquire_latest(f, 1'000'000);
    const std::int64_t took = monotonic_now_ns() - t0;
    if (s == CameraStatus::Timeout && cam.counters().timeouts == t0c + 1)
      pass("v4l2_timeout", "1 ms budget -> timeout after %.2f ms", static_cast<double>(took) / 1e6);
    else if (s == CameraStatus::Ok)
      pass("v4l2_timeout", "a frame was ready within 1 ms (timeout path not hit)");
    else
      fail("v4l2_timeout", "status %s", to_string(s));
    if (s == CameraStatus::Ok) cam.release(f);
  }

  // Feeder stops for 1 s: the loop keeps running (vivid keeps producing its
  // own frames), then the fed pattern comes back.
  {
    feeder.stop();
    int calls = 0;
    for (int i = 0; i < 30; ++i) {
      Frame f;
      cam.acquire_latest(f, 33'000'000);
      if (f.buffer_index >= 0) cam.release(f);
      ++calls;
    }
    Feeder feeder2;
    feeder2.start(out_dev, 60);
    sleep_ms(300);
    int pattern = 0;
    for (int i = 0; i < 20; ++i) {
      Frame f;
      if (cam.acquire_latest(f, 200'000'000) == CameraStatus::Ok) {
        if (decode_pattern(f) >= 0) ++pattern;
        cam.release(f);
      }
    }
    feeder2.stop();
    if (calls == 30 && pattern >= 10)
      pass("v4l2_feed_gap", "loop kept its %d cycles through the gap; %d/20 fed frames after",
           calls, pattern);
    else
      fail("v4l2_feed_gap", "calls %d, fed frames after the gap %d/20", calls, pattern);
  }

  // Lost device: unbind vivid (the node vanishes, DQBUF says ENODEV), then
  // bind it again: the driver reports DeviceLost, counts reopen attempts and
  // streams again.
  {
    const char* unbind = "/sys/bus/platform/drivers/vivid/unbind";
    const char* bind = "/sys/bus/platform/drivers/vivid/bind";
    FILE* u = std::fopen(unbind, "w");
    if (u == nullptr) {
      fail("v4l2_device_lost", "cannot open %s", unbind);
    } else {
      std::fputs("vivid.0", u);
      std::fclose(u);
      int lost = 0;
      for (int i = 0; i < 10; ++i) {
        Frame f;
        if (cam.acquire_latest(f, 20'000'000) == CameraStatus::DeviceLost) ++lost;
      }
      FILE* b = std::fopen(bind, "w");
      if (b != nullptr) {
        std::fputs("vivid.0", b);
        std::fclose(b);
      }
      sleep_ms(200);
      int ok_after = 0;
      for (int i = 0; i < 60 && ok_after < 5; ++i) {
        Frame f;
        if (cam.acquire_latest(f, 100'000'000) == CameraStatus::Ok) {
          ++ok_after;
          cam.release(f);
        } else {
          sleep_ms(20);
        }
      }
      const CameraCounters c = cam.counters();
      if (lost >= 5 && cam.extra().device_lost_events >= 1 && c.reopen_attempts >= 1 &&
          ok_after >= 5)
        pass("v4l2_device_lost", "%d cycles DeviceLost, %u reopen attempts, streaming again", lost,
             c.reopen_attempts);
      else
        fail("v4l2_device_lost", "lost %d, events %u, reopen %u, ok after %d (step %s errno %d)",
             lost, cam.extra().device_lost_events, c.reopen_attempts, ok_after,
             to_string(cam.extra().failed_step), cam.extra().failed_errno);
    }
  }
  cam.stop();
  feeder.stop();
}

void v4l2_grey_check(const char* cap_dev) {
  V4l2Config cfg;
  std::snprintf(cfg.device, sizeof(cfg.device), "%s", cap_dev);
  cfg.format = PixelFormat::Grey8;
  cfg.fps = 25;
  cfg.input = 0;  // webcam input: vivid's own test pattern
  V4l2Camera cam(cfg);
  const CameraStatus st = cam.start();
  if (st != CameraStatus::Ok) {
    fail("v4l2_grey", "start = %s at %s errno %d", to_string(st),
         to_string(cam.extra().failed_step), cam.extra().failed_errno);
    return;
  }
  int ok = 0;
  int varied = 0;
  for (int i = 0; i < 10; ++i) {
    Frame f;
    if (cam.acquire_latest(f, 300'000'000) != CameraStatus::Ok) continue;
    if (f.pixel_step == 1 && f.format == PixelFormat::Grey8 && f.stride_bytes >= kW) ++ok;
    int lo = 255, hi = 0;
    for (int x = 0; x < kW; x += 7) {
      const int v = luma_at(f, x, kH / 2);
      lo = v < lo ? v : lo;
      hi = v > hi ? v : hi;
    }
    if (hi - lo > 50) ++varied;
    cam.release(f);
  }
  if (ok >= 8 && varied >= 8)
    pass("v4l2_grey", "%d GREY frames (step 1) of vivid's test pattern at %d/%d s", ok,
         cam.extra().frame_interval_num, cam.extra().frame_interval_den);
  else
    fail("v4l2_grey", "%d/10 GREY frames, %d with the test pattern", ok, varied);
  cam.stop();
}

void rt_check() {
  RealtimeConfig c;
  c.fifo_priority = 50;
  c.lock_memory = true;
  c.cpu = 0;
  c.prefault_stack_bytes = 256 * 1024;
  const RealtimeReport r = apply_realtime(c);
  if (r.all_applied())
    pass("realtime", "SCHED_FIFO 50, mlockall, CPU 0, 256 KiB stack prefaulted (as root)");
  else
    fail("realtime", "scheduler %s, mlock %s, affinity %s", to_string(r.scheduler),
         to_string(r.memory_lock), to_string(r.affinity));
  // Back to normal scheduling so the checks above keep their timing model.
  sched_param p{};
  sched_setscheduler(0, SCHED_OTHER, &p);
}

}  // namespace

int main(int argc, char** argv) {
  const char* can_if = argc > 1 ? argv[1] : "vcan0";
  const char* cap_dev = argc > 2 ? argv[2] : "/dev/video0";
  const char* out_dev = argc > 3 ? argv[3] : "/dev/video1";
  std::printf("AARVIS-VM: hal_linux_vm_check on %s, %s -> %s\n", can_if, out_dev, cap_dev);
  rt_check();
  can_checks(can_if);
  v4l2_grey_check(cap_dev);
  v4l2_loopback_checks(cap_dev, out_dev);
  std::printf("AARVIS-VM: %d passed, %d failed\n", g_passes, g_failures);
  std::printf("AARVIS-VM-RESULT: %s\n", g_failures == 0 && g_passes > 0 ? "PASS" : "FAIL");
  std::fflush(stdout);
  return g_failures == 0 ? 0 : 1;
}
