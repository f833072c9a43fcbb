#include "aarvis/bsp/arm64_mc_board.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "aarvis/hal/strings.hpp"

namespace aarvis::bsp {

namespace {
const char* step_text(hal::lnx::RtStep s) noexcept { return hal::lnx::to_string(s); }
}  // namespace

bool Arm64McBoard::prepare(const app::Options& options, io::ErrorText& error) noexcept {
  if (options.scenario != nullptr || options.lockstep || options.can_in != nullptr) {
    error.set("--board arm64-mc takes no --scenario, --lockstep or --can-in (real devices)");
    return false;
  }
  return true;
}

bool Arm64McBoard::open(const app::Options& options, const config::Config& c,
                        io::ErrorText& error) noexcept {
  const bool realtime = options.realtime_priority;
  config_ = &c;
  const config::BoardConfig& b = c.board_hw;
  if (!b.linux_board) {
    error.set("%s: board.name is \"%s\": the arm64-mc board needs its [board] keys", c.file,
              c.board);
    return false;
  }
  // A backend this build cannot provide is a configuration error: say so
  // before touching any device.
  if (b.camera_backend == config::CameraBackend::Libcamera && libcamera_ == nullptr) {
    error.set(
        "camera_backend libcamera: this build has no libcamera support (board."
        "camera_backend in %s; build the libcamera variant, AARVIS_WITH_LIBCAMERA=ON, or "
        "use \"v4l2\")",
        c.file);
    return false;
  }
  // Real time first, so the memory the drivers map is locked as it comes.
  realtime_ = realtime;
  if (realtime) {
    hal::lnx::RealtimeConfig rc;
    rc.fifo_priority = b.rt_fifo_priority;
    rc.lock_memory = b.rt_lock_memory;
    rc.cpu = b.rt_cpu;
    rc.prefault_stack_bytes = static_cast<std::size_t>(b.rt_prefault_stack_kib) * 1024U;
    rt_ = hal::lnx::apply_realtime(rc, true);
  }
  if (!open_can(c, error)) return false;
  if (!open_camera(c, error)) return false;
  // The systemd watchdog, if systemd started us with one (else a no-op).
  (void)health_.init();
  return true;
}

bool Arm64McBoard::open_can(const config::Config& c, io::ErrorText& error) noexcept {
  const config::BoardConfig& b = c.board_hw;
  hal::lnx::SocketCanConfig sc;
  const int n = std::snprintf(sc.interface, sizeof sc.interface, "%s", c.can.interface);
  if (n <= 0 || static_cast<std::size_t>(n) >= sizeof sc.interface) {
    error.set("%s: 'can.interface' = \"%s\" is longer than %zu characters (IFNAMSIZ)", c.file,
              c.can.interface, sizeof sc.interface - 1);
    return false;
  }
  for (int i = 0; i < b.can_rx_id_count && i < config::kMaxCanRxIds; ++i) {
    sc.rx_ids[i] = b.can_rx_ids[i];
  }
  sc.rx_id_count = static_cast<std::size_t>(b.can_rx_id_count);
  sc.error_frames = b.can_error_frames;
  sc.sndbuf_bytes = b.can_sndbuf_bytes;
  can_.emplace(sc);
  const hal::lnx::CanOpenStatus st = can_->open();
  if (st == hal::lnx::CanOpenStatus::Ok) return true;
  const int err = can_->counters().last_errno;
  switch (st) {
    case hal::lnx::CanOpenStatus::NoSocketCan:
      error.set(
          "CAN: socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: %s (no can/can-raw kernel "
          "modules? modprobe can-raw)",
          std::strerror(err));
      break;
    case hal::lnx::CanOpenStatus::NoInterface:
      error.set(
          "CAN: no interface '%s' (can.interface in %s): ip link show; docs/target.md sets "
          "up can0",
          c.can.interface, c.file);
      break;
    default:
      error.set("CAN: %s on '%s': %s", hal::lnx::to_string(st), c.can.interface,
                std::strerror(err));
      break;
  }
  return false;
}

bool Arm64McBoard::open_camera(const config::Config& c, io::ErrorText& error) noexcept {
  const config::BoardConfig& b = c.board_hw;
  if (b.camera_backend == config::CameraBackend::Libcamera) {
    camera_ = libcamera_(libcamera_storage_, c, error);  // present: checked in open()
    return camera_ != nullptr;
  }
  hal::lnx::V4l2Config vc;
  const int n = std::snprintf(vc.device, sizeof vc.device, "%s", c.camera.device);
  if (n <= 0 || static_cast<std::size_t>(n) >= sizeof vc.device) {
    error.set("%s: 'camera.device' = \"%s\" is longer than %zu characters", c.file, c.camera.device,
              sizeof vc.device - 1);
    return false;
  }
  vc.format = b.camera_format == config::CameraFormat::Yuyv ? hal::PixelFormat::Yuyv
                                                            : hal::PixelFormat::Grey8;
  vc.width = c.camera.width;
  vc.height = c.camera.height;
  vc.fps = static_cast<int>(std::lround(c.camera.frame_rate_hz));
  vc.buffer_count = b.camera_buffers;
  vc.input = b.camera_input;
  vc.reopen_period_ns = b.camera_reopen_ns;
  v4l2_.emplace(vc);
  const hal::CameraStatus st = v4l2_->start();
  const hal::lnx::V4l2Extra x = v4l2_->extra();
  v4l2_->stop();
  if (st != hal::CameraStatus::Ok) {
    const char* hint = "";
    if (x.failed_step == hal::lnx::V4l2Step::Open) {
      hint = " (camera.device: v4l2-ctl --list-devices)";
    } else if (st == hal::CameraStatus::WrongFormat) {
      hint = " (camera.width/height, board.camera_format: v4l2-ctl --list-formats-ext)";
    } else if (x.failed_step == hal::lnx::V4l2Step::SetInput) {
      hint = " (board.camera_input: v4l2-ctl --list-inputs)";
    }
    error.set("camera %s: %s at step %s: %s%s", c.camera.device, hal::to_string(st),
              hal::lnx::to_string(x.failed_step), std::strerror(x.failed_errno), hint);
    return false;
  }
  camera_ = &*v4l2_;
  return true;
}

void Arm64McBoard::plan_run(const app::Options& options, const config::Config& /*config*/,
                            std::int64_t& max_cycles, std::int64_t& run_ns) const noexcept {
  max_cycles = INT64_MAX;
  run_ns = static_cast<std::int64_t>(std::llround(options.duration_s * 1e9));
}

void Arm64McBoard::describe(const app::Options& options,
                            const app::InitFacts& facts) const noexcept {
  const config::Config& c = facts.config;
  const config::BoardConfig& b = c.board_hw;
  std::printf("  camera %s %s: %s %dx%d at %.0f Hz, %d buffers, input %d\n",
              config::to_string(b.camera_backend), c.camera.device,
              config::to_string(b.camera_format), c.camera.width, c.camera.height,
              c.camera.frame_rate_hz, b.camera_buffers, b.camera_input);
  if (v4l2_) {
    const hal::lnx::V4l2Extra x = v4l2_->extra();
    std::printf("  V4L2: frame interval %d/%d s, %d buffers granted\n", x.frame_interval_num,
                x.frame_interval_den, x.buffers);
  }
  std::printf("  SocketCAN %s (bitrate %lld set by the system), RX IDs", c.can.interface,
              static_cast<long long>(b.can_bitrate));
  bool hears_sync = false;  // TIME_SYNC (base + 12) is optional: the FC may not sync
  for (int i = 0; i < b.can_rx_id_count; ++i) {
    std::printf(" 0x%03X", b.can_rx_ids[i]);
    hears_sync = hears_sync || b.can_rx_ids[i] == c.can.base_id + 12U;
  }
  std::printf(", error frames %s\n", b.can_error_frames ? "on" : "off");
  if (!hears_sync) {
    std::printf("  time sync: TIME_SYNC 0x%03X is not in can_rx_ids: DROGUE_TIME stays on "
                "aarvis's clock (docs/icd.md)\n",
                c.can.base_id + 12U);
  }
  if (!realtime_) {
    std::printf("  real time: off (--no-rt)\n");
  } else {
    std::printf("  real time: SCHED_FIFO %d %s, mlockall %s, CPU %d %s, stack prefault %d KiB %s\n",
                b.rt_fifo_priority, step_text(rt_.scheduler), step_text(rt_.memory_lock), b.rt_cpu,
                step_text(rt_.affinity), b.rt_prefault_stack_kib, step_text(rt_.stack_prefault));
  }
  if (!health_.enabled()) {
    std::printf("  watchdog: none (%s: the executive's kicks are no-ops)\n",
                hal::lnx::to_string(health_.init_status()));
  } else if (health_.watchdog_period_ns() <= 0) {
    std::printf("  watchdog: systemd notify socket, no WatchdogSec for this process\n");
  } else {
    // Kicks come once per completed cycle; systemd advises kicking within
    // half the period, so a period under two loop periods fires on one slip.
    const std::int64_t wd = health_.watchdog_period_ns();
    std::printf("  watchdog: systemd (sd_notify), WatchdogSec %.3f s%s\n",
                static_cast<double>(wd) * 1e-9,
                wd < 2 * c.loop.period_ns ? " -- warning: under two loop periods" : "");
  }
  std::printf("  %d templates; pose %s; %s\n", facts.templates, config::to_string(c.pose.estimator),
              options.duration_s > 0.0 ? "runs for --duration" : "runs until SIGINT/SIGTERM");
}

void Arm64McBoard::ready() noexcept {
  if (!health_.notify_ready()) return;
  (void)health_.notify_status("started: the first status line comes after one second");
}

void Arm64McBoard::after_cycle(const executive::CycleRecord& record) noexcept {
  if (!health_.enabled()) return;  // not under systemd: nothing to format
  const char* line = status_.after_cycle(
      record, can_->status().state,
      recorder_ != nullptr ? static_cast<std::int64_t>(recorder_->dropped()) : -1,
      recorder::to_string(recorder_ != nullptr ? recorder_->state()
                                               : recorder::RecorderState::Disabled));
  if (line != nullptr) (void)health_.notify_status(line);
}

void Arm64McBoard::print_summary(const app::Options& /*options*/) const noexcept {
  const hal::lnx::SystemdHealthCounters h = health_.counters();
  std::printf("watchdog: kicks %u, sent %u, status sent %u (truncated %u), send failures %u%s%s\n",
              h.kicks, h.kicks_sent, h.status_sent, h.status_truncated, h.send_failures,
              h.last_errno != 0 ? ", last: " : "",
              h.last_errno != 0 ? std::strerror(h.last_errno) : "");
  if (camera_ != nullptr) {
    const hal::CameraCounters cc = camera_->counters();
    std::printf(
        "camera: frames %u, dropped %u, stale skipped %u, timeouts %u, errors %u, reopen "
        "attempts %u\n",
        cc.frames, cc.dropped, cc.stale_skipped, cc.timeouts, cc.errors, cc.reopen_attempts);
  }
  if (v4l2_) {
    const hal::lnx::V4l2Extra x = v4l2_->extra();
    std::printf(
        "V4L2: restarts %u, device lost %u, format changes %u, dequeue errors %u, buffer "
        "errors %u, restamped %u\n",
        x.restarts, x.device_lost_events, x.format_changes, x.dequeue_errors, x.buffer_errors,
        x.restamped);
  }
  if (can_) {
    const hal::CanStatus s = can_->status();
    const hal::lnx::SocketCanCounters k = can_->counters();
    std::printf(
        "SocketCAN %s: tx %u, tx dropped %u, rx %u, error frames %u, state %s; link down "
        "errors %u, reopen attempts %u, tx errors %u, rx errors %u, link %s\n",
        config_->can.interface, s.tx_frames, s.tx_dropped, s.rx_frames, s.error_frames,
        hal::to_string(s.state), k.link_down_errors, k.reopen_attempts, k.tx_errors, k.rx_errors,
        k.link_up ? "up" : "down");
  }
}

}  // namespace aarvis::bsp
