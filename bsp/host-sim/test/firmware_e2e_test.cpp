// End to end on the host-sim board, lock-step: a synthetic scenario directory
// (written here) -> aarvis-fw's init and loop -> candump log -> ICD decode.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "aarvis/calibration/calibration.hpp"
#include "aarvis/can_link/can_link.hpp"
#include "aarvis/hal/sim/candump_can.hpp"
#include "aarvis/icd/messages.hpp"
#include "aarvis/io/pgm.hpp"
#include "aarvis/pipeline/probe_outline_monitor.hpp"
#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"
#include "alloc_guard.hpp"
#include "aarvis/bsp/host_sim_board.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;

namespace {
constexpr int kW = 640;
constexpr int kH = 480;
constexpr int kFrames = 90;

void write_image(const std::string& path, const std::vector<std::uint8_t>& px, int w, int h) {
  io::ErrorText err;
  CHECK_TEXT(
      io::write_pgm(path.c_str(), imaging::ConstImageU8(px.data(), w, h), err) == io::PgmStatus::Ok,
      err.c_str());
}

// A simulator scenario (a straight move towards the drogue at 400 mm/s, 60 Hz,
// kFrames frames) written as aarvis-sim writes it.
std::string make_scenario() {
  static bool done = false;
  std::string dir = std::string(AARVIS_TEST_TMP) + "/e2e_scenario";
  if (done) return dir;
  done = true;
  sim::Options opt;
  opt.rate_hz = 60.0;
  opt.duration_s = kFrames / 60.0;
  auto scenario = sim::Scenario::make("x-400", opt);
  const sim::WriteSummary w = sim::write_scenario(*scenario, dir);
  LONGS_EQUAL(kFrames, w.frames);
  return dir;
}

struct Recorder {
  std::vector<executive::PositionReport> reports;
};
void record(const executive::CycleRecord& r, void* ctx) {
  auto* rec = static_cast<Recorder*>(ctx);
  if (rec->reports.size() < rec->reports.capacity()) rec->reports.push_back(r.report);
}

// The strings must outlive the options.
app::Options options_for(const std::string& dir, const std::string& log) {
  app::Options o;
  o.scenario = dir.c_str();
  o.can_log = log.c_str();
  o.lockstep = true;
  o.lockstep_counts_compute = false;  // pure virtual time: independent of the machine's speed
  o.quiet = true;
  return o;
}
}  // namespace

TEST_GROUP(FirmwareE2e){};

TEST(FirmwareE2e, LockStepRunAllocatesNothingAndTheCanLogDecodesToThePipelineOutput) {
  const std::string dir = make_scenario();
  const std::string log = std::string(AARVIS_TEST_TMP) + "/e2e.candump.log";
  auto fw_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw = &fw_owner->firmware;
  io::ErrorText err;
  CHECK_TEXT(fw->init(options_for(dir, log), err), err.c_str());
  Recorder rec;
  rec.reports.reserve(1000);
  fw->set_observer(record, &rec);
  {
    aarvis::test::AllocGuard guard;
    fw->run_loop();
    LONGS_EQUAL(0, guard.allocations());
  }
  const app::Summary& s = fw->summary();
  LONGS_EQUAL(kFrames, s.frames);
  // Every frame measured valid but the power-up window's (the probe outline
  // is learned on the first kLearnFrames, the last of which is checked).
  LONGS_EQUAL(kFrames - (pipeline::ProbeOutlineMonitor::kLearnFrames - 1), s.measurements);
  LONGS_EQUAL(1, s.detections);
  CHECK_TRUE(s.truth_samples > 0);
  const executive::ExecutiveCounters& c = fw->executive().counters();
  LONGS_EQUAL(0, c.stale_frames);
  LONGS_EQUAL(0, c.cycle_overruns);
  LONGS_EQUAL(c.cycles, rec.reports.size());

  // Decode the log: every DROGUE_POS in order, E2E clean, equal to what the
  // executive published, at the ICD's resolution.
  std::ifstream in(log);
  std::string line;
  const icd::IdMap ids{0x300};
  icd::E2eChecker pos_check(icd::data_id(icd::MessageType::DroguePos), 0, 0);
  icd::E2eChecker raw_check(icd::data_id(icd::MessageType::DrogueRaw), 0, 0);
  std::size_t n = 0;
  std::size_t nraw = 0;
  int status_frames = 0;
  while (std::getline(in, line)) {
    hal::CanFrame f;
    CHECK_TEXT(hal::sim::parse_candump_line(line.c_str(), f), line.c_str());
    f.timestamp_ns = 0;
    icd::MessageType type{};
    CHECK_TRUE(ids.lookup(f.id, type));
    if (type == icd::MessageType::DroguePos) {
      CHECK_TRUE(pos_check.check(f).status == icd::E2eStatus::Ok);
      icd::DroguePos p;
      CHECK_TRUE(icd::decode(f, p) == icd::DecodeStatus::Ok);
      CHECK_TRUE(n < rec.reports.size());
      const executive::PositionReport& r = rec.reports[n];
      CHECK_EQUAL(r.filtered_valid, p.valid);
      CHECK_TRUE(can_link::to_icd(r.state) == p.state);
      CHECK_EQUAL(icd::quantize_position_m(r.filtered_m[0]), p.x_m);
      CHECK_EQUAL(icd::quantize_position_m(r.filtered_m[1]), p.y_m);
      CHECK_EQUAL(icd::quantize_position_m(r.filtered_m[2]), p.z_m);
      ++n;
    } else if (type == icd::MessageType::DrogueRaw) {
      CHECK_TRUE(raw_check.check(f).status == icd::E2eStatus::Ok);
      icd::DrogueRaw p;
      CHECK_TRUE(icd::decode(f, p) == icd::DecodeStatus::Ok);
      const executive::PositionReport& r = rec.reports[nraw];
      CHECK_EQUAL(r.raw_valid, p.valid);
      CHECK_EQUAL(icd::quantize_position_m(r.raw_m[2]), p.z_m);
      ++nraw;
    } else if (type == icd::MessageType::StatusA) {
      ++status_frames;
    }
  }
  LONGS_EQUAL(rec.reports.size(), n);
  LONGS_EQUAL(rec.reports.size(), nraw);
  LONGS_EQUAL(0, pos_check.counters().lost + pos_check.counters().repeated);
  LONGS_EQUAL(static_cast<long>(c.cycles / 12), status_frames);
}

// ICD 2 time sync through --can-in: the FC's clock is the log's time + kFcUs;
// TIME_SYNC k (every 100 ms) carries the FC's time of k - 1. Once two have
// paired, every DROGUE_TIME is on the FC's clock: its SampleTime is the FC's
// time at the frame's log time (lock-step: the log's time is the send time).
// The board used to stamp received frames with the log's relative time, so
// the offset came out a board start (1 s of lock-step clock) off.
TEST(FirmwareE2e, TimeSyncFromCanInPutsSampleTimeOnTheFlightControllersClock) {
  const std::string dir = make_scenario();
  const std::string log = std::string(AARVIS_TEST_TMP) + "/e2e_sync.candump.log";
  const std::string in_path = std::string(AARVIS_TEST_TMP) + "/e2e_sync.can_in.log";
  constexpr std::int64_t kFcUs = 7'000'000'000;  // the FC has been up ~2 h
  const icd::IdMap ids{0x300};
  {
    std::ofstream o(in_path);
    for (int k = 0; k < 14; ++k) {
      icd::TimeSync ts;
      ts.previous_tx_time_us = k == 0 ? 0U : static_cast<std::uint64_t>(kFcUs + (k - 1) * 100'000);
      hal::CanFrame f;
      icd::encode(ts, static_cast<std::uint8_t>(k & 0x0F), ids, f);
      char text[96];
      CHECK(hal::sim::format_candump_line(f, static_cast<std::int64_t>(k) * 100'000'000, "vcan0",
                                          text, sizeof text) > 0);
      o << text;  // the line ends in its newline
    }
  }
  app::Options opt = options_for(dir, log);
  opt.can_in = in_path.c_str();
  auto fw_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw = &fw_owner->firmware;
  io::ErrorText err;
  CHECK_TEXT(fw->init(opt, err), err.c_str());
  fw->run_loop();
  std::ifstream in(log);
  std::string line;
  int synced = 0, unsynced = 0;
  while (std::getline(in, line)) {
    hal::CanFrame f;
    CHECK_TEXT(hal::sim::parse_candump_line(line.c_str(), f), line.c_str());
    icd::MessageType type{};
    if (!ids.lookup(f.id, type) || type != icd::MessageType::DrogueTime) continue;
    icd::DrogueTime t;
    CHECK(icd::decode(f, t) == icd::DecodeStatus::Ok);
    if (t.sync != icd::TimeSyncState::Synced) {
      CHECK_EQUAL(0, synced);  // once synced, it stays synced within the run
      ++unsynced;
      continue;
    }
    ++synced;
    const auto want = static_cast<std::uint32_t>(
        static_cast<std::uint64_t>(kFcUs + f.timestamp_ns / 1000) & 0xFFFFFFFFU);
    const auto diff = static_cast<std::int32_t>(t.sample_time_us - want);
    CHECK_TEXT(diff >= -1000 && diff <= 1000, line.c_str());
  }
  // the pair (0, 1) is complete at 100 ms: the first 6-7 cycles are unsynced
  CHECK(unsynced >= 1 && unsynced <= 8);
  CHECK(synced >= kFrames - 8);
}

TEST(FirmwareE2e, BadConfigurationStopsBeforeTheLoop) {
  const std::string dir = make_scenario();
  const std::string bad = std::string(AARVIS_TEST_TMP) + "/bad.toml";
  {
    std::ifstream in(std::string(AARVIS_SOURCE_DIR) + "/bsp/host-sim/config.toml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.replace(text.find("thr_a = 50.0"), 12, "thr_a = -1.0");
    std::ofstream(bad) << text;
  }
  const std::string log = std::string(AARVIS_TEST_TMP) + "/bad.log";
  app::Options o = options_for(dir, log);
  o.config = bad.c_str();
  auto fw_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw = &fw_owner->firmware;
  io::ErrorText err;
  CHECK_FALSE(fw->init(o, err));
  STRCMP_CONTAINS("bad.toml", err.c_str());
  STRCMP_CONTAINS("tracker.thr_a", err.c_str());
}

TEST(FirmwareE2e, MissingCalibrationAndBadMaskAreNamed) {
  const std::string dir = std::string(AARVIS_TEST_TMP) + "/e2e_broken";
  const std::string log = std::string(AARVIS_TEST_TMP) + "/b.log";
  CHECK_EQUAL(0, std::system(("rm -rf '" + dir + "'").c_str()));
  ::mkdir(dir.c_str(), 0755);
  ::mkdir((dir + "/frames").c_str(), 0755);
  std::vector<std::uint8_t> px(kW * kH, 128);
  write_image(dir + "/frames/000000.pgm", px, kW, kH);
  auto fw_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw = &fw_owner->firmware;
  io::ErrorText err;
  CHECK_FALSE(fw->init(options_for(dir, log), err));
  STRCMP_CONTAINS("calib.yaml", err.c_str());
  STRCMP_CONTAINS("calibration", err.c_str());

  pose::CameraIntrinsics k;
  k.fx = k.fy = 1000.0;
  k.cx = 320.0;
  k.cy = 240.0;
  k.width = kW;
  k.height = kH;
  CHECK_TEXT(calibration::write_opencv_calibration((dir + "/calib.yaml").c_str(), k, err) ==
                 calibration::CalibrationStatus::Ok,
             err.c_str());
  std::vector<std::uint8_t> small(64 * 48, 0);
  write_image(dir + "/probe_mask.pgm", small, 64, 48);
  auto fw2_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw2 = &fw2_owner->firmware;
  CHECK_FALSE(fw2->init(options_for(dir, log), err));
  STRCMP_CONTAINS("probe_mask.pgm", err.c_str());
  STRCMP_CONTAINS("64x48", err.c_str());

  write_image(dir + "/probe_mask.pgm", px, kW, kH);
  ::mkdir((dir + "/templates").c_str(), 0755);
  auto fw3_owner = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware* fw3 = &fw3_owner->firmware;
  CHECK_FALSE(fw3->init(options_for(dir, log), err));
  STRCMP_CONTAINS("no .pgm template", err.c_str());
}

TEST(FirmwareE2e, OptionErrors) {
  app::Options o;
  io::ErrorText err;
  char a0[] = "aarvis-fw";
  char a1[] = "--bogus";
  char* argv1[] = {a0, a1};
  LONGS_EQUAL(1, app::parse_options(2, argv1, o, err));
  STRCMP_CONTAINS("--bogus", err.c_str());
  char d[] = "--duration";
  char dv[] = "nan";
  char s[] = "--scenario";
  char sv[] = "x";
  char* argv2[] = {a0, s, sv, d, dv};
  app::Options o2;
  LONGS_EQUAL(1, app::parse_options(5, argv2, o2, err));
  STRCMP_CONTAINS("--duration", err.c_str());
  // The host-sim board needs a scenario: a usage error, before any init.
  char* argv3[] = {a0};
  app::Options o3;
  LONGS_EQUAL(0, app::parse_options(1, argv3, o3, err));
  const bsp::HostSimBoard board;
  LONGS_EQUAL(1, board.check_options(o3, err));
  STRCMP_CONTAINS("--scenario", err.c_str());
}

TEST(FirmwareE2e, ABoardNamedThatIsNotThisExecutablesIsRefused) {
  const std::string log = std::string(AARVIS_TEST_TMP) + "/wrong-board.log";
  const std::string dir = make_scenario();
  app::Options o = options_for(dir, log);
  o.board = "arm64-mc";
  auto owner = std::make_unique<bsp::HostSimFirmware>();
  io::ErrorText err;
  CHECK_FALSE(owner->firmware.init(o, err));
  STRCMP_CONTAINS("--board arm64-mc", err.c_str());
  STRCMP_CONTAINS("host-sim", err.c_str());
}

TEST(FirmwareE2e, TwoFirmwareInstancesShareNoPipeline) {
  // Each Firmware owns its topology: a second instance initialised on the
  // same scenario leaves the first one's pipeline (templates) untouched.
  const std::string dir = make_scenario();
  const std::string log_a = std::string(AARVIS_TEST_TMP) + "/two-a.log";
  const std::string log_b = std::string(AARVIS_TEST_TMP) + "/two-b.log";
  auto a = std::make_unique<bsp::HostSimFirmware>();
  auto b = std::make_unique<bsp::HostSimFirmware>();
  io::ErrorText err;
  CHECK_TEXT(a->firmware.init(options_for(dir, log_a), err), err.c_str());
  const pipeline::PipelineReport* ra = &a->firmware.pipeline_report();
  CHECK_TEXT(b->firmware.init(options_for(dir, log_b), err), err.c_str());
  CHECK_TRUE(ra != &b->firmware.pipeline_report());
  a->firmware.run_loop();
  b->firmware.run_loop();
  LONGS_EQUAL(a->firmware.summary().measurements, b->firmware.summary().measurements);
  LONGS_EQUAL(kFrames, a->firmware.summary().frames);
}

// ---- issue 19 ----

TEST(FirmwareE2e, ACanLogThatCouldNotBeWrittenFailsTheRunWithTheLinesLost) {
  // /dev/full: a full disk. The run used to print "send failures 0 ... CAN
  // log written to" and exit 0 with nothing in the log.
  const std::string dir = make_scenario();
  auto owner = std::make_unique<bsp::HostSimFirmware>();
  io::ErrorText err;
  CHECK_TEXT(owner->firmware.init(options_for(dir, "/dev/full"), err), err.c_str());
  owner->firmware.run_loop();
  const hal::sim::CanLogCounters* c = owner->board.can_log_counters();
  CHECK_TRUE(c != nullptr);
  CHECK_TRUE(c->lines_queued > 0);
  LONGS_EQUAL(0, c->lines_written);
  CHECK_EQUAL(c->lines_queued, c->lines_lost);
  CHECK_FALSE(owner->board.outputs_complete(err));
  STRCMP_CONTAINS("/dev/full: CAN log incomplete: ", err.c_str());
  STRCMP_CONTAINS(" lines lost (No space left on device)", err.c_str());

  // The executable's exit code: 1, after the summary.
  const std::string scenario = dir;
  std::vector<std::string> args = {"aarvis-fw", "--scenario", scenario, "--lockstep",
                                   "--quiet",   "--can-log",  "/dev/full"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  auto board = std::make_unique<bsp::HostSimBoard>();
  LONGS_EQUAL(1, app::run(static_cast<int>(argv.size()), argv.data(), *board));

  // And a log that was written whole is complete.
  const std::string log = std::string(AARVIS_TEST_TMP) + "/complete.log";
  auto ok = std::make_unique<bsp::HostSimFirmware>();
  CHECK_TEXT(ok->firmware.init(options_for(dir, log), err), err.c_str());
  ok->firmware.run_loop();
  CHECK_TEXT(ok->board.outputs_complete(err), err.c_str());
  CHECK_EQUAL(ok->board.can_log_counters()->lines_queued,
              ok->board.can_log_counters()->lines_written);
}

TEST(FirmwareE2e, DurationAndPathOptionsAreRangeChecked) {
  char a0[] = "aarvis-fw";
  char s[] = "--scenario";
  char sv[] = "x";
  io::ErrorText err;
  // 1e300 s used to run "cycles 0" and exit 0.
  char d[] = "--duration";
  char huge[] = "1e300";
  char* argv1[] = {a0, s, sv, d, huge};
  app::Options o1;
  LONGS_EQUAL(1, app::parse_options(5, argv1, o1, err));
  STRCMP_CONTAINS("--duration: 1e300 s is out of range (0, 2592000] s", err.c_str());
  char month[] = "2592000";
  char* argv2[] = {a0, s, sv, d, month};
  app::Options o2;
  LONGS_EQUAL(0, app::parse_options(5, argv2, o2, err));
  // An empty path named nothing ("CAN log written to ").
  char l[] = "--can-log";
  char empty[] = "";
  char* argv3[] = {a0, s, sv, l, empty};
  app::Options o3;
  LONGS_EQUAL(1, app::parse_options(5, argv3, o3, err));
  STRCMP_CONTAINS("--can-log: empty value", err.c_str());
}
