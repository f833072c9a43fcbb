#include "aarvis/hal/sim/scenario_camera.hpp"

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "aarvis/io/pgm.hpp"

namespace aarvis::hal::sim {

namespace {
constexpr int kRing = 32;  // ~0.5 s of read-ahead at 60 Hz absorbs file-system stalls
constexpr std::uint32_t kMaxFrames = 10'000'000;

std::string frame_path(const std::string& dir, std::uint32_t k) {
  char name[32];
  (void)std::snprintf(name, sizeof name, "/frames/%06u.pgm", k);
  return dir + name;
}

// The frame number a name in frames/ stands for ("000042.pgm" -> 42): only
// names frame_path() writes count.
bool frame_number(const char* name, std::uint32_t& k) {
  const std::size_t len = std::strlen(name);
  if (len < 10 || len > 14 || std::strcmp(name + len - 4, ".pgm") != 0) return false;
  std::uint64_t v = 0;
  for (std::size_t i = 0; i + 4 < len; ++i) {
    if (name[i] < '0' || name[i] > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(name[i] - '0');
  }
  if (v >= kMaxFrames) return false;
  char canonical[32];
  (void)std::snprintf(canonical, sizeof canonical, "%06u.pgm", static_cast<unsigned>(v));
  if (std::strcmp(canonical, name) != 0) return false;
  k = static_cast<std::uint32_t>(v);
  return true;
}

// RAII for DIR*.
struct DirCloser {
  void operator()(DIR* d) const { (void)::closedir(d); }
};
}  // namespace

bool check_scenario_frames(const std::string& scenario_dir, int width, int height,
                           std::vector<std::string>& paths, io::ErrorText& error) {
  paths.clear();
  const std::string frames_dir = scenario_dir + "/frames";
  const std::unique_ptr<DIR, DirCloser> d(::opendir(frames_dir.c_str()));
  if (!d) {
    error.set("%s: no frames (expected %s)", scenario_dir.c_str(),
              frame_path(scenario_dir, 0).c_str());
    return false;
  }
  // Every numbered name, whatever it is (a dangling link, a FIFO, a loop):
  // a gap or an unreadable frame must stop the run, not end it early.
  std::vector<std::uint32_t> numbers;
  for (std::uint32_t guard = 0; guard < kMaxFrames + 1024; ++guard) {
    const dirent* e = ::readdir(d.get());
    if (e == nullptr) break;
    std::uint32_t k = 0;
    if (frame_number(e->d_name, k)) numbers.push_back(k);
  }
  if (numbers.empty()) {
    error.set("%s: no frames (expected %s)", scenario_dir.c_str(),
              frame_path(scenario_dir, 0).c_str());
    return false;
  }
  std::sort(numbers.begin(), numbers.end());
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    if (numbers[i] != i) {
      error.set("%s is missing, but %zu frame(s) numbered after it exist (up to %06u.pgm): a "
                "scenario's frames are numbered from 000000 without a gap",
                frame_path(scenario_dir, static_cast<std::uint32_t>(i)).c_str(),
                numbers.size() - i, numbers.back());
      return false;
    }
  }
  for (std::uint32_t k = 0; k < numbers.size(); ++k) {
    std::string p = frame_path(scenario_dir, k);
    io::PgmHeader hd;
    if (io::read_pgm_header(p.c_str(), hd, error) != io::PgmStatus::Ok) return false;
    if (hd.width != width || hd.height != height) {
      error.set("%s: frame is %dx%d, the configuration says %dx%d", p.c_str(), hd.width,
                hd.height, width, height);
      return false;
    }
    paths.push_back(std::move(p));
  }
  return true;
}

struct ScenarioCamera::Impl {
  explicit Impl(hal::Clock& c) : clock(c) {}
  hal::Clock& clock;
  ScenarioCameraConfig config;
  std::string dir;
  std::uint32_t frames = 0;
  double frame_period_ns = 0.0;
  std::int64_t t0 = 0;
  bool started = false;

  struct Slot {
    std::vector<std::uint8_t> pixels;
    std::int64_t index = -1;  // frame loaded into it
    int width = 0;
    int height = 0;
    bool ok = false;
    bool held = false;
  };
  Slot slots[kRing];
  std::vector<std::string> paths;  // built at open(): no allocation while playing

  std::mutex mu;
  std::condition_variable cv;
  std::int64_t want = 0;  // the consumer's frame (the loader stays near it)
  std::int64_t next_load = 0;
  bool quit = false;
  std::thread loader;

  std::int64_t last_given = -1;
  bool done = false;
  CameraFaults faults;
  hal::CameraCounters counters;

  std::int64_t exposure(std::int64_t k) const {
    return t0 + static_cast<std::int64_t>(std::llround(static_cast<double>(k) * frame_period_ns));
  }

  void loader_main() {
    std::unique_lock<std::mutex> lock(mu);
    while (!quit) {
      std::int64_t target = next_load > want ? next_load : want;
      const bool too_far = target > want + kRing - 2;
      const bool past_end = target >= static_cast<std::int64_t>(frames);
      Slot& s = slots[target % kRing];
      if (too_far || past_end || s.held || s.index == target) {
        if (s.index == target && !too_far && !past_end) {
          next_load = target + 1;
          continue;
        }
        cv.wait(lock);
        continue;
      }
      s.index = -1;
      lock.unlock();
      io::ErrorText err;
      int w = 0;
      int h = 0;
      const io::PgmStatus st = io::read_pgm(paths[static_cast<std::size_t>(target)].c_str(),
                                            s.pixels.data(), s.pixels.size(), w, h, err);
      lock.lock();
      s.ok = st == io::PgmStatus::Ok;
      s.width = w;
      s.height = h;
      s.index = target;
      next_load = target + 1;
      cv.notify_all();
    }
  }
};

ScenarioCamera::ScenarioCamera(hal::Clock& clock) noexcept : impl_(std::make_unique<Impl>(clock)) {}

ScenarioCamera::~ScenarioCamera() {
  if (impl_->loader.joinable()) {
    {
      std::lock_guard<std::mutex> lock(impl_->mu);
      impl_->quit = true;
    }
    impl_->cv.notify_all();
    impl_->loader.join();
  }
}

bool ScenarioCamera::open(const ScenarioCameraConfig& config, io::ErrorText& error) {
  Impl& m = *impl_;
  if (config.scenario_dir == nullptr || config.scenario_dir[0] == '\0') {
    error.set("camera: no scenario directory given");
    return false;
  }
  if (!(config.frame_rate_hz > 0.0) || config.width <= 0 || config.height <= 0) {
    error.set("camera: bad frame rate or size");
    return false;
  }
  m.config = config;
  m.dir = config.scenario_dir;
  m.frame_period_ns = 1e9 / config.frame_rate_hz;
  if (!check_scenario_frames(m.dir, config.width, config.height, m.paths, error)) return false;
  m.frames = static_cast<std::uint32_t>(m.paths.size());
  const std::size_t cap =
      static_cast<std::size_t>(config.width) * static_cast<std::size_t>(config.height);
  for (auto& s : m.slots) s.pixels.assign(cap, 0);
  int w = 0;
  int h = 0;
  if (io::read_pgm(m.paths[0].c_str(), m.slots[0].pixels.data(), cap, w, h, error) !=
      io::PgmStatus::Ok) {
    return false;
  }
  if (w != config.width || h != config.height) {  // changed since the check
    error.set("%s: frame is %dx%d, the configuration says %dx%d", m.paths[0].c_str(), w, h,
              config.width, config.height);
    return false;
  }
  m.slots[0].index = 0;  // frame 0 is already in slot 0
  m.slots[0].ok = true;
  m.slots[0].width = w;
  m.slots[0].height = h;
  m.loader = std::thread([&m] { m.loader_main(); });
  return true;
}

hal::CameraStatus ScenarioCamera::start() noexcept {
  Impl& m = *impl_;
  if (m.frames == 0) return hal::CameraStatus::NotStarted;
  m.t0 = m.clock.now_ns();
  m.started = true;
  return hal::CameraStatus::Ok;
}

void ScenarioCamera::stop() noexcept { impl_->started = false; }

hal::CameraStatus ScenarioCamera::acquire_latest(hal::Frame& out,
                                                 std::int64_t timeout_ns) noexcept {
  Impl& m = *impl_;
  if (!m.started) return hal::CameraStatus::NotStarted;
  const std::int64_t n = m.frames;
  std::int64_t now = m.clock.now_ns();
  auto newest_at = [&m, n](std::int64_t t) -> std::int64_t {
    const double x = static_cast<double>(t - m.t0 - m.config.readout_ns) / m.frame_period_ns;
    if (x < 0.0) return -1;
    const auto k = static_cast<std::int64_t>(std::floor(x));
    return k < n - 1 ? k : n - 1;
  };
  std::int64_t k = newest_at(now);
  if (k <= m.last_given) {
    const std::int64_t next = m.last_given + 1;
    const std::int64_t avail = m.exposure(next) + m.config.readout_ns;
    if (next < n && avail <= now + timeout_ns) {
      m.clock.sleep_until(avail);
      k = next;
      now = m.clock.now_ns();
    } else {
      if (next >= n) m.done = true;
      ++m.counters.timeouts;
      return hal::CameraStatus::Timeout;
    }
  }
  const auto fk = static_cast<std::uint32_t>(k);
  if (m.faults.timeout_count > 0 && fk >= m.faults.timeout_from_frame &&
      fk - m.faults.timeout_from_frame < m.faults.timeout_count) {
    ++m.counters.timeouts;
    return hal::CameraStatus::Timeout;
  }
  if (k > m.last_given + 1) {
    m.counters.stale_skipped += static_cast<std::uint32_t>(k - m.last_given - 1);
  }
  std::unique_lock<std::mutex> lock(m.mu);
  m.want = k;
  m.cv.notify_all();
  Impl::Slot& s = m.slots[k % kRing];
  // Lock-step waits for the loader (determinism); real time waits at most
  // the acquire timeout, like a camera whose frame is late.
  const auto wait = m.config.wait_for_loader ? std::chrono::nanoseconds(5'000'000'000LL)
                                             : std::chrono::nanoseconds(timeout_ns);
  if (!m.cv.wait_for(lock, wait, [&s, k] { return s.index == k; })) {
    ++m.counters.timeouts;
    return hal::CameraStatus::Timeout;
  }
  m.last_given = k;
  if (k == n - 1) m.done = true;
  if (!s.ok) {
    ++m.counters.errors;
    return hal::CameraStatus::Error;
  }
  if (s.width != m.config.width || s.height != m.config.height) {
    ++m.counters.errors;
    return hal::CameraStatus::WrongFormat;
  }
  s.held = true;
  out.luma = s.pixels.data();
  out.width = s.width;
  out.height = s.height;
  out.stride_bytes = s.width;
  out.pixel_step = 1;
  out.format = hal::PixelFormat::Grey8;
  out.exposure_ns = m.exposure(k);
  out.sequence = fk;
  out.buffer_index = static_cast<int>(k % kRing);
  ++m.counters.frames;
  return hal::CameraStatus::Ok;
}

void ScenarioCamera::release(const hal::Frame& frame) noexcept {
  Impl& m = *impl_;
  if (frame.buffer_index < 0 || frame.buffer_index >= kRing) return;
  {
    std::lock_guard<std::mutex> lock(m.mu);
    m.slots[frame.buffer_index].held = false;
  }
  m.cv.notify_all();
}

hal::CameraCounters ScenarioCamera::counters() const noexcept { return impl_->counters; }
void ScenarioCamera::set_faults(const CameraFaults& f) noexcept { impl_->faults = f; }
std::uint32_t ScenarioCamera::frame_count() const noexcept { return impl_->frames; }
bool ScenarioCamera::finished() const noexcept { return impl_->done; }
std::int64_t ScenarioCamera::exposure_ns(std::uint32_t k) const noexcept {
  return impl_->exposure(k);
}

}  // namespace aarvis::hal::sim
