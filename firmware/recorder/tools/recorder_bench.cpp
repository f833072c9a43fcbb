// recorder_bench: figures of the flight recorder on this machine and disk
// (a benchmark that prints, not a test; README.md "Figures").
//   recorder_bench DIR [--slots N]
// 1. bytes per second at 640x480, 60 Hz, in each mode (records of a
//    tracked cycle: a 100 x 100 px ROI, decimation 4);
// 2. the writer's sustained rate on DIR (MiB/s, full mode, as fast as it goes);
// 3. the longest writer stall the ring absorbs without a drop: the loop
//    produces a cycle every 16.667 ms in real time, the writer is paused for
//    T (a disk that does not answer), T = 50 ms, 100 ms, ... until a record
//    is dropped.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "aarvis/recorder/recorder.hpp"

using namespace aarvis;
namespace fs = std::filesystem;

namespace {
constexpr int kW = 640;
constexpr int kH = 480;
constexpr std::int64_t kPeriodNs = 16'666'667;

class BenchClock final : public hal::Clock {
 public:
  std::int64_t now_ns() const noexcept override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  void sleep_until(std::int64_t t) noexcept override {
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(t)));
  }
};
class BenchCamera final : public hal::Camera {
 public:
  hal::CameraStatus start() noexcept override { return hal::CameraStatus::Ok; }
  void stop() noexcept override {}
  hal::CameraStatus acquire_latest(hal::Frame& f, std::int64_t) noexcept override {
    f.luma = px;
    f.width = kW;
    f.height = kH;
    f.stride_bytes = kW;
    f.pixel_step = 1;
    f.sequence = ++seq;
    return hal::CameraStatus::Ok;
  }
  void release(const hal::Frame&) noexcept override {}
  hal::CameraCounters counters() const noexcept override { return {}; }
  std::uint8_t px[kW * kH] = {};
  std::uint32_t seq = 0;
};
class BenchCan final : public hal::CanBus {
 public:
  hal::CanTxResult send(const hal::CanFrame&) noexcept override { return hal::CanTxResult::Sent; }
  bool receive(hal::CanFrame&) noexcept override { return false; }
  hal::CanStatus status() const noexcept override { return {}; }
};
class BenchHealth final : public hal::Health {
 public:
  void kick_watchdog() noexcept override {}
  void set_healthy(bool) noexcept override {}
};

struct Rig {
  BenchClock clock;
  BenchCamera camera;
  BenchCan can;
  BenchHealth health;
  tracker::RoiF roi{270, 190, 100, 100};
  recorder::Recorder rec;
  std::optional<hal::Board> board;  // the taps, once open

  bool open(const std::string& dir, recorder::Mode mode, int slots) {
    fs::remove_all(dir);
    recorder::RecorderConfig c;
    c.enabled = true;
    (void)std::snprintf(c.dir, sizeof c.dir, "%s", dir.c_str());
    c.mode = mode;
    c.ring_slots = slots;
    c.segment_mb = 256;
    c.total_mb = 4096;
    recorder::RunInfo info;
    info.build_id = "recorder_bench";
    info.width = kW;
    info.height = kH;
    io::ErrorText e;
    if (!rec.open(c, info, e)) {
      (void)std::fprintf(stderr, "recorder_bench: %s\n", e.c_str());
      return false;
    }
    rec.set_roi_source(&roi);
    board.emplace(rec.tap(hal::Board{clock, camera, can, health}));
    return true;
  }
  void cycle(std::uint64_t k) {
    rec.begin_cycle();
    for (int i = 0; i < 8; ++i) (void)board->clock.now_ns();  // the executive reads ~8 times
    hal::Frame f;
    (void)board->camera.acquire_latest(f, 0);
    board->camera.release(f);
    hal::CanFrame cf;
    cf.dlc = 8;
    for (int i = 0; i < 6; ++i) (void)board->can.send(cf);
    executive::CycleRecord r;
    r.index = k;
    rec.end_cycle(r, 0);
  }
};

std::uint64_t folder_bytes(const std::string& dir) {
  std::uint64_t n = 0;
  // cppcheck-suppress useStlAlgorithm
  for (const auto& e : fs::directory_iterator(dir)) n += fs::file_size(e.path());
  return n;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    (void)std::fprintf(stderr, "usage: recorder_bench DIR [--slots N]\n");
    return 2;
  }
  const std::string base = argv[1];
  int slots = 32;
  if (argc == 4 && std::strcmp(argv[2], "--slots") == 0) {
    slots = static_cast<int>(std::strtol(argv[3], nullptr, 10));
  }

  // 1. Bytes per second in each mode (600 records, as fast as the ring allows).
  (void)std::printf("recorder_bench: 640x480 Y8, 60 Hz; ring %d slots\n", slots);
  for (const recorder::Mode mode : {recorder::Mode::Full, recorder::Mode::Roi}) {
    Rig rig;
    const std::string dir = base + "/bytes-" + recorder::to_string(mode);
    if (!rig.open(dir, mode, 1024)) return 1;
    for (std::uint64_t k = 1; k <= 600; ++k) rig.cycle(k);
    rig.rec.close();
    const double per_cycle = static_cast<double>(folder_bytes(dir)) / 600.0;
    (void)std::printf("  %-4s: %8.0f bytes a cycle, %6.2f MB/s at 60 Hz (%.1f GB an hour); slot %zu bytes\n",
                recorder::to_string(mode), per_cycle, per_cycle * 60.0 / 1e6,
                per_cycle * 60.0 * 3600.0 / 1e9, rig.rec.slot_bytes());
  }

  // 2. The writer's sustained rate on this disk.
  {
    Rig rig;
    const std::string dir = base + "/rate";
    if (!rig.open(dir, recorder::Mode::Full, 1024)) return 1;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t k = 1; k <= 1000; ++k) rig.cycle(k);
    rig.rec.close();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    (void)std::printf("  writer: %u records (%.0f MiB) in %.2f s: %.0f MiB/s (%.0fx what 60 Hz full needs)\n",
                rig.rec.counters().written, static_cast<double>(folder_bytes(dir)) / 1048576.0, s,
                static_cast<double>(folder_bytes(dir)) / 1048576.0 / s,
                static_cast<double>(folder_bytes(dir)) / s / (60.0 * 309000.0));
  }

  // 3. The longest stall absorbed without a drop, at 60 Hz in real time.
  std::int64_t absorbed_ms = 0;
  for (std::int64_t stall_ms = 50; stall_ms <= 5000; stall_ms += 50) {
    Rig rig;
    const std::string dir = base + "/stall";
    if (!rig.open(dir, recorder::Mode::Full, slots)) return 1;
    std::int64_t t = rig.clock.now_ns();
    std::uint64_t k = 0;
    auto run_for = [&](std::int64_t ms) {
      const std::int64_t end = t + ms * 1'000'000;
      while (t < end) {
        t += kPeriodNs;
        rig.clock.sleep_until(t);
        rig.cycle(++k);
      }
    };
    run_for(200);  // settle
    rig.rec.pause_writer(true);
    run_for(stall_ms);
    rig.rec.pause_writer(false);
    run_for(300);
    rig.rec.close();
    const std::uint32_t dropped = rig.rec.dropped();
    if (dropped > 0) {
      (void)std::printf("  stall: %lld ms dropped %u records; %lld ms was absorbed without a drop "
                  "(ring %d slots = %.0f ms of cycles)\n",
                  static_cast<long long>(stall_ms), dropped, static_cast<long long>(absorbed_ms),
                  slots, slots * 16.667);
      break;
    }
    absorbed_ms = stall_ms;
  }
  fs::remove_all(base + "/stall");
  fs::remove_all(base + "/rate");
  return 0;
}
