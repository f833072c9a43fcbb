#include "aarvis/app/firmware.hpp"

#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <optional>

#include "aarvis/calibration/calibration.hpp"
#include "aarvis/config/config.hpp"
#include "aarvis/config/mapping.hpp"
#include "aarvis/imaging/image.hpp"
#include "aarvis/io/pgm.hpp"
#include "aarvis/io/template_bank.hpp"
#include "aarvis/recorder/recorder.hpp"
#include "aarvis/topology/topology.hpp"
#include "aarvis/version/version.hpp"

#ifndef AARVIS_SOURCE_DIR
#define AARVIS_SOURCE_DIR "."
#endif
#ifndef AARVIS_BUILD_COMMIT
#define AARVIS_BUILD_COMMIT "unknown"
#endif

namespace aarvis::app {

namespace {

// Set by SIGINT/SIGTERM (and request_stop()); a signal flag, not flight state.
volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int /*sig*/) { g_stop = 1; }

using MaskImage =
    imaging::FixedImage<std::uint8_t, imaging::kMaxFrameWidth, imaging::kMaxFrameHeight>;

// --board, if given, must name this executable's board.
bool board_name_ok(const Options& options, const BoardPort& board, io::ErrorText& error) noexcept {
  if (options.board == nullptr || std::strcmp(options.board, board.name()) == 0) return true;
  error.set("--board %s: this aarvis-fw is the %s board's (each board in bsp/ has its own)",
            options.board, board.name());
  return false;
}

// The build the recordings name: the version and the git commit the build
// was configured from ("+dirty": with uncommitted changes).
constexpr const char kBuildId[] = "aarvis-fw " AARVIS_VERSION_TEXT " " AARVIS_BUILD_COMMIT;

}  // namespace

struct Firmware::Impl {
  explicit Impl(BoardPort& b) : board(b) {}

  BoardPort& board;
  Options options;
  config::Config config;
  config::ConfigText config_text{};  // the file's bytes while load_config() reads it
  char config_path[config::kPathCapacity] = {};
  MaskImage mask;
  io::TemplateBank templates;
  config::DrogueModelFile model_file;  // paths.drogue_model, unless "templates"
  pose::CameraIntrinsics intrinsics;  // from paths.calibration
  topology::Topology topo;            // pipeline, CAN link, executive
  std::optional<hal::Board> devices;  // the board's, once it is open
  bool init_called = false;
  std::int64_t max_cycles = 0;
  std::int64_t run_ns = 0;  // > 0: stop after this much board time
  Summary summary;
  Firmware::Observer observer = nullptr;
  void* observer_context = nullptr;
  std::uint64_t config_hash = 0;  // FNV-1a 64 of the configuration file's bytes
  recorder::Recorder recorder;    // [recorder]; inactive when disabled

  bool load_config(io::ErrorText& error) noexcept;
  void apply_record_command(executive::RecordCommand c) noexcept;
  bool load_assets(io::ErrorText& error) noexcept;
  void live_line(const executive::CycleRecord& r, std::uint32_t fresh_last_s) const noexcept;
};

Firmware::Firmware(BoardPort& board) : impl_(new Impl(board)) {}  // flight-ok: init, once
Firmware::~Firmware() = default;

const char* build_id() noexcept { return kBuildId; }
std::uint64_t Firmware::config_hash() const noexcept { return impl_->config_hash; }
const recorder::Recorder& Firmware::recorder() const noexcept { return impl_->recorder; }
const icd::CommandCounters& Firmware::command_counters() const noexcept {
  return impl_->topo.link().command_counters();
}

void Firmware::request_stop() noexcept { g_stop = 1; }
bool Firmware::stop_requested() noexcept { return g_stop != 0; }
void Firmware::set_observer(Observer fn, void* context) noexcept {
  impl_->observer = fn;
  impl_->observer_context = context;
}
const Summary& Firmware::summary() const noexcept { return impl_->summary; }
const executive::Executive& Firmware::executive() const noexcept { return impl_->topo.executive(); }
const pipeline::PipelineReport& Firmware::pipeline_report() const noexcept {
  return impl_->topo.pipeline().report();
}

bool Firmware::Impl::load_config(io::ErrorText& error) noexcept {
  if (options.config != nullptr) {
    (void)std::snprintf(config_path, sizeof config_path, "%s", options.config);
  } else {
    (void)std::snprintf(config_path, sizeof config_path, "%s/bsp/%s/config.toml", AARVIS_SOURCE_DIR,
                        board.name());
  }
  // The board is named to load(): another board's file is refused at board.name.
  if (!config::load(config_path, board.scenario_dir(), config_text, config, error, board.name())) {
    return false;
  }
  // The recording's fingerprint of the configuration: the bytes just read.
  config_hash = recorder::fnv1a64(config_text.bytes,
                                  ::strnlen(config_text.bytes, config::ConfigText::kCapacity));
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
  if (!config.paths.drogue_model_from_templates &&
      !config::load_drogue_model(config.paths.drogue_model, config_text, model_file, why)) {
    error.set("drogue model (paths.drogue_model in %s): %s", config.file, why.c_str());
    return false;
  }
  return true;
}

namespace {
// The model the scale fit will look for, on the init lines: the engineer
// sees which edges (docs/drogue-model.md).
void print_model(const pipeline::DroguePipeline& p, const config::Config& c) noexcept {
  const detector::DrogueModel& m = p.model();
  std::printf("  drogue model: %s, %d inner edge(s) at", c.paths.drogue_model_from_templates
                                                            ? "measured from the template bank"
                                                            : c.paths.drogue_model,
              m.inner_count);
  for (int i = 0; i < m.inner_count; ++i) {
    std::printf(" %.3f%s", static_cast<double>(m.inner[i].fraction),
                m.inner[i].polarity == detector::EdgePolarity::BrighterOutward ? "+" : "-");
  }
  std::printf(" of the outer radius%s\n",
              m.inner_count == 0 ? " (none: the outer edge alone, as a rim fit)" : "");
}
}  // namespace

bool Firmware::init(const Options& options, io::ErrorText& error) noexcept {
  Impl& m = *impl_;
  // One init per Firmware: a second would reopen the board under a running
  // camera and rebuild the executive's link.
  if (m.init_called) {
    error.set("aarvis-fw: init() called twice on one Firmware");
    return false;
  }
  m.init_called = true;
  m.options = options;
  BoardPort& b = m.board;
  if (!board_name_ok(options, b, error)) return false;
  if (b.check_options(options, error) != 0) return false;
  if (!b.prepare(options, error)) return false;
  if (!m.load_config(error)) return false;
  if (!m.load_assets(error)) return false;
  if (!b.open(options, m.config, error)) return false;
  recorder::RunInfo run_info;
  run_info.build_id = build_id();
  run_info.config_hash = m.config_hash;
  run_info.board = b.name();
  run_info.config_path = m.config_path;
  run_info.scenario_dir = b.scenario_dir() != nullptr ? b.scenario_dir() : "";
  run_info.width = m.config.camera.width;
  run_info.height = m.config.camera.height;
  recorder::RecorderConfig rec_config = config::to_recorder_config(m.config);
  if (options.recorder_off) rec_config.enabled = false;
  io::ErrorText why;
  if (!m.recorder.open(rec_config, run_info, why)) {
    error.set("%s ([recorder] in %s)", why.c_str(), m.config.file);
    return false;
  }
  // With the recorder on, the executive reads the board's devices through its taps.
  m.devices.emplace(m.recorder.tap(b.hal()));
  const config::DrogueModelFile* model =
      m.config.paths.drogue_model_from_templates ? nullptr : &m.model_file;
  if (!m.topo.configure_pipeline(m.config, m.intrinsics, m.mask.view(), m.templates, model,
                                 error)) {
    return false;
  }
  m.recorder.set_roi_source(&m.topo.pipeline().report().roi);
  executive::CycleWork& work = b.decorate(m.topo.pipeline());
  m.topo.connect(m.config, *m.devices, work);
  b.plan_run(options, m.config, m.max_cycles, m.run_ns);

  std::printf("aarvis-fw %s: board %s, config %s\n", version::kText, b.name(), m.config_path);
  const InitFacts facts{m.config, m.config_path, m.templates.count()};
  b.describe(options, facts);
  const config::Config& c = m.config;
  std::printf("  vision: detector (K = %d, ccThr %.2f) -> HMPMR-ICIA (%d levels, %s) -> %s pose\n",
              m.topo.pipeline().template_count(), c.detector.ncc_threshold,
              c.tracker.pyramid_levels, c.tracker.gain_bias ? "gain-bias" : "plain",
              config::to_string(c.pose.estimator));
  print_model(m.topo.pipeline(), c);
  b.describe_tail(options, facts);
  if (m.recorder.active()) {
    const config::RecorderSettings& rs = c.recorder;
    std::printf(
        "  recorder: %s mode, run %u in %s (segments of %d MiB, %d MiB in all, ring %d), %s\n",
        config::to_string(rs.mode), m.recorder.counters().run, rs.dir, rs.segment_mb, rs.total_mb,
        rs.ring_slots,
        rs.record_at_start ? "recording from the first cycle"
                           : "stopped until a record-start COMMAND");
    b.recorder_ready(m.recorder);
  }
  (void)std::fflush(stdout);
  b.ready();
  return true;
}

// A record-start / record-stop the executive accepted this cycle. With
// [recorder] enabled = false the link has already rejected a record-start
// ("no recorder"); a record-stop, or a command replayed with the recorder
// off (aarvis-replay), finds no ring: no effect.
void Firmware::Impl::apply_record_command(executive::RecordCommand c) noexcept {
  switch (c) {
    case executive::RecordCommand::None:
      break;
    case executive::RecordCommand::Start:
      (void)recorder.start();
      break;
    case executive::RecordCommand::Stop:
      recorder.stop();
      break;
  }
}

void Firmware::Impl::live_line(const executive::CycleRecord& r,
                               std::uint32_t fresh_last_s) const noexcept {
  const executive::Executive& exec = topo.executive();
  const executive::ExecutiveCounters& c = exec.counters();
  const executive::PositionReport& p = r.report;
  const double t = static_cast<double>(r.deadline_ns - exec.start_ns()) * 1e-9;
  std::printf(
      "[%7.2f s] %-9s pos=(%+7.3f %+7.3f %+7.3f) m  fps=%2u  overruns=%u skipped=%u "
      "late=%u\n",
      t, executive::to_string(p.state), p.filtered_m[0], p.filtered_m[1], p.filtered_m[2],
      fresh_last_s, c.cycle_overruns, c.skipped_periods, c.late_wakeups);
  (void)std::fflush(stdout);
}

void Firmware::run_loop() noexcept {
  Impl& m = *impl_;
  executive::Executive& exec = m.topo.executive();
  hal::Camera& camera = m.devices->camera;
  (void)std::signal(SIGINT, on_signal);
  (void)std::signal(SIGTERM, on_signal);
  (void)camera.start();
  std::int64_t anchor_ns = 0;
  if (m.board.start_anchor(m.config, anchor_ns)) {
    exec.start(anchor_ns);
  } else {
    exec.start();
  }
  const double rate = 1e9 / static_cast<double>(m.config.loop.period_ns);
  const auto per_second = static_cast<std::int64_t>(std::lround(rate));
  std::uint32_t fresh_mark = 0;
  for (std::int64_t i = 0; i < m.max_cycles && g_stop == 0; ++i) {
    m.recorder.begin_cycle();
    const executive::CycleRecord& r = exec.step();
    m.apply_record_command(r.record_command);
    m.recorder.end_cycle(r, exec.start_ns());
    if (r.report.state == executive::OutputState::Lost) ++m.summary.lost_cycles;
    m.board.after_cycle(r);
    if (m.observer != nullptr) m.observer(r, m.observer_context);
    if (!m.options.quiet && (i + 1) % per_second == 0) {
      const std::uint32_t fresh = exec.counters().fresh_frames;
      m.live_line(r, fresh - fresh_mark);
      fresh_mark = fresh;
    }
    if (m.run_ns > 0 && r.deadline_ns - exec.start_ns() >= m.run_ns) break;
    if (m.board.finished(r)) break;
  }
  camera.stop();
  m.recorder.close();  // every queued record written and synced
  m.board.after_loop();
  const executive::ExecutiveCounters& c = exec.counters();
  Summary& s = m.summary;
  s.cycles = c.cycles;
  s.frames = c.fresh_frames;
  s.measurements = c.measurements;
  s.detections = c.detections;
  s.track_losses = c.track_losses;
  s.coasting_cycles = c.coasting_cycles;
  m.board.fill_summary(s);
}

void Firmware::print_summary() const noexcept {
  const Impl& m = *impl_;
  const executive::ExecutiveCounters& c = m.topo.executive().counters();
  const Summary& s = m.summary;
  auto ms = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-6; };
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-3; };
  std::printf("\n== aarvis-fw summary ==\n");
  std::printf("cycles %u   frames fresh %u, stale %u, repeated %u, missing %u; camera skipped %u\n",
              c.cycles, c.fresh_frames, c.stale_frames, c.repeated_frames, c.missing_frames,
              m.devices->camera.counters().stale_skipped);
  std::printf(
      "camera faults %u (wrong format %u, unusable images %u, frozen images %u, moved images "
      "%u); sequence gaps %u\n",
      c.camera_faults, c.wrong_format_frames, c.unusable_frames, c.frozen_frames, c.moved_images,
      c.sequence_gaps);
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
  // The names and the sum of STATUS_A (docs/icd.md): TimingSlips = late
  // wake-ups + budget overruns + skipped periods; CycleOverrun per overrun.
  std::uint32_t budget = 0;
  for (int st = 0; st < executive::kStageCount; ++st) budget += c.budget_overruns[st];
  std::printf(
      "cycle overruns %u   skipped periods %u   timing slips %u (late wake-ups %u + budget "
      "overruns %u + skipped periods)\n",
      c.cycle_overruns, c.skipped_periods, c.late_wakeups + budget + c.skipped_periods,
      c.late_wakeups, budget);
  std::printf("exposure-to-send latency p50 %.2f  p99 %.2f  max %.2f ms\n",
              ms(c.send_latency.quantile(0.5)), ms(c.send_latency.quantile(0.99)),
              ms(c.send_latency.max()));
  const executive::LinkCounters lc = m.topo.link().counters();
  std::printf("CAN frames sent %u, send failures %u; commands accepted %u, rejected %u\n", lc.sent,
              lc.send_failures, lc.commands_accepted, lc.commands_rejected);
  const can_link::TimeSyncCounters& ts = m.topo.link().time_sync_counters();
  std::int64_t offset_ns = 0;
  if (m.topo.link().fc_time_ns(0, offset_ns)) {
    std::printf(
        "time sync: TIME_SYNC accepted %u, refused %u, offset updates %u; FC clock = local + "
        "%lld us (updates ranged %lld .. %lld us)\n",
        ts.accepted, ts.rejected, ts.updates, static_cast<long long>(offset_ns / 1000),
        static_cast<long long>(ts.offset_min_ns / 1000),
        static_cast<long long>(ts.offset_max_ns / 1000));
  } else {
    std::printf("time sync: no FC clock (TIME_SYNC accepted %u, refused %u)\n", ts.accepted,
                ts.rejected);
  }
  const icd::CommandCounters& cc = m.topo.link().command_counters();
  if (m.recorder.active()) {
    const recorder::RecorderCounters rc = m.recorder.counters();
    std::printf(
        "recorder: run %u, cycles %u, written %u, dropped %u (ring full), lost %u (write errors%s%s), "
        "segments %u, deleted %u (total cap); %s at the end, record-start %u, record-stop %u\n",
        rc.run, rc.offered, rc.written, rc.dropped, rc.write_errors,
        rc.last_errno != 0 ? ": " : "", rc.last_errno != 0 ? std::strerror(rc.last_errno) : "",
        rc.segments, rc.segments_deleted, recorder::to_string(m.recorder.state()), rc.starts,
        rc.stops);
  } else {
    // The FC saw these as rejected commands (STATUS_B CommandsRejected).
    std::printf("recorder: disabled; record-start commands rejected %u (no recorder)\n",
                cc.no_recorder);
  }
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
  m.board.print_summary(m.options);
}

int run(int argc, char** argv, BoardPort& board) noexcept {
  Options opt;
  io::ErrorText error;
  int p = parse_options(argc, argv, opt, error);
  if (p == 2) return 0;
  if (p == 0 && !board_name_ok(opt, board, error)) {
    (void)std::fprintf(stderr, "aarvis-fw: error: %s\n", error.c_str());
    return 1;
  }
  if (p == 0) p = board.check_options(opt, error);
  if (p != 0) {
    (void)std::fprintf(stderr, "aarvis-fw: %s\n", error.c_str());
    return 2;
  }
  Firmware fw(board);
  if (!fw.init(opt, error)) {
    (void)std::fprintf(stderr, "aarvis-fw: error: %s\n", error.c_str());
    return 1;
  }
  fw.run_loop();
  fw.print_summary();
  if (!board.outputs_complete(error)) {
    (void)std::fprintf(stderr, "aarvis-fw: error: %s\n", error.c_str());
    return 1;
  }
  return 0;
}

}  // namespace aarvis::app
