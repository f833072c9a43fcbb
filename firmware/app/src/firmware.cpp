#include "firmware.hpp"

#include <dirent.h>
#include <sched.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "aarvis/calibration/calibration.hpp"
#include "aarvis/imaging/image.hpp"
#include "aarvis/io/pgm.hpp"
#include "aarvis/io/template_bank.hpp"
#include "aarvis/pipeline/drogue_pipeline.hpp"
#include "board_arm64_mc.hpp"
#include "can_link.hpp"

#ifdef AARVIS_HAVE_SIM_BOARD
#include "aarvis/sim/board/candump_can.hpp"
#include "aarvis/sim/board/clocks.hpp"
#include "aarvis/sim/board/faults.hpp"
#include "aarvis/sim/board/scenario_camera.hpp"
#include "aarvis/sim/board/truth.hpp"
#endif

#ifndef AARVIS_VERSION
#define AARVIS_VERSION "0.0.0"
#endif
#ifndef AARVIS_SOURCE_DIR
#define AARVIS_SOURCE_DIR "."
#endif

extern "C" char** environ;  // NOLINT(readability-redundant-declaration)

namespace aarvis::app {

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int /*sig*/) { g_stop = 1; }

// The vision pipeline holds ~16 MB of fixed buffers: one static instance.
pipeline::DroguePipeline g_pipeline;
using MaskImage =
    imaging::FixedImage<std::uint8_t, imaging::kMaxFrameWidth, imaging::kMaxFrameHeight>;

bool is_dir(const char* p) noexcept {
  struct stat st {};
  return ::stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}
bool is_file(const char* p) noexcept {
  struct stat st {};
  return ::stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

void usage() noexcept {
  std::printf(
      "usage: aarvis-fw --board host-sim --scenario DIR|NAME [--config FILE] [--lockstep]\n"
      "                 [--can-log FILE] [--can-in FILE] [--duration SECONDS] [--quiet]\n"
      "       aarvis-fw --board arm64-mc [--config FILE] [--duration SECONDS] [--no-rt] [--quiet]\n"
      "  --board     host-sim (simulator) or arm64-mc (V4L2/libcamera, SocketCAN, bsp/arm64-mc)\n"
      "  --scenario  an aarvis-sim scenario directory, or a name (light, moderate, ...)\n"
      "              rendered with aarvis-sim into build/scenarios/NAME if not there yet\n"
      "  --config    board configuration (default bsp/<board>/config.toml)\n"
      "  --lockstep  virtual time: run as fast as possible, deterministically\n"
      "  --can-log   where the candump -l log of every sent frame goes\n"
      "              (default aarvis-fw.candump.log)\n"
      "  --can-in    COMMAND frames to receive, candump -l format (file or FIFO)\n"
      "  --faults    host-sim: inject the faults of this script (docs/faults.md)\n"
      "  --duration  stop after this many seconds of (board) time\n"
      "  --no-rt     real-time clock without SCHED_FIFO / mlockall\n");
}

}  // namespace

int parse_options(int argc, char** argv, Options& out, io::ErrorText& error) noexcept {
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const bool has_value = i + 1 < argc;
    auto value = [&](const char*& dst) -> bool {
      if (!has_value) {
        error.set("%s needs a value", a);
        return false;
      }
      dst = argv[++i];
      return true;
    };
    if (std::strcmp(a, "--help") == 0 || std::strcmp(a, "-h") == 0) {
      usage();
      return 2;
    }
    if (std::strcmp(a, "--version") == 0) {
      std::printf("aarvis-fw %s\n", AARVIS_VERSION);
      return 2;
    }
    if (std::strcmp(a, "--lockstep") == 0) {
      out.lockstep = true;
    } else if (std::strcmp(a, "--quiet") == 0) {
      out.quiet = true;
    } else if (std::strcmp(a, "--no-rt") == 0) {
      out.realtime_priority = false;
    } else if (std::strcmp(a, "--board") == 0) {
      if (!value(out.board)) return 1;
    } else if (std::strcmp(a, "--scenario") == 0) {
      if (!value(out.scenario)) return 1;
    } else if (std::strcmp(a, "--config") == 0) {
      if (!value(out.config)) return 1;
    } else if (std::strcmp(a, "--can-log") == 0) {
      if (!value(out.can_log)) return 1;
    } else if (std::strcmp(a, "--can-in") == 0) {
      if (!value(out.can_in)) return 1;
    } else if (std::strcmp(a, "--faults") == 0) {
      if (!value(out.faults)) return 1;
    } else if (std::strcmp(a, "--duration") == 0) {
      const char* v = nullptr;
      if (!value(v)) return 1;
      char* end = nullptr;
      out.duration_s = std::strtod(v, &end);
      if (end == v || *end != '\0' || !std::isfinite(out.duration_s) || out.duration_s <= 0.0) {
        error.set("--duration: '%s' is not a positive number of seconds", v);
        return 1;
      }
    } else {
      error.set("unknown option '%s' (see --help)", a);
      return 1;
    }
  }
  if (out.scenario == nullptr && std::strcmp(out.board, "host-sim") == 0) {
    error.set("--scenario DIR|NAME is required on the host-sim board");
    return 1;
  }
  return 0;
}

struct Firmware::Impl {
  Options options;
  config::Config config;
  config::ConfigText config_text;  // the file's bytes while load_config() reads it
  char config_path[config::kPathCapacity] = {};
  char scenario_dir[config::kPathCapacity] = {};
  MaskImage mask;
  io::TemplateBank templates;
  pose::CameraIntrinsics intrinsics;             // from paths.calibration
  pipeline::DroguePipeline* pipeline = nullptr;  // the static instance below
  executive::CycleWork* work = nullptr;          // the pipeline, or a fault decorator of it
  std::optional<CanLink> link;
  std::optional<Arm64McBoard> arm64;
  std::optional<executive::Executive> exec;
  hal::Camera* camera = nullptr;
  std::int64_t max_cycles = 0;
  std::int64_t run_ns = 0;  // arm64-mc --duration: board (monotonic) time, overruns included
  Summary summary;
  Firmware::Observer observer = nullptr;
  void* observer_context = nullptr;
  double sq_f[3] = {};
  double sq_r[3] = {};
#ifdef AARVIS_HAVE_SIM_BOARD
  std::optional<sim::RealTimeClock> rt_clock;
  std::optional<sim::LockStepClock> ls_clock;
  std::optional<sim::ScenarioCamera> sim_camera;
  std::optional<sim::CandumpCanBus> sim_can;
  std::optional<sim::FaultState> fault_state;  // --faults: the decorators below
  std::optional<sim::FaultyCamera> faulty_camera;
  std::optional<sim::FaultyCanBus> faulty_can;
  std::optional<sim::SlowWork> slow_work;
  sim::TruthTable truth;
  bool have_truth = false;
#endif

  bool resolve_scenario(io::ErrorText& error) noexcept;
  bool load_assets(io::ErrorText& error) noexcept;
  bool configure_pipeline(io::ErrorText& error) noexcept;
  bool check_scenario_rate(io::ErrorText& error) const noexcept;
  bool load_config(io::ErrorText& error) noexcept;
  bool init_arm64_mc(io::ErrorText& error) noexcept;
  void make_executive(hal::Clock& clock, hal::CanBus& bus) noexcept;
  void account(const executive::CycleRecord& r) noexcept;
  void live_line(const executive::CycleRecord& r, std::uint32_t fresh_last_s) const noexcept;
  void print_vision() const noexcept;
};

Firmware::Firmware() : impl_(new Impl) {}  // flight-ok: init, once per process
Firmware::~Firmware() = default;

void Firmware::request_stop() noexcept { g_stop = 1; }
void Firmware::set_observer(Observer fn, void* context) noexcept {
  impl_->observer = fn;
  impl_->observer_context = context;
}
const Summary& Firmware::summary() const noexcept { return impl_->summary; }
const executive::Executive& Firmware::executive() const noexcept { return *impl_->exec; }
const pipeline::PipelineReport& Firmware::pipeline_report() const noexcept {
  return g_pipeline.report();
}
const sim::FaultTally* Firmware::fault_tally() const noexcept {
#ifdef AARVIS_HAVE_SIM_BOARD
  if (impl_->fault_state) return &impl_->fault_state->tally();
#endif
  return nullptr;
}

bool Firmware::Impl::resolve_scenario(io::ErrorText& error) noexcept {
  const char* s = options.scenario;
  if (is_dir(s)) {
    (void)std::snprintf(scenario_dir, sizeof scenario_dir, "%s", s);
    return true;
  }
  if (std::strchr(s, '/') != nullptr) {
    error.set("%s: scenario directory not found", s);
    return false;
  }
  // A scenario name: render it with aarvis-sim unless it is already there.
  (void)std::snprintf(scenario_dir, sizeof scenario_dir, "build/scenarios/%s", s);
  char first[config::kPathCapacity + 32];
  (void)std::snprintf(first, sizeof first, "%s/frames/000000.pgm", scenario_dir);
  if (is_file(first)) {
    std::printf("aarvis-fw: scenario '%s': using %s\n", s, scenario_dir);
    return true;
  }
  char exe[config::kPathCapacity] = {};
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  char sim[config::kPathCapacity + 64] = {};
  bool found = false;
  if (n > 0) {
    exe[n] = '\0';
    char* slash = std::strrchr(exe, '/');
    if (slash != nullptr) *slash = '\0';
    const char* rel[] = {"/../hal/sim/scene/aarvis-sim", "/aarvis-sim"};
    for (const char* r : rel) {
      (void)std::snprintf(sim, sizeof sim, "%s%s", exe, r);
      if (!found && ::access(sim, X_OK) == 0) found = true;
      if (found) break;
    }
  }
  if (!found) {
    error.set(
        "--scenario %s: not a directory, and aarvis-sim (to render it) is not built "
        "next to aarvis-fw",
        s);
    return false;
  }
  std::printf("aarvis-fw: rendering scenario '%s' with %s into %s\n", s, sim, scenario_dir);
  (void)std::fflush(stdout);
  char name_arg[config::kPathCapacity];
  char out_flag[] = "--out";
  (void)std::snprintf(name_arg, sizeof name_arg, "%s", s);
  // Rendered at 60 Hz: the host-sim camera plays at camera.frame_rate_hz
  // (60 in bsp/host-sim/config.toml), and init checks the two agree.
  char rate_flag[] = "--rate";
  char rate_value[] = "60";
  char* args[] = {sim, name_arg, out_flag, scenario_dir, rate_flag, rate_value, nullptr};
  pid_t pid = 0;
  if (::posix_spawn(&pid, sim, nullptr, nullptr, args, environ) != 0) {
    error.set("%s: cannot start", sim);
    return false;
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    error.set("aarvis-sim %s --out %s failed", s, scenario_dir);
    return false;
  }
  return true;
}

bool Firmware::Impl::load_assets(io::ErrorText& error) noexcept {
  io::ErrorText why;
  if (calibration::load_calibration(config.paths.calibration, intrinsics, why) !=
      calibration::CalibrationStatus::Ok) {
    error.set("calibration (paths.calibration in %s): %s", config.file, why.c_str());
    return false;
  }
  if (intrinsics.width != config.camera.width || intrinsics.height != config.camera.height) {
    error.set("%s: calibrated for %dx%d, the camera is %dx%d (camera.width/height in %s)",
              config.paths.calibration, intrinsics.width, intrinsics.height, config.camera.width,
              config.camera.height, config.file);
    return false;
  }

  if (io::read_pgm(config.paths.probe_mask, mask, error) != io::PgmStatus::Ok) return false;
  if (mask.width() != config.camera.width || mask.height() != config.camera.height) {
    error.set("%s: probe mask is %dx%d, the camera is %dx%d", config.paths.probe_mask, mask.width(),
              mask.height(), config.camera.width, config.camera.height);
    return false;
  }

  if (io::load_template_bank(config.paths.templates, templates, error) != io::BankStatus::Ok) {
    return false;
  }
  if (templates.count() > config.detector.max_templates) {
    error.set("%s: %d templates, more than detector.max_templates = %d", config.paths.templates,
              templates.count(), config.detector.max_templates);
    return false;
  }
  return true;
}

// A scenario rendered at another rate than the camera plays would run the
// world faster or slower than its truth: refuse it (scenario.txt's rate_hz).
bool Firmware::Impl::check_scenario_rate(io::ErrorText& error) const noexcept {
  char path[config::kPathCapacity + 16];
  (void)std::snprintf(path, sizeof path, "%s/scenario.txt", scenario_dir);
  std::FILE* f = std::fopen(path, "r");
  if (f == nullptr) return true;  // not an aarvis-sim directory: nothing to check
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

// The paper's pipeline from the board configuration: every threshold comes
// from the config file; what it does not name keeps the component default.
bool Firmware::Impl::configure_pipeline(io::ErrorText& error) noexcept {
  const config::Config& c = config;
  pipeline::PipelineConfig pc;
  pc.tracker.levels = c.tracker.pyramid_levels;
  pc.tracker.thr_mae = static_cast<float>(c.tracker.thr_a);
  pc.tracker.thr_jump_px = static_cast<float>(c.tracker.thr_b_xy_px);
  pc.tracker.thr_jump_width_px = static_cast<float>(c.tracker.thr_b_width_px);
  pc.tracker.thr_in_image = static_cast<float>(c.tracker.thr_c_percent / 100.0);
  pc.tracker.eps = static_cast<float>(c.tracker.epsilon);
  pc.tracker.max_iterations = c.tracker.max_iterations;
  pc.tracker.mae_patience = c.tracker.patience;
  pc.tracker.illumination =
      c.tracker.gain_bias ? tracker::Illumination::GainBias : tracker::Illumination::None;
  pc.tracker.mae_photometric_band = static_cast<float>(c.tracker.mae_photometric_band);
  pc.detector.cc_thr = static_cast<float>(c.detector.ncc_threshold);
  pc.detector.dark_threshold = c.detector.dark_threshold;
  pc.detector.drogue_to_centre_ratio =
      static_cast<float>(c.pose.drogue_diameter_m / c.pose.centre_diameter_m);
  pc.pose.drogue_diameter_m = c.pose.drogue_diameter_m;
  pc.pose.centre_diameter_m = c.pose.centre_diameter_m;
  pc.pose.pixel_sigma = c.pose.pixel_sigma;
  pc.estimator = c.pose.estimator == config::PoseEstimator::Ellipse ? pose::Estimator::Ellipse
                                                                    : pose::Estimator::Homography;
  pipeline = &g_pipeline;
  if (!pipeline->configure(pc, pose::CameraModel(intrinsics), mask.view())) {
    error.set(
        "%s: the tracker or detector refused the configuration (check [tracker], "
        "[detector], [pose])",
        config.file);
    return false;
  }
  for (int i = 0; i < templates.count(); ++i) {
    if (!pipeline->add_template(templates.image(i))) {
      error.set("%s/%s: template refused by the detector (too small, too large or flat)",
                config.paths.templates, templates.name(i));
      return false;
    }
  }
  return true;
}

bool Firmware::init(const Options& options, io::ErrorText& error) noexcept {
  Impl& m = *impl_;
  m.options = options;
  if (std::strcmp(options.board, "arm64-mc") == 0) return m.init_arm64_mc(error);
  if (std::strcmp(options.board, "host-sim") != 0) {
    error.set("--board %s: unknown board (host-sim, arm64-mc)", options.board);
    return false;
  }
#ifndef AARVIS_HAVE_SIM_BOARD
  error.set("--board host-sim: this build has no simulator (AARVIS_HOST_TOOLS=OFF)");
  return false;
#else
  if (!m.resolve_scenario(error)) return false;
  if (!m.load_config(error)) return false;
  if (!m.load_assets(error)) return false;
  if (!m.check_scenario_rate(error)) return false;
  // The fault script is an input like the others: checked before the board starts.
  sim::FaultScript script;
  if (options.faults != nullptr && !sim::load_fault_script(options.faults, script, error)) {
    return false;
  }

  const config::Config& c = m.config;
  hal::Clock* clock = nullptr;
  if (options.lockstep) {
    m.ls_clock.emplace(1'000'000'000, options.lockstep_counts_compute);
    clock = &*m.ls_clock;
  } else {
    m.rt_clock.emplace();
    clock = &*m.rt_clock;
  }
  // Board RT settings (before the camera's loader thread starts, so it
  // inherits them): SCHED_FIFO and locked memory, if the process may.
  const char* rt = "normal scheduling";
  if (!options.lockstep && options.realtime_priority) {
    sched_param sp{};
    sp.sched_priority = 50;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      rt = ::mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? "SCHED_FIFO 50, memory locked"
                                                     : "SCHED_FIFO 50 (mlockall refused)";
    } else {
      rt = "normal scheduling (SCHED_FIFO refused)";
    }
  }
  m.sim_camera.emplace(*clock);
  sim::ScenarioCameraConfig cc;
  cc.scenario_dir = m.scenario_dir;
  cc.frame_rate_hz = c.camera.frame_rate_hz;
  cc.readout_ns = c.camera.sim_readout_ns;
  cc.width = c.camera.width;
  cc.height = c.camera.height;
  cc.wait_for_loader = options.lockstep;
  if (!m.sim_camera->open(cc, error)) return false;
  m.camera = &*m.sim_camera;
  m.sim_can.emplace(*clock);
  // Lock-step waits for the log writer; real time never blocks the loop on it.
  if (!m.sim_can->open(c.can.interface, options.can_log, options.can_in, error, options.lockstep))
    return false;

  char truth_path[config::kPathCapacity + 16];
  (void)std::snprintf(truth_path, sizeof truth_path, "%s/truth.csv", m.scenario_dir);
  if (is_file(truth_path)) {
    io::ErrorText terr;
    m.have_truth = m.truth.load(truth_path, terr);
    if (!m.have_truth) std::printf("aarvis-fw: warning: no RMSE: %s\n", terr.c_str());
  }

  if (!m.configure_pipeline(error)) return false;

  hal::CanBus* bus = &*m.sim_can;
  if (options.faults != nullptr) {
    m.fault_state.emplace(script);
    m.faulty_camera.emplace(*m.sim_camera, *clock, *m.fault_state,
                            c.camera.width * c.camera.height);
    m.camera = &*m.faulty_camera;
    m.faulty_can.emplace(*m.sim_can, *clock, *m.fault_state, c.can.base_id);
    bus = &*m.faulty_can;
    m.slow_work.emplace(*m.pipeline, *clock, *m.fault_state);
    m.work = &*m.slow_work;
    std::printf("aarvis-fw: fault script %s: %d faults\n", options.faults, script.count);
  }
  m.make_executive(*clock, *bus);

  const double scenario_s = m.sim_camera->frame_count() / c.camera.frame_rate_hz;
  const double run_s = options.duration_s > 0.0 ? options.duration_s : scenario_s + 2.0;
  m.max_cycles =
      static_cast<std::int64_t>(std::ceil(run_s * 1e9 / static_cast<double>(c.loop.period_ns)));

  std::printf("aarvis-fw %s: board %s, config %s\n", AARVIS_VERSION, options.board, m.config_path);
  std::printf("  scenario %s: %u frames at %.1f Hz; %d templates; pose %s; %s clock, %s\n",
              m.scenario_dir, m.sim_camera->frame_count(), c.camera.frame_rate_hz,
              m.templates.count(), config::to_string(c.pose.estimator),
              options.lockstep ? "lock-step" : "real-time", options.lockstep ? "virtual time" : rt);
  m.print_vision();
  std::printf("  CAN log: %s (%s, base ID 0x%03X)\n", options.can_log, c.can.interface,
              c.can.base_id);
  (void)std::fflush(stdout);
  return true;
#endif
}

bool Firmware::Impl::load_config(io::ErrorText& error) noexcept {
  if (options.config != nullptr) {
    (void)std::snprintf(config_path, sizeof config_path, "%s", options.config);
  } else {
    (void)std::snprintf(config_path, sizeof config_path, "%s/bsp/%s/config.toml", AARVIS_SOURCE_DIR,
                        options.board);
  }
  if (!config::load(config_path, scenario_dir[0] != '\0' ? scenario_dir : nullptr, config_text,
                    config, error)) {
    return false;
  }
  if (std::strcmp(config.board, options.board) != 0) {
    error.set("%s: board.name is \"%s\", but --board is %s", config_path, config.board,
              options.board);
    return false;
  }
  return true;
}

// arm64-mc: the hal/linux devices (board_arm64_mc.cpp), then the same
// pipeline, CAN link and executive as every board. Runs until --duration or
// SIGINT/SIGTERM.
bool Firmware::Impl::init_arm64_mc(io::ErrorText& error) noexcept {
  if (options.scenario != nullptr || options.lockstep || options.can_in != nullptr) {
    error.set("--board arm64-mc takes no --scenario, --lockstep or --can-in (real devices)");
    return false;
  }
  if (!load_config(error)) return false;
  if (!load_assets(error)) return false;
  arm64.emplace();
  if (!arm64->open(config, options.realtime_priority, error)) return false;
  camera = &arm64->camera();
  if (!configure_pipeline(error)) return false;
  make_executive(arm64->clock(), arm64->can());
  // --duration is time on the monotonic clock: a cycle that overruns skips
  // periods, so a cycle count would run longer than asked.
  max_cycles = INT64_MAX;
  run_ns = static_cast<std::int64_t>(std::llround(options.duration_s * 1e9));
  std::printf("aarvis-fw %s: board arm64-mc, config %s\n", AARVIS_VERSION, config_path);
  arm64->describe();
  std::printf("  %d templates; pose %s; %s\n", templates.count(),
              config::to_string(config.pose.estimator),
              options.duration_s > 0.0 ? "runs for --duration" : "runs until SIGINT/SIGTERM");
  print_vision();
  (void)std::fflush(stdout);
  return true;
}

void Firmware::Impl::print_vision() const noexcept {
  const config::Config& c = config;
  std::printf("  vision: detector (K = %d, ccThr %.2f) -> HMPMR-ICIA (%d levels, %s) -> %s pose\n",
              pipeline->template_count(), c.detector.ncc_threshold, c.tracker.pyramid_levels,
              c.tracker.gain_bias ? "gain-bias" : "plain", config::to_string(c.pose.estimator));
}

// The CAN link (ICD) on `bus` and the 60 Hz executive, from the configuration.
void Firmware::Impl::make_executive(hal::Clock& clock, hal::CanBus& bus) noexcept {
  const config::Config& c = config;
  CanLinkConfig lc;
  lc.base_id = c.can.base_id;
  lc.thr_a = c.tracker.thr_a;
  lc.thr_b_xy_px = c.tracker.thr_b_xy_px;
  lc.thr_b_width_px = c.tracker.thr_b_width_px;
  lc.thr_c_percent = c.tracker.thr_c_percent;
  unsigned v[3] = {0, 0, 0};
  (void)std::sscanf(AARVIS_VERSION, "%u.%u.%u", &v[0], &v[1], &v[2]);  // NOLINT(cert-err34-c)
  for (int i = 0; i < 3; ++i) lc.version[i] = static_cast<std::uint8_t>(v[i] & 0xFFU);
  link.emplace(lc, bus);

  executive::ExecutiveConfig ec;
  ec.period_ns = c.loop.period_ns;
  ec.late_wakeup_ns = c.loop.late_wakeup_ns;
  ec.stage_budget_ns[executive::kAcquire] = c.loop.acquire_budget_ns;
  ec.stage_budget_ns[executive::kDetectTrack] = c.loop.detect_track_budget_ns;
  ec.stage_budget_ns[executive::kPose] = c.loop.pose_budget_ns;
  ec.stage_budget_ns[executive::kPublish] = c.loop.publish_budget_ns;
  ec.acquire_timeout_ns = c.loop.acquire_timeout_ns;
  ec.stale_frame_age_ns = c.loop.stale_frame_age_ns;
  ec.frame_width = c.camera.width;  // the executive refuses frames of another size
  ec.frame_height = c.camera.height;
  const double rate = 1e9 / static_cast<double>(c.loop.period_ns);
  ec.status_period_cycles = static_cast<int>(std::lround(rate / c.loop.status_rate_hz));
  ec.filter.accel_noise = c.filter.accel_noise;
  ec.filter.initial_velocity_sigma = c.filter.initial_velocity_sigma;
  ec.filter.coast_time_ns = c.filter.coast_time_ns;
  exec.emplace(ec, clock, *camera, work != nullptr ? *work : *pipeline, *link, nullptr);
}

void Firmware::Impl::account(const executive::CycleRecord& r) noexcept {
  const executive::PositionReport& p = r.report;
  if (p.state == executive::OutputState::Lost) ++summary.lost_cycles;
#ifdef AARVIS_HAVE_SIM_BOARD
  if (!have_truth) return;
  const std::int64_t t0 = sim_camera->exposure_ns(0);
  double xyz[3];
  if (p.filtered_valid && truth.at_time(static_cast<double>(p.send_ns - t0) * 1e-9, xyz)) {
    for (int a = 0; a < 3; ++a) {
      const double e = p.filtered_m[a] - xyz[a];
      sq_f[a] += e * e;
    }
    ++summary.truth_samples;
  }
  if (p.raw_valid && truth.row(r.frame_sequence, xyz)) {
    for (int a = 0; a < 3; ++a) {
      const double e = p.raw_m[a] - xyz[a];
      sq_r[a] += e * e;
    }
    ++summary.raw_samples;
  }
#else
  (void)r;
#endif
}

void Firmware::Impl::live_line(const executive::CycleRecord& r,
                               std::uint32_t fresh_last_s) const noexcept {
  const executive::ExecutiveCounters& c = exec->counters();
  const executive::PositionReport& p = r.report;
  const double t = static_cast<double>(r.deadline_ns - exec->start_ns()) * 1e-9;
  std::printf(
      "[%7.2f s] %-9s pos=(%+7.3f %+7.3f %+7.3f) m  fps=%2u  overruns=%u skipped=%u "
      "late=%u\n",
      t, executive::to_string(p.state), p.filtered_m[0], p.filtered_m[1], p.filtered_m[2],
      fresh_last_s, c.cycle_overruns, c.skipped_periods, c.late_wakeups);
  (void)std::fflush(stdout);
}

void Firmware::run_loop() noexcept {
  Impl& m = *impl_;
  (void)std::signal(SIGINT, on_signal);
  (void)std::signal(SIGTERM, on_signal);
  (void)m.camera->start();
#ifdef AARVIS_HAVE_SIM_BOARD
  // Phase the rate group to the camera: deadline k falls 0.5 ms after frame
  // k becomes available, so each cycle gets the frame exposed one readout
  // earlier (not one period earlier).
  if (m.sim_camera) {
    m.exec->start(m.sim_camera->exposure_ns(0) + m.config.camera.sim_readout_ns + 500'000 -
                  m.config.loop.period_ns);
  } else {
    m.exec->start();
  }
#else
  m.exec->start();
#endif
  const double rate = 1e9 / static_cast<double>(m.config.loop.period_ns);
  const auto per_second = static_cast<std::int64_t>(std::lround(rate));
  std::uint32_t fresh_mark = 0;
  for (std::int64_t i = 0; i < m.max_cycles && g_stop == 0; ++i) {
    const executive::CycleRecord& r = m.exec->step();
    m.account(r);
    if (m.observer != nullptr) m.observer(r, m.observer_context);
    if (!m.options.quiet && (i + 1) % per_second == 0) {
      const std::uint32_t fresh = m.exec->counters().fresh_frames;
      m.live_line(r, fresh - fresh_mark);
      fresh_mark = fresh;
    }
    if (m.run_ns > 0 && r.deadline_ns - m.exec->start_ns() >= m.run_ns) break;
#ifdef AARVIS_HAVE_SIM_BOARD
    if (m.sim_camera && m.sim_camera->finished() && r.frame != executive::FrameCondition::Fresh) {
      break;
    }
#endif
  }
  m.camera->stop();
#ifdef AARVIS_HAVE_SIM_BOARD
  if (m.sim_can) m.sim_can->flush();
#endif
  const executive::ExecutiveCounters& c = m.exec->counters();
  Summary& s = m.summary;
  s.cycles = c.cycles;
  s.frames = c.fresh_frames;
  s.measurements = c.measurements;
  s.detections = c.detections;
  s.track_losses = c.track_losses;
  s.coasting_cycles = c.coasting_cycles;
  for (int a = 0; a < 3; ++a) {
    s.rmse_filtered_m[a] =
        s.truth_samples > 0 ? std::sqrt(m.sq_f[a] / static_cast<double>(s.truth_samples)) : 0.0;
    s.rmse_raw_m[a] =
        s.raw_samples > 0 ? std::sqrt(m.sq_r[a] / static_cast<double>(s.raw_samples)) : 0.0;
  }
}

void Firmware::print_summary() const noexcept {
  const Impl& m = *impl_;
  const executive::ExecutiveCounters& c = m.exec->counters();
  const Summary& s = m.summary;
  auto ms = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-6; };
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-3; };
  std::printf("\n== aarvis-fw summary ==\n");
  std::printf("cycles %u   frames fresh %u, stale %u, repeated %u, missing %u; camera skipped %u\n",
              c.cycles, c.fresh_frames, c.stale_frames, c.repeated_frames, c.missing_frames,
              m.camera->counters().stale_skipped);
  std::printf("camera faults %u (wrong format %u, unusable images %u); sequence gaps %u\n",
              c.camera_faults, c.wrong_format_frames, c.unusable_frames, c.sequence_gaps);
  std::printf(
      "measurements %u   detections %u   track losses %u   coasting cycles %u   "
      "lost cycles %u\n",
      c.measurements, c.detections, c.track_losses, c.coasting_cycles, s.lost_cycles);
  std::printf("cycle time   p50 %.3f  p99 %.3f  max %.3f ms\n", ms(c.cycle_time.quantile(0.5)),
              ms(c.cycle_time.quantile(0.99)), ms(c.cycle_time.max()));
  for (int st = 0; st < executive::kStageCount; ++st) {
    std::printf("  %-16s max %.3f ms, budget overruns %u\n", executive::stage_name(st),
                ms(c.max_stage_ns[st]), c.budget_overruns[st]);
  }
  std::printf("wake-up latency p50 %.1f  p99 %.1f  max %.1f us   late wake-ups %u\n",
              us(c.wake_latency.quantile(0.5)), us(c.wake_latency.quantile(0.99)),
              us(c.wake_latency.max()), c.late_wakeups);
  std::printf("overruns %u   skipped periods %u\n", c.cycle_overruns, c.skipped_periods);
  std::printf("exposure-to-send latency p50 %.2f  p99 %.2f  max %.2f ms\n",
              ms(c.send_latency.quantile(0.5)), ms(c.send_latency.quantile(0.99)),
              ms(c.send_latency.max()));
  const executive::LinkCounters lc = m.link->counters();
  std::printf("CAN frames sent %u, send failures %u; commands accepted %u, rejected %u\n", lc.sent,
              lc.send_failures, lc.commands_accepted, lc.commands_rejected);
  if (s.truth_samples > 0) {
    std::printf("RMSE filtered (at send time, %u samples): x %.2f  y %.2f  z %.2f cm\n",
                s.truth_samples, 100.0 * s.rmse_filtered_m[0], 100.0 * s.rmse_filtered_m[1],
                100.0 * s.rmse_filtered_m[2]);
    std::printf("RMSE raw (at exposure, %u samples):       x %.2f  y %.2f  z %.2f cm\n",
                s.raw_samples, 100.0 * s.rmse_raw_m[0], 100.0 * s.rmse_raw_m[1],
                100.0 * s.rmse_raw_m[2]);
  } else {
    std::printf("RMSE: no truth.csv, or no valid estimate\n");
  }
#ifdef AARVIS_HAVE_SIM_BOARD
  if (m.fault_state) {
    const sim::FaultTally& t = m.fault_state->tally();
    std::printf("faults injected:");
    for (int k = 0; k < sim::kFaultKindCount; ++k) {
      if (t.injected[k] > 0) {
        std::printf(" %s %u", sim::to_string(static_cast<sim::FaultKind>(k)), t.injected[k]);
      }
    }
    std::printf("; CAN sends refused %u, bus-off events %u\n", t.can_refused, t.bus_off_events);
  }
#endif
  if (m.arm64) {
    m.arm64->print_summary();
  } else {
    std::printf("CAN log written to %s\n", m.options.can_log);
  }
}

int run(int argc, char** argv) noexcept {
  Options opt;
  io::ErrorText error;
  const int p = parse_options(argc, argv, opt, error);
  if (p == 2) return 0;
  if (p != 0) {
    (void)std::fprintf(stderr, "aarvis-fw: %s\n", error.c_str());
    return 2;
  }
  static Firmware fw;  // init-time storage, lives for the process
  if (!fw.init(opt, error)) {
    (void)std::fprintf(stderr, "aarvis-fw: error: %s\n", error.c_str());
    return 1;
  }
  fw.run_loop();
  fw.print_summary();
  return 0;
}

}  // namespace aarvis::app
