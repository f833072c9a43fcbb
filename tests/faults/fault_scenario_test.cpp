// Fault injection scenario tests (docs/faults.md): the firmware
// flies 7 s of x-400 (6.5 m to 3.8 m, where the protection level leaves the
// output valid: at the light approach's 7.6 m it is mostly over the alert
// limit, docs/integrity.md) in lock-step on the host-sim board with one
// fault script per test (aarvis-fw --faults); the CAN log is
// decoded with the ICD decoder and checked against truth.csv and against
// what the script injected. For every fault:
//  - no DROGUE_POS flagged valid is more than 25 cm from the truth;
//  - the loop never stops: cycles + skipped periods = the fault-free run's;
//  - coasting never lasts longer than the configured coast time;
//  - the counters in STATUS_A/B equal the injected counts;
//  - the fault's status bit is set, then cleared: the last STATUS_A is clean
//    and the last frame's DROGUE_POS is tracking again (recovery).
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "aarvis/hal/sim/candump_can.hpp"
#include "aarvis/icd/e2e.hpp"
#include "aarvis/icd/messages.hpp"
#include "aarvis/pipeline/probe_outline_monitor.hpp"
#include "aarvis/sim/faults.hpp"
#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"
#include "aarvis/sim/truth_table.hpp"
#include "aarvis/bsp/host_sim_board.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>
// After TestHarness.h (it needs SimpleString).
#include <CppUTest/MemoryLeakWarningPlugin.h>

using namespace aarvis;

namespace {
constexpr int kFrames = 420;        // 7 s of x-400 at 60 Hz
constexpr double kMaxError = 0.25;  // m: no valid DROGUE_POS farther from the truth
constexpr double kCoastS = 0.5;     // filter.coast_time_ms of bsp/host-sim/config.toml
constexpr int kStatusCycles = 12;   // loop.status_rate_hz = 5
constexpr std::int64_t kPeriodNs = 16'666'667;

// The scenario and the fault-free run are made once and kept for the whole
// executable: outside CppUTest's per-test leak accounting.
struct LeakCheckOff {
  LeakCheckOff() { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  ~LeakCheckOff() { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
  LeakCheckOff(const LeakCheckOff&) = delete;
  LeakCheckOff& operator=(const LeakCheckOff&) = delete;
};

const std::string& scenario_dir() {
  static std::string* cached = nullptr;
  if (cached != nullptr) return *cached;
  LeakCheckOff off;
  cached = new std::string(std::string(AARVIS_TEST_TMP) + "/fault_scenario_x400");
  const std::string& dir = *cached;
  struct stat st {};
  const std::string last =
      dir + "/frames/" + std::to_string(100000 + kFrames - 1).substr(1) + ".pgm";
  if (::stat(last.c_str(), &st) != 0) {
    sim::Options opt;
    opt.rate_hz = 60.0;
    opt.duration_s = kFrames / 60.0;
    auto scenario = sim::Scenario::make("x-400", opt);
    const sim::WriteSummary w = sim::write_scenario(*scenario, dir);
    LONGS_EQUAL(kFrames, w.frames);
  }
  return dir;
}

struct Pos {
  double t = 0.0;  // s, board clock since start (= truth time in lock-step)
  icd::DroguePos p;
};
struct Status {
  double t = 0.0;
  icd::StatusA a;
  icd::StatusB b;
};

struct Run {
  app::Summary summary;
  std::uint32_t cycles = 0;
  std::uint32_t skipped = 0;
  std::uint32_t cycle_overruns = 0;
  std::uint32_t budget_overruns[executive::kStageCount] = {};
  std::uint32_t missing = 0;
  std::uint32_t repeated = 0;
  std::uint32_t camera_faults = 0;
  std::uint32_t wrong_format = 0;
  std::uint32_t unusable = 0;
  std::uint32_t sequence_gaps = 0;
  std::uint32_t detections = 0;
  std::uint32_t lost_resets = 0;
  sim::FaultTally tally;
  std::vector<Pos> pos;
  std::vector<Status> status;
  int logged = 0;  // frames in the CAN log
  icd::E2eCounters pos_e2e;
  double max_error = 0.0;
  int valid = 0;
  int lost = 0;
  int standby = 0;
  double longest_coast = 0.0;  // s from the last tracking DROGUE_POS
};

// Flies the scenario with `script` (empty: no --faults) and decodes the log.
Run fly(const std::string& name, const std::string& script) {
  const std::string dir = scenario_dir();
  const std::string log = std::string(AARVIS_TEST_TMP) + "/" + name + ".candump.log";
  const std::string faults = std::string(AARVIS_TEST_TMP) + "/" + name + ".faults";
  if (!script.empty()) std::ofstream(faults) << script;
  app::Options o;
  o.scenario = dir.c_str();
  o.can_log = log.c_str();
  o.lockstep = true;
  o.lockstep_counts_compute = false;  // pure virtual time: the same run on any machine
  o.quiet = true;
  o.faults = script.empty() ? nullptr : faults.c_str();
  auto fw_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw = &fw_owner->firmware;
  io::ErrorText err;
  CHECK_TEXT(fw->init(o, err), err.c_str());
  fw->run_loop();
  Run r;
  r.summary = fw->summary();
  const executive::ExecutiveCounters& c = fw->executive().counters();
  r.cycles = c.cycles;
  r.skipped = c.skipped_periods;
  r.cycle_overruns = c.cycle_overruns;
  for (int s = 0; s < executive::kStageCount; ++s) r.budget_overruns[s] = c.budget_overruns[s];
  r.missing = c.missing_frames;
  r.repeated = c.repeated_frames;
  r.camera_faults = c.camera_faults;
  r.wrong_format = c.wrong_format_frames;
  r.unusable = c.unusable_frames;
  r.sequence_gaps = c.sequence_gaps;
  r.detections = c.detections;
  r.lost_resets = c.lost_resets;
  if (fw_owner->board.fault_tally() != nullptr) r.tally = *fw_owner->board.fault_tally();

  sim::TruthTable truth;
  CHECK_TEXT(truth.load((dir + "/truth.csv").c_str(), err), err.c_str());
  const icd::IdMap ids{0x300};
  icd::E2eChecker pos_check(icd::data_id(icd::MessageType::DroguePos), kPeriodNs, 0);
  std::ifstream in(log);
  std::string line;
  Status pending;
  double last_tracking = -1.0;
  while (std::getline(in, line)) {
    hal::CanFrame f;
    CHECK_TEXT(hal::sim::parse_candump_line(line.c_str(), f), line.c_str());
    ++r.logged;
    const double t = static_cast<double>(f.timestamp_ns) * 1e-9;
    icd::MessageType type{};
    CHECK_TRUE(ids.lookup(f.id, type));
    if (type == icd::MessageType::DroguePos) {
      (void)pos_check.check(f);
      Pos p;
      p.t = t;
      CHECK_TRUE(icd::decode(f, p.p) == icd::DecodeStatus::Ok);
      r.pos.push_back(p);
      if (p.p.state == icd::TrackState::Tracking) last_tracking = t;
      if (p.p.state == icd::TrackState::Lost) ++r.lost;
      if (p.p.state == icd::TrackState::Standby) ++r.standby;
      if (p.p.state == icd::TrackState::Coasting && last_tracking >= 0.0 &&
          t - last_tracking > r.longest_coast) {
        r.longest_coast = t - last_tracking;
      }
      if (p.p.valid) {
        // Valid means tracking or coasting (docs/icd.md).
        CHECK_TRUE(p.p.state == icd::TrackState::Tracking ||
                   p.p.state == icd::TrackState::Coasting);
        double xyz[3];
        if (!truth.at_time(t, xyz)) {
          // After the last truth row (the last frames' send and the cycle
          // after them, < 3 periods): hold the last row.
          const double end = (truth.rows() - 1) / 60.0;
          CHECK_TEXT(t >= end && t < end + 3.0 / 60.0, std::to_string(t).c_str());
          CHECK_TRUE(truth.row(truth.rows() - 1, xyz));
        }
        const double e = std::sqrt((p.p.x_m - xyz[0]) * (p.p.x_m - xyz[0]) +
                                   (p.p.y_m - xyz[1]) * (p.p.y_m - xyz[1]) +
                                   (p.p.z_m - xyz[2]) * (p.p.z_m - xyz[2]));
        if (e > r.max_error) r.max_error = e;
        ++r.valid;
      }
    } else if (type == icd::MessageType::StatusA) {
      pending = Status{};
      pending.t = t;
      CHECK_TRUE(icd::decode(f, pending.a) == icd::DecodeStatus::Ok);
    } else if (type == icd::MessageType::StatusB) {
      CHECK_TRUE(icd::decode(f, pending.b) == icd::DecodeStatus::Ok);
      r.status.push_back(pending);
    }
  }
  r.pos_e2e = pos_check.counters();
  return r;
}

const Run& clean() {
  static Run* run = nullptr;
  if (run == nullptr) {
    (void)scenario_dir();
    LeakCheckOff off;
    run = new Run(fly("clean", ""));
  }
  return *run;
}

// Frames the firmware means to send in `cycles` cycles: 7 per cycle (POS,
// QUALITY, CRITERIA, RAW, INTEGRITY, VEL, TIME), 4 per STATUS (A, B, C,
// NODE_STATUS): ICD 2.
int expected_frames(std::uint32_t cycles) {
  return static_cast<int>(7 * cycles + 4 * (cycles / kStatusCycles));
}

// What every run must show, whatever the fault.
void check_invariants(const Run& r) {
  const Run& c = clean();
  CHECK_TEXT(r.max_error <= kMaxError, "a valid DROGUE_POS is more than 25 cm from the truth");
  // The loop never stopped: every period boundary of the scenario was run or skipped.
  LONGS_EQUAL(c.cycles + c.skipped, r.cycles + r.skipped);
  LONGS_EQUAL(r.cycles, r.pos.size() + r.pos_e2e.lost);  // a DROGUE_POS per cycle, or counted lost
  LONGS_EQUAL(0, r.pos_e2e.repeated);
  CHECK_TRUE(r.longest_coast <= kCoastS + 1e-6);
  LONGS_EQUAL(0, r.standby);
  CHECK_FALSE(r.status.empty());
  const Status& last = r.status.back();
  LONGS_EQUAL(0, last.a.health);  // recovered: no fault in the last interval
  CHECK_TRUE(last.a.tracking_enabled);
  // The last frame's cycle tracks (the cycle after it, which finds the
  // scenario over, coasts).
  CHECK_TRUE(r.pos.size() >= 2);
  CHECK_TRUE(r.pos[r.pos.size() - 2].p.state == icd::TrackState::Tracking);
}

// The first STATUS_A after board time t, and whether any STATUS_A in
// [t0, t1] has `bit`.
bool bit_seen(const Run& r, std::uint8_t bit, double t0, double t1) {
  for (const Status& s : r.status) {
    if (s.t >= t0 && s.t <= t1 && (s.a.health & bit) != 0) return true;
  }
  return false;
}
double frame_time(std::uint32_t k) { return k / 60.0; }
std::uint32_t injected(const Run& r, sim::FaultKind k) {
  return r.tally.injected[static_cast<int>(k)];
}
}  // namespace

TEST_GROUP(Faults){};

TEST(Faults, CleanRunIsTheReference) {
  const Run& c = clean();
  check_invariants(c);
  LONGS_EQUAL(kFrames, c.summary.frames);
  // The one cycle after the last frame finds no frame (the scenario is over).
  LONGS_EQUAL(1, c.missing);
  LONGS_EQUAL(1, c.camera_faults);
  LONGS_EQUAL(0, c.repeated + c.wrong_format + c.unusable + c.sequence_gaps + c.skipped);
  LONGS_EQUAL(0, c.lost);
  LONGS_EQUAL(expected_frames(c.cycles), c.logged);
  // Tracking nearly from the first frame after the power-up window (the
  // probe outline's learning, docs/integrity.md).
  CHECK_TRUE(c.valid > kFrames - 10 - aarvis::pipeline::ProbeOutlineMonitor::kLearnFrames);
  for (const Status& s : c.status) LONGS_EQUAL(0, s.a.health);
  LONGS_EQUAL(0, c.status.back().a.dropped_frames);
  LONGS_EQUAL(0, c.status.back().b.can_errors);
}

TEST(Faults, ShortCameraTimeoutCoastsWithinTheCoastTime) {
  const Run r = fly("timeout_short", "camera_timeout 150 12\n");
  check_invariants(r);
  LONGS_EQUAL(12, injected(r, sim::FaultKind::CameraTimeout));
  LONGS_EQUAL(12, r.missing - clean().missing);
  LONGS_EQUAL(12, r.camera_faults - clean().camera_faults);
  LONGS_EQUAL(0, r.sequence_gaps);  // the sensor stalled: no frame was lost
  LONGS_EQUAL(0, r.status.back().a.dropped_frames);
  LONGS_EQUAL(0, r.lost);  // 200 ms < the 500 ms coast time
  CHECK_TRUE(bit_seen(r, icd::health::kCameraFault, frame_time(150), frame_time(162) + 0.2));
  // Coasting through the gap (valid only while the prediction's protection
  // level is within the alert limit: at 7.5 m, where this happens, it is
  // not for long; docs/integrity.md).
  int coasting = 0;
  for (const Pos& p : r.pos) {
    if (p.p.state == icd::TrackState::Coasting) ++coasting;
  }
  CHECK_TRUE(coasting >= 12);
}

TEST(Faults, LongCameraTimeoutGoesLostAfterTheCoastTimeThenRecovers) {
  const Run r = fly("timeout_long", "camera_timeout 150 45\n");
  check_invariants(r);
  LONGS_EQUAL(45, r.missing - clean().missing);
  LONGS_EQUAL(45, r.camera_faults - clean().camera_faults);
  // 750 ms without frames: coasting for at most 500 ms, then Lost (not valid).
  CHECK_TRUE(r.lost > 0);
  CHECK_TRUE(r.lost <= 45 - 29);
  // Lost sent the pipeline back to detection (a 750 ms old track is not
  // resumed); it re-detected once the camera returned.
  LONGS_EQUAL(1, r.lost_resets);
  CHECK_TRUE(r.detections >= clean().detections + 1);
}

TEST(Faults, DroppedFramesAreSequenceGapsInDroppedFrames) {
  const Run r = fly("drop", "drop_frames 150 3\ndrop_frames 250 5\n");
  check_invariants(r);
  LONGS_EQUAL(8, injected(r, sim::FaultKind::DropFrames));
  LONGS_EQUAL(8, r.missing - clean().missing);
  LONGS_EQUAL(8, r.sequence_gaps);
  LONGS_EQUAL(8, r.status.back().a.dropped_frames);
  CHECK_TRUE(bit_seen(r, icd::health::kCameraFault, frame_time(150), frame_time(153) + 0.2));
}

TEST(Faults, RepeatedFrameIsStaleAndNotProcessedTwice) {
  const Run r = fly("repeat", "repeat_frame 150 1\nrepeat_frame 200 2\n");
  check_invariants(r);
  LONGS_EQUAL(3, injected(r, sim::FaultKind::RepeatFrame));
  LONGS_EQUAL(3, r.repeated);
  LONGS_EQUAL(kFrames - 3, r.summary.frames);
  LONGS_EQUAL(3, r.status.back().a.dropped_frames);  // the frames the repeats replaced
  CHECK_TRUE(bit_seen(r, icd::health::kFrameStale, frame_time(150), frame_time(151) + 0.2));
}

TEST(Faults, WrongSizeFramesAreRefusedByTheExecutive) {
  const Run r = fly("wrong_size", "wrong_size 150 2\n");
  check_invariants(r);
  LONGS_EQUAL(2, injected(r, sim::FaultKind::WrongSize));
  LONGS_EQUAL(2, r.wrong_format);
  LONGS_EQUAL(2, r.camera_faults - clean().camera_faults);
  LONGS_EQUAL(2, r.status.back().a.dropped_frames);
  CHECK_TRUE(bit_seen(r, icd::health::kCameraFault, frame_time(150), frame_time(152) + 0.2));
}

TEST(Faults, BlackAndSaturatedFramesAreUnusable) {
  const Run r = fly("black_saturated", "black_frame 150 3\nsaturated_frame 250 2\n");
  check_invariants(r);
  LONGS_EQUAL(3, injected(r, sim::FaultKind::BlackFrame));
  LONGS_EQUAL(2, injected(r, sim::FaultKind::SaturatedFrame));
  LONGS_EQUAL(5, r.unusable);
  LONGS_EQUAL(kFrames - 5, r.summary.frames);
  LONGS_EQUAL(5, r.status.back().a.dropped_frames);
  CHECK_TRUE(bit_seen(r, icd::health::kCameraFault, frame_time(150), frame_time(153) + 0.2));
  CHECK_TRUE(bit_seen(r, icd::health::kCameraFault, frame_time(250), frame_time(252) + 0.2));
}

TEST(Faults, FlashFramesNeverGiveAWrongValidPosition) {
  // A flash reaches the vision pipeline (most pixels are not saturated):
  // the tracker's criteria, or the gain-bias model, must cope.
  const Run r = fly("flash", "flash_frame 150 1\nflash_frame 250 3\n");
  check_invariants(r);
  LONGS_EQUAL(4, injected(r, sim::FaultKind::FlashFrame));
  LONGS_EQUAL(0, r.unusable);
}

TEST(Faults, TxQueueFullDropsExactlyTheRefusedFramesAndIsReported) {
  const Run r = fly("tx_full", "can_tx_queue_full 150 5\n");
  check_invariants(r);
  LONGS_EQUAL(5, r.tally.can_refused);
  LONGS_EQUAL(expected_frames(r.cycles) - 5, r.logged);
  LONGS_EQUAL(5, r.status.back().b.can_errors);
  CHECK_TRUE(bit_seen(r, icd::health::kCanDegraded, frame_time(150), frame_time(150) + 0.25));
}

TEST(Faults, ErrorPassiveLosesNothingButIsReported) {
  const Run r = fly("error_passive", "can_error_passive 150 30\n");
  check_invariants(r);
  LONGS_EQUAL(30, injected(r, sim::FaultKind::CanErrorPassive));
  LONGS_EQUAL(expected_frames(r.cycles), r.logged);
  LONGS_EQUAL(0, r.status.back().b.can_errors);
  CHECK_TRUE(bit_seen(r, icd::health::kCanDegraded, frame_time(150), frame_time(180) + 0.2));
}

TEST(Faults, BusOffDropsEverythingThenRecovers) {
  const Run r = fly("bus_off", "can_bus_off 150 20\n");
  check_invariants(r);
  LONGS_EQUAL(20, injected(r, sim::FaultKind::CanBusOff));
  LONGS_EQUAL(1, r.tally.bus_off_events);
  const int refused = static_cast<int>(r.tally.can_refused);
  // 20 cycles of 7 frames, plus the STATUS frames that fell in them.
  CHECK_TRUE(refused == 140 || refused == 144 || refused == 148);
  LONGS_EQUAL(expected_frames(r.cycles) - refused, r.logged);
  LONGS_EQUAL(20, r.pos_e2e.lost);  // the receiver sees the 20 missing DROGUE_POS
  LONGS_EQUAL(refused, r.status.back().b.can_errors);
  // The first STATUS after recovery reports it.
  CHECK_TRUE(bit_seen(r, icd::health::kCanDegraded, frame_time(150), frame_time(170) + 0.2));
}

TEST(Faults, SlowStageOverrunsAndSkipsExactly) {
  const Run r = fly("slow", "slow_stage 150 1 40\nslow_stage 300 1 25\n");
  check_invariants(r);
  LONGS_EQUAL(2, r.tally.stalls);
  LONGS_EQUAL(2, r.cycle_overruns);
  LONGS_EQUAL(2, r.budget_overruns[executive::kDetectTrack]);
  // 40 ms from the deadline ends in the third period after: 2 skipped;
  // 25 ms: 1 skipped.
  LONGS_EQUAL(3, r.skipped);
  LONGS_EQUAL(clean().cycles - 3, r.cycles);
  const Status& last = r.status.back();
  LONGS_EQUAL(2 + 3, last.a.timing_slips);  // budget overruns + skipped periods
  LONGS_EQUAL(3, last.a.dropped_frames);  // the frames of the skipped periods
  CHECK_TRUE(bit_seen(r, icd::health::kCycleOverrun, frame_time(150), frame_time(153) + 0.2));
}

TEST(Faults, BadCommandsAreCountedAndNeverActedOn) {
  const Run r =
      fly("commands", "command_bad_crc 100 3\ncommand_old_counter 180 4\ncommand_bad_mode 260 2\n");
  check_invariants(r);  // includes: never in standby
  LONGS_EQUAL(3, r.tally.good_commands);
  LONGS_EQUAL(3 + 4 + 2, injected(r, sim::FaultKind::CommandBadCrc) +
                             injected(r, sim::FaultKind::CommandOldCounter) +
                             injected(r, sim::FaultKind::CommandBadMode));
  const Status& last = r.status.back();
  LONGS_EQUAL(3, last.b.commands_accepted);
  LONGS_EQUAL(9, last.b.commands_rejected);
  for (const Status& s : r.status) CHECK_TRUE(s.a.tracking_enabled);
  CHECK_TRUE(bit_seen(r, icd::health::kCommandReject, frame_time(100), frame_time(101) + 0.25));
  CHECK_TRUE(bit_seen(r, icd::health::kCommandReject, frame_time(260), frame_time(261) + 0.25));
}

TEST(Faults, BadFaultScriptStopsInitNamingTheLine) {
  const std::string dir = scenario_dir();
  const std::string faults = std::string(AARVIS_TEST_TMP) + "/bad.faults";
  std::ofstream(faults) << "camera_timeout 1 1\nbus_off 3 4\n";
  app::Options o;
  o.scenario = dir.c_str();
  o.can_log = "/dev/null";
  o.lockstep = true;
  o.quiet = true;
  o.faults = faults.c_str();
  auto fw_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw = &fw_owner->firmware;
  io::ErrorText err;
  CHECK_FALSE(fw->init(o, err));
  STRCMP_CONTAINS("bad.faults:2: unknown fault 'bus_off'", err.c_str());
}
