// In-guest check of the libcamera backend (tests/vm/libcamera_vm_test.sh):
// LibcameraCamera, used through the hal::Camera interface, captures from
// vimc through Debian's real libcamera 0.0.3 in a 60 Hz loop paced by
// clock_nanosleep(TIMER_ABSTIME). Prints one "AARVIS-VM: PASS|FAIL <check>"
// line per check and "AARVIS-VM-RESULT: PASS|FAIL". vimc's pattern is not a
// drogue: capture, sequence accounting, timing, errors, allocation and
// stop/restart are checked, not tracking.
//   libcamera_vm_check [seconds] [camera-id-part] [width] [height] [RGB888|BGR888|R8|YUYV]
#include <time.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/linux/libcamera_camera.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"
#include "alloc_guard.hpp"

using namespace aarvis::hal;
using namespace aarvis::hal::lnx;

namespace {

int g_fail = 0;
void report(bool ok, const char* check, const char* detail) {
  std::printf("AARVIS-VM: %s %s: %s\n", ok ? "PASS" : "FAIL", check, detail);
  std::fflush(stdout);
  if (!ok) {
    ++g_fail;
  }
}

constexpr std::int64_t kPeriodNs = 16'666'667;  // 60 Hz
constexpr std::int64_t kTimeoutNs = 8'000'000;  // inside the cycle budget
constexpr int kMaxCycles = 60 * 60;

struct Sample {
  std::int64_t exposure_ns;
  std::int64_t acquired_ns;
  std::uint32_t sequence;
};

Sample g_samples[kMaxCycles];
std::int64_t g_call_ns[kMaxCycles];
std::int64_t g_late_ns[kMaxCycles];
CameraStatus g_status[kMaxCycles];

void sleep_until(std::int64_t t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
  }
}

LibcameraFormat parse_format(const char* s) {
  if (std::strcmp(s, "RGB888") == 0) return LibcameraFormat::Rgb888;
  if (std::strcmp(s, "R8") == 0) return LibcameraFormat::R8;
  if (std::strcmp(s, "YUYV") == 0) return LibcameraFormat::Yuyv;
  return LibcameraFormat::Bgr888;
}

std::int64_t median(std::int64_t* v, int n) {
  if (n <= 0) return 0;
  std::sort(v, v + n);
  return v[n / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const int seconds = argc > 1 ? std::atoi(argv[1]) : 5;
  LibcameraConfig cfg;
  std::strncpy(cfg.camera_id, argc > 2 ? argv[2] : "Sensor B", sizeof cfg.camera_id - 1);
  cfg.width = argc > 3 ? std::atoi(argv[3]) : 640;
  cfg.height = argc > 4 ? std::atoi(argv[4]) : 480;
  cfg.format = parse_format(argc > 5 ? argv[5] : "BGR888");
  cfg.allow_size_adjust = true;  // vimc: width and height multiples of 6 (640 -> 636)
  cfg.buffer_count = 4;
  cfg.fps = 60;
  cfg.stall_ns = 2'000'000'000;  // emulated vimc is slow (7-8 fps on a loaded machine)
  char line[256];

  LibcameraCamera driver(cfg);
  Camera& cam = driver;  // the loop sees only the HAL interface
  const std::int64_t t_start0 = monotonic_now_ns();
  CameraStatus s = cam.start();
  const std::int64_t start_ms = (monotonic_now_ns() - t_start0) / 1'000'000;
  LibcameraExtra x = driver.extra();
  std::snprintf(line, sizeof line,
                "status %d step '%s' errno %d camera '%s' %dx%d %s stride %d "
                "buffers %d adjusted %d fps-set %d, start %lld ms",
                static_cast<int>(s), to_string(x.failed_step), x.failed_errno, x.camera_id, x.width,
                x.height, to_string(cfg.format), x.stride, x.buffers, x.size_adjusted ? 1 : 0,
                x.frame_rate_set ? 1 : 0, static_cast<long long>(start_ms));
  report(s == CameraStatus::Ok, "libcamera_start", line);
  if (s != CameraStatus::Ok) {
    std::printf("AARVIS-VM-RESULT: FAIL\n");
    return 1;
  }

  // --- the 60 Hz loop: no printing, no allocation ---
  const int cycles = std::min(kMaxCycles, seconds * 60);
  int n_ok = 0;
  int n_timeout = 0;
  int n_other = 0;
  bool increasing = true;
  std::uint32_t prev_seq = 0;
  std::uint64_t gaps = 0;
  CameraCounters first{};
  CameraCounters last{};
  LibcameraExtra first_x{};
  LibcameraExtra last_x{};
  std::uint8_t lmin = 255;
  std::uint8_t lmax = 0;
  bool frame_ok = true;
  std::size_t loop_allocs = 0;
  const std::int64_t t0 = monotonic_now_ns() + kPeriodNs;
  {
    aarvis::test::AllocGuard guard;
    for (int k = 0; k < cycles; ++k) {
      const std::int64_t due = t0 + k * kPeriodNs;
      sleep_until(due);
      const std::int64_t woke = monotonic_now_ns();
      g_late_ns[k] = woke - due;
      Frame f;
      s = cam.acquire_latest(f, kTimeoutNs);
      const std::int64_t done = monotonic_now_ns();
      g_call_ns[k] = done - woke;
      g_status[k] = s;
      if (s == CameraStatus::Ok) {
        if (n_ok > 0) {
          increasing = increasing && f.sequence > prev_seq;
          gaps += f.sequence - prev_seq - 1U;
        }
        frame_ok = frame_ok && f.luma != nullptr && f.width == x.width && f.height == x.height;
        if (frame_ok) {
          for (int y = 0; y < f.height; y += 37) {
            for (int xx = 0; xx < f.width; xx += 29) {
              const std::uint8_t v = luma_at(f, xx, y);
              lmin = std::min(lmin, v);
              lmax = std::max(lmax, v);
            }
          }
        }
        g_samples[n_ok] = Sample{f.exposure_ns, done, f.sequence};
        prev_seq = f.sequence;
        cam.release(f);
        last = cam.counters();
        last_x = driver.extra();
        if (n_ok == 0) {
          first = last;
          first_x = last_x;
        }
        ++n_ok;
      } else if (s == CameraStatus::Timeout) {
        ++n_timeout;
      } else {
        ++n_other;
      }
    }
    loop_allocs = guard.allocations();
  }
  const double wall_s = static_cast<double>(monotonic_now_ns() - t0) / 1e9;

  // Capture.
  std::snprintf(line, sizeof line, "%d cycles: %d frames, %d no-new-frame, %d other; luma %u..%u",
                cycles, n_ok, n_timeout, n_other, lmin, lmax);
  report(n_ok >= 3 * seconds && n_other == 0 && frame_ok && lmax > lmin, "libcamera_capture", line);

  // Sequence accounting: handed frames strictly increase; every gap between
  // them is a frame libcamera completed that the loop skipped as stale, a
  // failed request, or a driver drop.
  const std::uint64_t accounted =
      static_cast<std::uint64_t>(last.stale_skipped - first.stale_skipped) +
      (last.dropped - first.dropped) + (last_x.handoff.failed - first_x.handoff.failed);
  std::snprintf(line, sizeof line,
                "sequences %u..%u increasing %d, gaps %llu = stale %u + dropped %u + failed %u",
                g_samples[0].sequence, prev_seq, increasing ? 1 : 0,
                static_cast<unsigned long long>(gaps), last.stale_skipped - first.stale_skipped,
                last.dropped - first.dropped, last_x.handoff.failed - first_x.handoff.failed);
  report(n_ok > 1 && increasing && gaps == accounted, "libcamera_sequence", line);

  // Timing: driver timestamps on CLOCK_MONOTONIC (recent when acquired),
  // the frame period from the stamps agrees with the frames counted per
  // wall-clock second, and the newest-frame policy keeps the age short.
  bool stamps_ok = n_ok > 1;
  std::int64_t ages[kMaxCycles];
  for (int i = 0; i < n_ok; ++i) {
    ages[i] = g_samples[i].acquired_ns - g_samples[i].exposure_ns;
    stamps_ok = stamps_ok && ages[i] >= 0 && ages[i] < 1'000'000'000 &&
                (i == 0 || g_samples[i].exposure_ns > g_samples[i - 1].exposure_ns);
  }
  const Sample& a = g_samples[0];
  const Sample& b = g_samples[n_ok > 0 ? n_ok - 1 : 0];
  const double period_ms = b.sequence > a.sequence
                               ? static_cast<double>(b.exposure_ns - a.exposure_ns) / 1e6 /
                                     static_cast<double>(b.sequence - a.sequence)
                               : 0.0;
  const double fps_stamps = period_ms > 0.0 ? 1000.0 / period_ms : 0.0;
  const double fps_count = static_cast<double>(b.sequence - a.sequence) / wall_s;
  const std::int64_t age_med = median(ages, n_ok);
  const std::int64_t age_max = n_ok > 0 ? ages[n_ok - 1] : 0;  // sorted by median()
  std::snprintf(line, sizeof line,
                "frame period %.2f ms (%.1f fps from stamps, %.1f fps counted), age median %.1f ms "
                "max %.1f ms",
                period_ms, fps_stamps, fps_count, static_cast<double>(age_med) / 1e6,
                static_cast<double>(age_max) / 1e6);
  const bool rates_agree = fps_stamps > 0.0 && fps_count > 0.0 && fps_stamps / fps_count < 1.25 &&
                           fps_count / fps_stamps < 1.25;
  report(stamps_ok && rates_agree && age_med < 250'000'000, "libcamera_timing", line);

  // The loop's own timing. A call that finds no new frame returns after
  // its timeout: such calls exist, and their median is at least the budget
  // and well below half a frame period (a call that blocked until the next
  // frame would sit near the period). The maximum and the wake-up lateness
  // are reported, not asserted: under software emulation on a loaded build
  // machine the guest's vCPU is not always scheduled (see docs/target.md).
  std::int64_t wait_ns[kMaxCycles];
  std::int64_t frame_call_ns[kMaxCycles];
  int n_wait = 0;
  int n_frame_call = 0;
  std::int64_t call_max = 0;
  std::int64_t late_ns[kMaxCycles];
  int late_over_period = 0;
  for (int k = 0; k < cycles; ++k) {
    call_max = std::max(call_max, g_call_ns[k]);
    late_ns[k] = g_late_ns[k];
    late_over_period += g_late_ns[k] > kPeriodNs ? 1 : 0;
    if (g_status[k] == CameraStatus::Timeout) {
      wait_ns[n_wait++] = g_call_ns[k];
    } else if (g_status[k] == CameraStatus::Ok) {
      frame_call_ns[n_frame_call++] = g_call_ns[k];
    }
  }
  const std::int64_t wait_med = median(wait_ns, n_wait);
  const std::int64_t frame_call_med = median(frame_call_ns, n_frame_call);
  const std::int64_t late_med = median(late_ns, cycles);
  const std::int64_t late_max = cycles > 0 ? late_ns[cycles - 1] : 0;
  std::snprintf(line, sizeof line,
                "acquire_latest: no-frame median %.3f ms (timeout %.0f ms), with-frame median "
                "%.3f ms (incl. RGB->luma), max %.3f ms; wake-up late median %.3f ms max %.3f "
                "ms, %d of %d cycles late by > 1 period",
                static_cast<double>(wait_med) / 1e6, static_cast<double>(kTimeoutNs) / 1e6,
                static_cast<double>(frame_call_med) / 1e6, static_cast<double>(call_max) / 1e6,
                static_cast<double>(late_med) / 1e6, static_cast<double>(late_max) / 1e6,
                late_over_period, cycles);
  const auto half_period_ns = static_cast<std::int64_t>(period_ms * 1e6 / 2.0);
  report(n_wait > 0 && wait_med >= kTimeoutNs && wait_med < kTimeoutNs + half_period_ns,
         "libcamera_loop_bounded", line);

  // Errors.
  x = driver.extra();
  const CameraCounters c = cam.counters();
  std::snprintf(line, sizeof line,
                "errors %u failed %u requeue errors %u ring full %u bad release %u disconnects %u "
                "(frames %u dropped %u stale %u timeouts %u)",
                c.errors, x.failed_requests, x.requeue_errors, x.handoff.ring_full,
                x.handoff.bad_release, x.disconnects, c.frames, c.dropped, c.stale_skipped,
                c.timeouts);
  report(c.errors == 0 && x.failed_requests == 0 && x.requeue_errors == 0 &&
             x.handoff.ring_full == 0 && x.handoff.bad_release == 0 && x.disconnects == 0 &&
             c.frames == static_cast<std::uint32_t>(n_ok) &&
             c.timeouts == static_cast<std::uint32_t>(n_timeout),
         "libcamera_errors", line);

  // No allocation on the loop thread (interposed malloc/new, counted per
  // thread: libcamera's own threads do allocate).
  std::snprintf(line, sizeof line, "%zu allocations on the loop thread in %d cycles", loop_allocs,
                cycles);
  report(loop_allocs == 0, "libcamera_no_alloc", line);

  // Newest wins: do not ask for 300 ms (all buffers complete), then one call
  // returns the newest and gives the older ones back.
  {
    Frame f;
    const std::uint32_t stale0 = cam.counters().stale_skipped;
    sleep_until(monotonic_now_ns() + 300'000'000);
    s = cam.acquire_latest(f, kTimeoutNs);
    const std::uint32_t seq1 = f.sequence;
    const std::uint32_t stale1 = cam.counters().stale_skipped;
    if (s == CameraStatus::Ok) cam.release(f);
    // Right after: nothing newer yet (a 0.1 ms budget) -> Timeout, or the
    // next frame, never an older one.
    const std::uint32_t to0 = cam.counters().timeouts;
    Frame g;
    const CameraStatus s2 = cam.acquire_latest(g, 100'000);
    const bool not_older = s2 == CameraStatus::Timeout
                               ? cam.counters().timeouts == to0 + 1
                               : (s2 == CameraStatus::Ok && g.sequence > seq1);
    if (s2 == CameraStatus::Ok) cam.release(g);
    std::snprintf(line, sizeof line, "after 300 ms: status %d seq %u, stale skipped +%u; next: %d",
                  static_cast<int>(s), seq1, stale1 - stale0, static_cast<int>(s2));
    report(s == CameraStatus::Ok && stale1 - stale0 >= 1 && not_older, "libcamera_drain_latest",
           line);
  }

  // Clean stop, NotStarted afterwards, and a second start works.
  {
    const std::int64_t t_stop = monotonic_now_ns();
    cam.stop();
    const double stop_ms = static_cast<double>(monotonic_now_ns() - t_stop) / 1e6;
    Frame f;
    const CameraStatus after = cam.acquire_latest(f, 1'000'000);
    std::snprintf(line, sizeof line, "stop %.1f ms, then acquire -> %d", stop_ms,
                  static_cast<int>(after));
    report(after == CameraStatus::NotStarted && !driver.streaming(), "libcamera_stop", line);
    const CameraStatus again = cam.start();
    int got = 0;
    bool restart_increasing = true;
    std::uint32_t restart_prev = 0;
    const std::uint32_t frames0 = cam.counters().frames;
    // 3 s of monotonic time (bounded: 600 calls), whatever the guest's speed.
    const std::int64_t until = monotonic_now_ns() + 3'000'000'000;
    for (int k = 0; k < 600 && again == CameraStatus::Ok && monotonic_now_ns() < until; ++k) {
      Frame g;
      if (cam.acquire_latest(g, kPeriodNs) == CameraStatus::Ok) {
        restart_increasing = restart_increasing && (got == 0 || g.sequence > restart_prev);
        restart_prev = g.sequence;
        ++got;
        cam.release(g);
      }
    }
    cam.stop();
    std::snprintf(line, sizeof line, "restart %d, %d frames in 3 s (counter +%u), increasing %d",
                  static_cast<int>(again), got, cam.counters().frames - frames0,
                  restart_increasing ? 1 : 0);
    report(again == CameraStatus::Ok && got >= 3 && restart_increasing, "libcamera_restart", line);
  }

  // Device lost mid-run (last, it ends the process): unbind vimc while
  // streaming. The loop keeps its cycles: every call returns within its
  // budget with a status, never Ok once the device is gone, and DeviceLost
  // once nothing has completed for stall_ns (2 s here). Without udevd libcamera
  // gets no remove event (no `disconnected`), and libcamera 0.0.3 aborts in
  // Camera::stop()
  // (FATAL "data->queuedRequests_.empty()" in PipelineHandler::stop: the
  // dead video node cannot return its buffers). So this phase does not stop
  // the camera: it reports and exits (see docs/target.md).
  if (std::getenv("AARVIS_VIMC_UNBIND") != nullptr) {
    const CameraStatus st = cam.start();
    int before = 0;
    for (int k = 0; k < 60 && st == CameraStatus::Ok; ++k) {
      Frame g;
      if (cam.acquire_latest(g, kPeriodNs) == CameraStatus::Ok) {
        ++before;
        cam.release(g);
      }
    }
    std::FILE* u = std::fopen(std::getenv("AARVIS_VIMC_UNBIND"), "w");
    const bool unbound = u != nullptr && std::fputs("vimc.0", u) >= 0 && std::fclose(u) == 0;
    int ok_after = 0;
    int other_after = 0;
    std::int64_t worst = 0;
    // Frames already completed before the unbind may still come out first.
    for (int k = 0; k < 180; ++k) {
      Frame g;
      const std::int64_t c0 = monotonic_now_ns();
      const CameraStatus got_status = cam.acquire_latest(g, kPeriodNs);
      worst = std::max(worst, monotonic_now_ns() - c0);
      if (got_status == CameraStatus::Ok) {
        ok_after += k >= 10 ? 1 : 0;
        cam.release(g);
      } else if (got_status != CameraStatus::Timeout) {
        ++other_after;
      }
    }
    std::snprintf(line, sizeof line,
                  "start %d, %d frames before; unbind %d; after: %d frames (from call 10), %d "
                  "DeviceLost/Error, worst call %.1f ms; stalls %u disconnects %u",
                  static_cast<int>(st), before, unbound ? 1 : 0, ok_after, other_after,
                  static_cast<double>(worst) / 1e6, driver.extra().stalls,
                  driver.extra().disconnects);
    report(st == CameraStatus::Ok && before > 0 && unbound && ok_after == 0 && other_after > 0 &&
               driver.extra().stalls == 1 && worst < 1'000'000'000,
           "libcamera_device_lost", line);
    std::printf("AARVIS-VM-RESULT: %s\n", g_fail == 0 ? "PASS" : "FAIL");
    std::fflush(stdout);
    std::_Exit(g_fail == 0 ? 0 : 1);  // no stop(): see above
  }

  std::printf("AARVIS-VM-RESULT: %s\n", g_fail == 0 ? "PASS" : "FAIL");
  return g_fail == 0 ? 0 : 1;
}
