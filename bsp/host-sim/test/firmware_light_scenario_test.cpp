// The firmware's acceptance run on the whole `light` scenario (the main job's approach:
// 2189 frames at 60 Hz, 36.5 s), flown in lock-step through the real firmware
// (app::Firmware, host-sim board, bsp/host-sim/config.toml, the real detector,
// tracker, pose and filter). Label `scenario` (host-release stage only).
//
//  - No heap after init: the allocation guard is armed from the first cycle to
//    the last (the whole run_loop()); 0 allocations. The guard counts the
//    loop's thread (executive, vision, pose, filter, CAN link, board calls);
//    the host-sim camera's loader thread (the board's "DMA", frame file reads
//    into buffers allocated at open()) is not the flight code and not counted.
//  - Lock-step run: the RMSE per axis beats the paper's light-turbulence
//    figures (5.5 / 1.3 / 1.6 cm), filtered and raw; and the drogue is never
//    declared lost (a Tracking -> Detecting transition) on a frame where it is
//    in view (truth.csv: centre_visible and frac_inside >= thrC, the
//    definition aarvis-replay uses). That last check can be parked with
//    -DAARVIS_TEST_LIGHT_NO_LOSS=OFF (default ON; scenario_tests.cmake).
//
// One lock-step run serves all tests (rendering the scenario is most of the
// time): the scenario is rendered once per process into the build tree.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "aarvis/bsp/host_sim_board.hpp"
#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"
#include "aarvis/sim/truth_table.hpp"
#include "alloc_guard.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>
// clang-format off
#include <CppUTest/MemoryLeakWarningPlugin.h>
// clang-format on

using namespace aarvis;

namespace {
constexpr double kPaperRmseM[3] = {0.055, 0.013, 0.016};  // paper, light turbulence
constexpr double kThrC = 0.15;                            // tracker.thr_c of the board file

double wall_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct CycleLog {
  std::uint32_t frame = 0;
  bool fresh = false;
  bool fused = false;  // a measurement was fused (it may still be over the alert limit)
  bool loss = false;  // the executive counted a track loss in this cycle
};

struct Observed {
  const app::Firmware* fw = nullptr;
  std::uint32_t losses_seen = 0;
  std::vector<CycleLog> cycles;
};

void observe(const executive::CycleRecord& r, void* ctx) {
  auto* o = static_cast<Observed*>(ctx);
  const std::uint32_t losses = o->fw->executive().counters().track_losses;
  CycleLog c;
  c.frame = r.frame_sequence;
  c.fresh = r.frame == executive::FrameCondition::Fresh;
  c.fused = r.report.raw_fused;
  c.loss = losses != o->losses_seen;
  o->losses_seen = losses;
  if (o->cycles.size() < o->cycles.capacity()) o->cycles.push_back(c);
}

// truth.csv (sim::TruthTable): per frame, is the drogue in view (centre
// visible, frac_inside >= thrC)?
std::vector<bool> in_view_per_frame(const std::string& dir) {
  std::vector<bool> out;
  sim::TruthTable truth;
  io::ErrorText err;
  if (!truth.load((dir + "/truth.csv").c_str(), err, {"frac_inside", "centre_visible"}) ||
      !truth.has_column("frac_inside") || !truth.has_column("centre_visible")) {
    return out;
  }
  for (std::uint32_t k = 0; k < truth.rows(); ++k) {
    out.push_back(truth.value(k, "centre_visible") != 0.0 &&
                  truth.value(k, "frac_inside") >= kThrC);
  }
  return out;
}

struct LightRun {
  bool ok = false;
  std::string error;
  int scenario_frames = 0;
  double render_s = 0;
  double loop_s = 0;
  std::size_t allocations = 0;
  std::size_t alloc_bytes = 0;
  app::Summary summary;
  std::uint32_t cycles = 0;
  std::uint32_t overruns = 0;
  std::uint32_t fresh = 0;
  std::vector<bool> in_view;
  Observed obs;
};

void fly(LightRun& run) {
  const std::string dir = std::string(AARVIS_TEST_TMP) + "/light_scenario";
  const double t0 = wall_s();
  {
    sim::Options opt;
    opt.rate_hz = 60.0;  // the host-sim camera's rate (as aarvis-fw renders a named scenario)
    auto scenario = sim::Scenario::make("light", opt);
    run.scenario_frames = sim::write_scenario(*scenario, dir).frames;
  }
  run.render_s = wall_s() - t0;
  run.in_view = in_view_per_frame(dir);

  const std::string log = std::string(AARVIS_TEST_TMP) + "/light.candump.log";
  app::Options o;
  o.scenario = dir.c_str();
  o.can_log = log.c_str();
  o.lockstep = true;
  o.lockstep_counts_compute = false;  // pure virtual time: the same run on any machine
  o.quiet = true;
  auto fw_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw = &fw_owner->firmware;
  io::ErrorText err;
  if (!fw->init(o, err)) {
    run.error = err.c_str();
    return;
  }
  run.obs.fw = fw;
  run.obs.cycles.reserve(static_cast<std::size_t>(run.scenario_frames) + 1000);
  fw->set_observer(observe, &run.obs);
  const double t1 = wall_s();
  {
    aarvis::test::AllocGuard guard;  // from the first cycle to the last
    fw->run_loop();
    run.allocations = guard.allocations();
    run.alloc_bytes = guard.bytes();
  }
  run.loop_s = wall_s() - t1;
  run.summary = fw->summary();
  const executive::ExecutiveCounters& c = fw->executive().counters();
  run.cycles = c.cycles;
  run.overruns = c.cycle_overruns;
  run.fresh = c.fresh_frames;
  run.ok = true;
  const app::Summary& s = run.summary;
  std::printf(
      "\nlight scenario, lock-step: %d frames rendered in %.1f s, loop %.1f s; cycles %u, "
      "frames %u, measurements %u, detections %u, track losses %u; heap allocations in the "
      "loop %zu (%zu bytes)\n"
      "RMSE filtered x %.2f y %.2f z %.2f cm, raw x %.2f y %.2f z %.2f cm (paper 5.5 / 1.3 / "
      "1.6)\n",
      run.scenario_frames, run.render_s, run.loop_s, run.cycles, s.frames, s.measurements,
      s.detections, s.track_losses, run.allocations, run.alloc_bytes, 100 * s.rmse_filtered_m[0],
      100 * s.rmse_filtered_m[1], 100 * s.rmse_filtered_m[2], 100 * s.rmse_raw_m[0],
      100 * s.rmse_raw_m[1], 100 * s.rmse_raw_m[2]);
  for (const CycleLog& cl : run.obs.cycles) {
    if (!cl.loss) continue;
    const bool view = cl.frame < run.in_view.size() && run.in_view[cl.frame];
    std::printf("  track loss at frame %u (t = %.2f s), drogue %s\n", cl.frame, cl.frame / 60.0,
                view ? "in view" : "not in view");
  }
}

// The run, once per process. Its buffers live to the end of the process, so
// they are made outside CppUTest's per-test leak accounting (the allocation
// guard inside fly() is independent of it).
const LightRun& light_run() {
  static LightRun* run = nullptr;
  if (run != nullptr) return *run;
  MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads();
  run = new LightRun;  // never freed: process lifetime
  fly(*run);
  MemoryLeakWarningPlugin::restoreNewDeleteOverloads();
  return *run;
}
}  // namespace

TEST_GROUP(LightScenario){};

TEST(LightScenario, WholeLockStepRunAllocatesNothingFromTheFirstCycleToTheLast) {
  const LightRun& r = light_run();
  CHECK_TEXT(r.ok, r.error.c_str());
  CHECK_TRUE(r.scenario_frames > 2000);  // the whole approach, not a cut
  LONGS_EQUAL(0, r.allocations);
  // Every frame was processed, in order, and each produced what it counts.
  LONGS_EQUAL(r.scenario_frames, r.summary.frames);
  LONGS_EQUAL(r.cycles, r.obs.cycles.size());
  long valid = 0;
  long fresh = 0;
  for (const CycleLog& c : r.obs.cycles) {
    valid += c.fused ? 1 : 0;
    fresh += c.fresh ? 1 : 0;
  }
  LONGS_EQUAL(r.scenario_frames, fresh);
  LONGS_EQUAL(valid, r.summary.measurements);
  // A measurement on all but a handful of frames (the detections and losses).
  CHECK_TRUE(r.summary.measurements + 10 >= r.summary.frames);
  LONGS_EQUAL(0, r.overruns);
}

TEST(LightScenario, RmseBeatsThePapersLightTurbulenceFiguresOnEveryAxis) {
  const LightRun& r = light_run();
  CHECK_TEXT(r.ok, r.error.c_str());
  // The RMSE is over the frames published as valid: beyond ~6 m the
  // protection level passes the alert limit (docs/integrity.md), so a
  // quarter of the approach is not; most of it still is.
  CHECK_TRUE(2 * r.summary.truth_samples >= r.summary.frames);
  CHECK_TRUE(2 * r.summary.raw_samples >= r.summary.frames);
  for (int a = 0; a < 3; ++a) {
    CHECK_TRUE(std::isfinite(r.summary.rmse_filtered_m[a]));
    CHECK_TRUE(r.summary.rmse_filtered_m[a] < kPaperRmseM[a]);
    CHECK_TRUE(r.summary.rmse_raw_m[a] < kPaperRmseM[a]);
  }
}

#ifdef AARVIS_TEST_LIGHT_NO_LOSS
TEST(LightScenario, DrogueNeverDeclaredLostWhileInView) {
  const LightRun& r = light_run();
  CHECK_TEXT(r.ok, r.error.c_str());
  LONGS_EQUAL(r.scenario_frames, r.in_view.size());
  long in_view_losses = 0;
  for (const CycleLog& c : r.obs.cycles) {
    if (c.loss && c.frame < r.in_view.size() && r.in_view[c.frame]) ++in_view_losses;
  }
  LONGS_EQUAL(0, in_view_losses);
}
#endif
