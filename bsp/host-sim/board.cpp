#include "aarvis/bsp/host_sim_board.hpp"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "aarvis/hal/linux/realtime.hpp"
#include "aarvis/io/regular_file.hpp"

extern "C" char** environ;  // NOLINT(readability-redundant-declaration)

namespace aarvis::bsp {

namespace {

bool is_dir(const char* p) noexcept {
  struct stat st {};
  return ::stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}
bool is_file(const char* p) noexcept {
  struct stat st {};
  return ::stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

// aarvis-sim of the same build tree (bsp/host-sim/ -> tests/sim/scene/), or
// installed beside aarvis-fw.
bool find_simulator(char* out, std::size_t size) noexcept {
  char exe[config::kPathCapacity] = {};
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0) return false;
  exe[n] = '\0';
  char* slash = std::strrchr(exe, '/');
  if (slash != nullptr) *slash = '\0';
  const char* rel[] = {"/../../tests/sim/scene/aarvis-sim", "/aarvis-sim"};
  for (const char* r : rel) {
    (void)std::snprintf(out, size, "%s%s", exe, r);
    if (::access(out, X_OK) == 0) return true;
  }
  return false;
}

}  // namespace

int HostSimBoard::check_options(const app::Options& options, io::ErrorText& error) const noexcept {
  if (options.scenario == nullptr) {
    error.set("--scenario DIR|NAME is required on the host-sim board");
    return 1;
  }
  return 0;
}

bool HostSimBoard::prepare(const app::Options& options, io::ErrorText& error) noexcept {
  return resolve_scenario(options.scenario, error);
}

bool HostSimBoard::resolve_scenario(const char* s, io::ErrorText& error) noexcept {
  if (is_dir(s)) {
    (void)std::snprintf(scenario_dir_, sizeof scenario_dir_, "%s", s);
    return true;
  }
  if (std::strchr(s, '/') != nullptr) {
    error.set("%s: scenario directory not found", s);
    return false;
  }
  // A scenario name: render it with aarvis-sim unless it is already there.
  (void)std::snprintf(scenario_dir_, sizeof scenario_dir_, "build/scenarios/%s", s);
  char first[config::kPathCapacity + 32];
  (void)std::snprintf(first, sizeof first, "%s/frames/000000.pgm", scenario_dir_);
  if (is_file(first)) {
    std::printf("aarvis-fw: scenario '%s': using %s\n", s, scenario_dir_);
    return true;
  }
  char sim[config::kPathCapacity + 64] = {};
  if (!find_simulator(sim, sizeof sim)) {
    error.set(
        "--scenario %s: not a directory, and aarvis-sim (to render it) is not built "
        "next to aarvis-fw",
        s);
    return false;
  }
  std::printf("aarvis-fw: rendering scenario '%s' with %s into %s\n", s, sim, scenario_dir_);
  (void)std::fflush(stdout);
  char name_arg[config::kPathCapacity];
  char out_flag[] = "--out";
  (void)std::snprintf(name_arg, sizeof name_arg, "%s", s);
  // Rendered at 60 Hz: the host-sim camera plays at camera.frame_rate_hz
  // (60 in bsp/host-sim/config.toml), and open() checks the two agree.
  char rate_flag[] = "--rate";
  char rate_value[] = "60";
  char* args[] = {sim, name_arg, out_flag, scenario_dir_, rate_flag, rate_value, nullptr};
  pid_t pid = 0;
  if (::posix_spawn(&pid, sim, nullptr, nullptr, args, environ) != 0) {
    error.set("%s: cannot start", sim);
    return false;
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    error.set("aarvis-sim %s --out %s failed", s, scenario_dir_);
    return false;
  }
  return true;
}

// A scenario rendered at another rate than the camera plays would run the
// world faster or slower than its truth: refuse it (scenario.txt's rate_hz).
bool HostSimBoard::check_scenario_rate(const config::Config& config,
                                       io::ErrorText& error) const noexcept {
  char path[config::kPathCapacity + 16];
  (void)std::snprintf(path, sizeof path, "%s/scenario.txt", scenario_dir_);
  struct stat st {};
  if (::stat(path, &st) != 0) return true;  // not an aarvis-sim directory: nothing to check
  // A FIFO here would block init forever: only a regular file is read.
  std::FILE* f = io::fopen_regular_file(path, "scenario description", error);
  if (f == nullptr) return false;
  char line[256];
  double rate = 0.0;
  bool found = false;
  for (int guard = 0; guard < 1000 && std::fgets(line, sizeof line, f) != nullptr; ++guard) {
    if (std::strncmp(line, "rate_hz:", 8) == 0) {
      char* end = nullptr;
      rate = std::strtod(line + 8, &end);
      found = end != line + 8;
      break;
    }
  }
  (void)std::fclose(f);
  if (found && std::fabs(rate - config.camera.frame_rate_hz) > 1e-6) {
    error.set(
        "%s: the scenario was rendered at %g Hz, the camera plays at %g Hz "
        "(camera.frame_rate_hz in %s); render it with aarvis-sim --rate %g",
        path, rate, config.camera.frame_rate_hz, config.file, config.camera.frame_rate_hz);
    return false;
  }
  return true;
}

bool HostSimBoard::open(const app::Options& options, const config::Config& c,
                        io::ErrorText& error) noexcept {
  if (!check_scenario_rate(c, error)) return false;
  // The fault script is an input like the others: checked before the board
  // starts, and a regular file (a FIFO would block the loader forever).
  if (options.faults != nullptr) {
    const int fd = io::open_regular_file(options.faults, "fault script", error);
    if (fd < 0) return false;
    (void)::close(fd);
    if (!sim::load_fault_script(options.faults, script_, error)) return false;
  }
  if (options.lockstep) {
    ls_clock_.emplace(1'000'000'000, options.lockstep_counts_compute);
    clock_ = &*ls_clock_;
  } else {
    rt_clock_.emplace();
    clock_ = &*rt_clock_;
  }
  // Real-time settings (before the camera's loader thread starts, so it
  // inherits them): SCHED_FIFO 50, and locked memory once SCHED_FIFO is
  // granted, if the process may (hal/linux's set-up, without its warnings:
  // the init line says what was applied).
  if (!options.lockstep && options.realtime_priority) {
    hal::lnx::RealtimeConfig fifo;
    fifo.fifo_priority = 50;
    if (hal::lnx::apply_realtime(fifo, false).scheduler != hal::lnx::RtStep::Applied) {
      rt_text_ = "normal scheduling (SCHED_FIFO refused)";
    } else {
      hal::lnx::RealtimeConfig lock;
      lock.lock_memory = true;
      rt_text_ = hal::lnx::apply_realtime(lock, false).memory_lock == hal::lnx::RtStep::Applied
                     ? "SCHED_FIFO 50, memory locked"
                     : "SCHED_FIFO 50 (mlockall refused)";
    }
  }
  sim_camera_.emplace(*clock_);
  hal::sim::ScenarioCameraConfig cc;
  cc.scenario_dir = scenario_dir_;
  cc.frame_rate_hz = c.camera.frame_rate_hz;
  cc.readout_ns = c.camera.sim_readout_ns;
  cc.width = c.camera.width;
  cc.height = c.camera.height;
  cc.wait_for_loader = options.lockstep;
  if (!sim_camera_->open(cc, error)) return false;
  camera_ = &*sim_camera_;
  sim_can_.emplace(*clock_);
  // Lock-step waits for the log writer; real time never blocks the loop on it.
  if (!sim_can_->open(c.can.interface, options.can_log, options.can_in, error, options.lockstep)) {
    return false;
  }
  bus_ = &*sim_can_;
  health_.emplace(*clock_);

  char truth_path[config::kPathCapacity + 16];
  (void)std::snprintf(truth_path, sizeof truth_path, "%s/truth.csv", scenario_dir_);
  if (is_file(truth_path)) {
    io::ErrorText terr;
    have_truth_ = truth_.load(truth_path, terr);
    if (!have_truth_) std::printf("aarvis-fw: warning: no RMSE: %s\n", terr.c_str());
  } else {
    // Optional, but a truth.csv that is there and not a file (a FIFO would
    // block the reader) is said, not silently skipped.
    struct stat st {};
    if (::stat(truth_path, &st) == 0) {
      std::printf("aarvis-fw: warning: no RMSE: %s is %s, not a regular file\n", truth_path,
                  io::file_kind(static_cast<unsigned>(st.st_mode)));
    }
  }

  if (options.faults != nullptr) {
    fault_state_.emplace(script_);
    faulty_camera_.emplace(*sim_camera_, *clock_, *fault_state_, c.camera.width * c.camera.height);
    camera_ = &*faulty_camera_;
    faulty_can_.emplace(*sim_can_, *clock_, *fault_state_, c.can.base_id);
    bus_ = &*faulty_can_;
    faults_path_ = options.faults;
    fault_count_ = script_.count;
  }
  return true;
}

hal::Board HostSimBoard::hal() noexcept { return hal::Board{*clock_, *camera_, *bus_, *health_}; }

executive::CycleWork& HostSimBoard::decorate(executive::CycleWork& pipeline) noexcept {
  if (!fault_state_) return pipeline;
  slow_work_.emplace(pipeline, *clock_, *fault_state_);
  std::printf("aarvis-fw: fault script %s: %d faults\n", faults_path_, fault_count_);
  return *slow_work_;
}

void HostSimBoard::plan_run(const app::Options& options, const config::Config& c,
                            std::int64_t& max_cycles, std::int64_t& run_ns) const noexcept {
  const double scenario_s = sim_camera_->frame_count() / c.camera.frame_rate_hz;
  const double run_s = options.duration_s > 0.0 ? options.duration_s : scenario_s + 2.0;
  max_cycles =
      static_cast<std::int64_t>(std::ceil(run_s * 1e9 / static_cast<double>(c.loop.period_ns)));
  run_ns = 0;
}

void HostSimBoard::describe(const app::Options& options,
                            const app::InitFacts& facts) const noexcept {
  const config::Config& c = facts.config;
  std::printf("  scenario %s: %u frames at %.1f Hz; %d templates; pose %s; %s clock, %s\n",
              scenario_dir_, sim_camera_->frame_count(), c.camera.frame_rate_hz, facts.templates,
              config::to_string(c.pose.estimator), options.lockstep ? "lock-step" : "real-time",
              options.lockstep ? "virtual time" : rt_text_);
}

void HostSimBoard::describe_tail(const app::Options& options,
                                 const app::InitFacts& facts) const noexcept {
  std::printf("  CAN log: %s (%s, base ID 0x%03X)\n", options.can_log, facts.config.can.interface,
              facts.config.can.base_id);
}

// Phase the rate group to the camera: deadline k falls 0.5 ms after frame k
// becomes available, so each cycle gets the frame exposed one readout
// earlier (not one period earlier).
bool HostSimBoard::start_anchor(const config::Config& c, std::int64_t& anchor_ns) const noexcept {
  anchor_ns = sim_camera_->exposure_ns(0) + c.camera.sim_readout_ns + 500'000 - c.loop.period_ns;
  return true;
}

void HostSimBoard::after_cycle(const executive::CycleRecord& r) noexcept {
  if (!have_truth_) return;
  const executive::PositionReport& p = r.report;
  const std::int64_t t0 = sim_camera_->exposure_ns(0);
  double xyz[3];
  if (p.filtered_valid && truth_.at_time(static_cast<double>(p.send_ns - t0) * 1e-9, xyz)) {
    for (int a = 0; a < 3; ++a) {
      const double e = p.filtered_m[a] - xyz[a];
      sq_f_[a] += e * e;
    }
    ++truth_samples_;
  }
  if (p.raw_valid && truth_.row(r.frame_sequence, xyz)) {
    for (int a = 0; a < 3; ++a) {
      const double e = p.raw_m[a] - xyz[a];
      sq_r_[a] += e * e;
    }
    ++raw_samples_;
  }
}

bool HostSimBoard::finished(const executive::CycleRecord& r) const noexcept {
  return sim_camera_->finished() && r.frame != executive::FrameCondition::Fresh;
}

// The loop is over: the log is written out, synced and closed, and its final
// counts kept for the summary and outputs_complete().
void HostSimBoard::after_loop() noexcept {
  (void)sim_can_->finish_log();
  can_log_ = sim_can_->log_counters();
}

void HostSimBoard::fill_summary(app::Summary& s) const noexcept {
  s.truth_samples = truth_samples_;
  s.raw_samples = raw_samples_;
  for (int a = 0; a < 3; ++a) {
    s.rmse_filtered_m[a] =
        truth_samples_ > 0 ? std::sqrt(sq_f_[a] / static_cast<double>(truth_samples_)) : 0.0;
    s.rmse_raw_m[a] =
        raw_samples_ > 0 ? std::sqrt(sq_r_[a] / static_cast<double>(raw_samples_)) : 0.0;
  }
}

void HostSimBoard::print_summary(const app::Options& options) const noexcept {
  if (fault_state_) {
    const sim::FaultTally& t = fault_state_->tally();
    std::printf("faults injected:");
    for (int k = 0; k < sim::kFaultKindCount; ++k) {
      if (t.injected[k] > 0) {
        std::printf(" %s %u", sim::to_string(static_cast<sim::FaultKind>(k)), t.injected[k]);
      }
    }
    std::printf("; CAN sends refused %u, bus-off events %u\n", t.can_refused, t.bus_off_events);
  }
  const hal::sim::CountingHealth& h = *health_;
  std::printf("watchdog: kicks %llu, longest gap %.3f ms; unhealthy reports %llu\n",
              static_cast<unsigned long long>(h.kicks()),
              static_cast<double>(h.max_kick_gap_ns()) * 1e-6,
              static_cast<unsigned long long>(h.unhealthy_reports()));
  const hal::sim::CanLogCounters& l = can_log_;
  if (l.complete()) {
    std::printf("CAN log written to %s (%llu lines)\n", options.can_log,
                static_cast<unsigned long long>(l.lines_written));
  } else {
    std::printf("CAN log %s INCOMPLETE: %llu of %llu lines written, %llu lost (%s)\n",
                options.can_log, static_cast<unsigned long long>(l.lines_written),
                static_cast<unsigned long long>(l.lines_queued),
                static_cast<unsigned long long>(l.lines_lost), std::strerror(l.error_number));
  }
}

bool HostSimBoard::outputs_complete(io::ErrorText& error) const noexcept {
  const hal::sim::CanLogCounters& l = can_log_;
  if (l.complete()) return true;
  const char* path = sim_can_ ? sim_can_->log_path() : "";
  if (l.lines_lost > 0) {
    error.set("%s: CAN log incomplete: %llu of %llu lines lost (%s)", path,
              static_cast<unsigned long long>(l.lines_lost),
              static_cast<unsigned long long>(l.lines_queued), std::strerror(l.error_number));
  } else {
    error.set("%s: CAN log not confirmed on disk: %llu lines written, then sync/close failed (%s)",
              path, static_cast<unsigned long long>(l.lines_written),
              std::strerror(l.error_number));
  }
  return false;
}

const hal::sim::CanLogCounters* HostSimBoard::can_log_counters() const noexcept {
  return sim_can_ ? &can_log_ : nullptr;
}

const sim::FaultTally* HostSimBoard::fault_tally() const noexcept {
  return fault_state_ ? &fault_state_->tally() : nullptr;
}

}  // namespace aarvis::bsp
