// aarvis-replay --recording: a host-sim lock-step run with the recorder on
// is reproduced cycle for cycle, CAN frame for CAN frame; a truncated copy
// reports the truncation and reproduces the cycles before it; another
// configuration is named and the first difference located.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "aarvis/bsp/host_sim_board.hpp"
#include "aarvis/hal/sim/candump_can.hpp"
#include "aarvis/icd/messages.hpp"
#include "aarvis/recorder/format.hpp"
#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"
#include "recording.hpp"
#include "replay.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;
namespace fs = std::filesystem;

namespace {

constexpr int kRecFrames = 60;

std::string tmp(const std::string& name) { return std::string(AARVIS_TEST_TMP) + "/" + name; }

std::string text_of(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  CHECK_TEXT(at != std::string::npos, from.c_str());
  return s.replace(at, from.size(), to);
}

// One recorded lock-step run of a short scenario (made once). The paths are
// built on each call: a static std::string would count as a leak.
struct Run {
  std::string scenario = tmp("rec_scenario");
  std::string config = tmp("rec_config.toml");
  std::string dir = tmp("rec_recording");
  std::uint32_t cycles = 0;
};

Run recorded_run() {
  static std::uint32_t cycles = 0;
  Run run;
  run.cycles = cycles;
  static bool done = false;
  if (done) return run;
  done = true;
  sim::Options opt;
  opt.rate_hz = 60.0;
  opt.duration_s = kRecFrames / 60.0;
  auto scenario = sim::Scenario::make("x-400", opt);
  LONGS_EQUAL(kRecFrames, sim::write_scenario(*scenario, run.scenario).frames);
  std::string cfg = text_of(std::string(AARVIS_SOURCE_DIR) + "/bsp/host-sim/config.toml");
  cfg = replaced(cfg, "[recorder]                      # the flight recorder",
                 "[recorder]  # on, for the test");
  cfg = replaced(cfg, "enabled = false                 # start/stop", "enabled = true  # start");
  cfg = replaced(cfg, "\"{scenario}/recordings\"", "\"" + run.dir + "\"");
  std::ofstream(run.config, std::ios::binary) << cfg;
  fs::remove_all(run.dir);
  const auto host = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware& fw = host->firmware;
  app::Options o;
  o.scenario = run.scenario.c_str();
  o.config = run.config.c_str();
  const std::string log = tmp("rec_fw.candump.log");
  o.can_log = log.c_str();
  o.lockstep = true;
  o.lockstep_counts_compute = false;
  o.quiet = true;
  io::ErrorText err;
  CHECK_TEXT(fw.init(o, err), err.c_str());
  CHECK_TRUE(fw.recorder().active());
  fw.run_loop();
  run.cycles = cycles = fw.summary().cycles;
  LONGS_EQUAL(0, fw.recorder().counters().dropped);
  LONGS_EQUAL(run.cycles, fw.recorder().counters().written);
  return run;
}

std::string only_segment(const std::string& dir) {
  std::string found;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::uint32_t r = 0;
    std::uint32_t s = 0;
    if (recorder::parse_segment_name(e.path().filename().c_str(), r, s)) found = e.path().string();
  }
  CHECK_FALSE(found.empty());
  return found;
}

}  // namespace

TEST_GROUP(Recording){};

TEST(Recording, ALockStepRunWithTheRecorderOnIsReproducedEveryCycleBitForBit) {
  const Run run = recorded_run();
  CHECK_TRUE(run.cycles >= kRecFrames - 2);
  replay::RecordingOptions ro;
  ro.dir = run.dir;
  ro.progress = false;
  const replay::RecordingResult r = replay::replay_recording(ro);
  STRCMP_EQUAL("", r.error.c_str());
  STRCMP_EQUAL("", r.stopped.c_str());
  LONGS_EQUAL(run.cycles, r.cycles);
  LONGS_EQUAL(run.cycles, r.identical);
  CHECK_FALSE(r.differs);
  CHECK_FALSE(r.config_hash_differs);
  STRCMP_EQUAL(r.build_here.c_str(), r.build_recorded.c_str());
  const std::string s = replay::format_recording_summary(r);
  CHECK_TRUE(s.find("reproduced " + std::to_string(run.cycles) + " of " +
                    std::to_string(run.cycles) + " cycles") != std::string::npos);
}

// The "ID#DATA" of every line of a candump -l log, in order (the stamps and
// the interface name are the writer's own).
std::string frames_of(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::string out;
  while (std::getline(f, line)) {
    const auto at = line.rfind(' ');
    if (at != std::string::npos) out += line.substr(at + 1) + "\n";
  }
  return out;
}

TEST(Recording, TheReplaysCanLogEqualsTheFirmwaresOwnFrameForFrame) {
  const Run run = recorded_run();
  replay::RecordingOptions ro;
  ro.dir = run.dir;
  ro.progress = false;
  ro.can_log = tmp("rec_replayed.candump.log");
  fs::remove(ro.can_log);
  const replay::RecordingResult r = replay::replay_recording(ro);
  CHECK_FALSE(r.differs);
  const std::string recorded = frames_of(tmp("rec_fw.candump.log"));
  const std::string replayed = frames_of(ro.can_log);
  // at least DROGUE_POS every cycle
  CHECK_TRUE(std::count(recorded.begin(), recorded.end(), '\n') >= static_cast<long>(run.cycles));
  STRCMP_EQUAL(recorded.c_str(), replayed.c_str());
}

TEST(Recording, ACanLogThatCannotBeWrittenIsANamedError) {
  const Run run = recorded_run();
  replay::RecordingOptions ro;
  ro.dir = run.dir;
  ro.progress = false;
  ro.can_log = tmp("no-such-folder/replayed.candump.log");
  try {
    (void)replay::replay_recording(ro);
    FAIL("no error for a CAN log in a missing folder");
  } catch (const replay::InputError& e) {
    const std::string what = e.what();
    CHECK_TEXT(what.find(ro.can_log + ": cannot write the CAN log") != std::string::npos,
               what.c_str());
  }
}

TEST(Recording, ATruncatedCopyReportsTheTruncationAndReproducesTheCyclesBeforeIt) {
  const Run run = recorded_run();
  const std::string cut = tmp("rec_truncated");
  fs::remove_all(cut);
  fs::create_directories(cut);
  const std::string seg = only_segment(run.dir);
  const std::string copy = cut + "/" + fs::path(seg).filename().string();
  std::string bytes = text_of(seg);
  // Cut inside cycle record 30 (record 0 is the header; each record is its
  // frame, the cycle entry and the 640 x 480 frame).
  const std::size_t rec = sizeof(recorder::RecordFrame) + sizeof(recorder::CycleEntry) + 640 * 480;
  const std::size_t head = sizeof(recorder::RecordFrame) + sizeof(recorder::SegmentHeader);
  const std::size_t at = head + 29 * rec;
  bytes.resize(at + 5000);
  std::ofstream(copy, std::ios::binary) << bytes;
  replay::RecordingOptions ro;
  ro.dir = cut;
  ro.progress = false;
  const replay::RecordingResult r = replay::replay_recording(ro);
  CHECK_TEXT(r.error.find("truncated at record 30, byte " + std::to_string(at)) !=
                 std::string::npos,
             r.error.c_str());
  CHECK_TRUE(r.error.find(copy) != std::string::npos);
  LONGS_EQUAL(29, r.cycles);
  LONGS_EQUAL(29, r.identical);
  CHECK_FALSE(r.differs);
}

TEST(Recording, AnotherConfigurationIsNamedAndTheFirstDifferenceLocated) {
  const Run run = recorded_run();
  const std::string other = tmp("rec_other_config.toml");
  std::ofstream(other, std::ios::binary)
      << replaced(text_of(run.config), "base_id = 0x300", "base_id = 0x310");
  replay::RecordingOptions ro;
  ro.dir = run.dir;
  ro.config = other;
  ro.progress = false;
  const replay::RecordingResult r = replay::replay_recording(ro);
  CHECK_TRUE(r.config_hash_differs);
  CHECK_TRUE(r.differs);
  CHECK_TEXT(r.first_difference.find("cycle 1 (k = 1)") != std::string::npos,
             r.first_difference.c_str());
  const std::string s = replay::format_recording_summary(r);
  CHECK_TRUE(s.find("configuration: differs") != std::string::npos);
  CHECK_TRUE(s.find("first differs at cycle 1") != std::string::npos);
}

TEST(Recording, AFolderWithoutSegmentsIsANamedError) {
  const std::string empty = tmp("rec_empty");
  fs::remove_all(empty);
  fs::create_directories(empty);
  replay::RecordingOptions ro;
  ro.dir = empty;
  ro.progress = false;
  std::string what;
  try {
    (void)replay::replay_recording(ro);
  } catch (const replay::InputError& e) {
    what = e.what();
  }
  CHECK_TEXT(what.find(empty + ": no recording segments") != std::string::npos, what.c_str());
}

// ---- issue 20: the recorder started and stopped by COMMAND (--can-in) ----------

namespace {

// A COMMAND frame at t_ms of the run, as a candump line for --can-in.
std::string command_line(icd::Command c, int counter, int t_ms, bool bad_crc = false) {
  hal::CanFrame f;
  icd::encode(c, static_cast<std::uint8_t>(counter), icd::IdMap{0x300}, f);
  if (bad_crc) f.data[0] ^= 0x01U;
  char text[96];
  CHECK(hal::sim::format_candump_line(f, static_cast<std::int64_t>(t_ms) * 1'000'000, "vcan0",
                                      text, sizeof text) > 0);
  return text;  // ends in its newline
}

struct CommandRun {
  std::string dir;
  std::uint32_t cycles = 0;
  recorder::RecorderCounters rec{};
  recorder::RecorderState state = recorder::RecorderState::Disabled;
  icd::CommandCounters commands{};
};

// The scenario of recorded_run(), flown with [recorder] edited by `edits`
// (from, to pairs) and the FC's COMMAND frames in `can_in`.
CommandRun command_run(const std::string& name, const std::vector<std::string>& edits,
                       const std::string& can_in) {
  const Run base = recorded_run();  // renders the scenario once
  CommandRun out;
  out.dir = tmp(name + "_recording");
  const std::string config = tmp(name + "_config.toml");
  const std::string in_path = tmp(name + ".can_in.log");
  std::string cfg = text_of(base.config);
  cfg = replaced(cfg, "\"" + base.dir + "\"", "\"" + out.dir + "\"");
  for (std::size_t i = 0; i + 1 < edits.size(); i += 2) cfg = replaced(cfg, edits[i], edits[i + 1]);
  std::ofstream(config, std::ios::binary) << cfg;
  std::ofstream(in_path, std::ios::binary) << can_in;
  fs::remove_all(out.dir);
  const auto host = std::make_unique<bsp::HostSimFirmware>();
  app::Firmware& fw = host->firmware;
  app::Options o;
  o.scenario = base.scenario.c_str();
  o.config = config.c_str();
  const std::string log = tmp(name + "_fw.candump.log");
  o.can_log = log.c_str();
  o.can_in = in_path.c_str();
  o.lockstep = true;
  o.lockstep_counts_compute = false;
  o.quiet = true;
  io::ErrorText err;
  CHECK_TEXT(fw.init(o, err), err.c_str());
  fw.run_loop();
  out.cycles = fw.summary().cycles;
  out.rec = fw.recorder().counters();
  out.state = fw.recorder().state();
  out.commands = fw.command_counters();
  return out;
}

}  // namespace

// record_at_start = false: nothing is recorded until the record-start; a
// record-start with a bad CRC does nothing; record-stop ends the segment and
// a second record-start opens another of the same run. The replay says it
// cannot reproduce such a recording from a known state, and claims nothing.
TEST(Recording, ARecordingStartedByCommandIsNotClaimedReproducible) {
  const std::string in = command_line(icd::Command::RecordStart, 1, 100, true) +
                         command_line(icd::Command::RecordStart, 1, 200) +
                         command_line(icd::Command::RecordStop, 2, 500) +
                         command_line(icd::Command::RecordStart, 3, 700);
  const CommandRun run =
      command_run("rec_cmd", {"record_at_start = true", "record_at_start = false"}, in);
  LONGS_EQUAL(1, run.commands.bad_crc);  // rejected: did nothing
  LONGS_EQUAL(3, run.commands.accepted);
  LONGS_EQUAL(2, run.rec.starts);
  LONGS_EQUAL(1, run.rec.stops);
  LONGS_EQUAL(2, run.rec.segments);
  CHECK_TRUE(run.state == recorder::RecorderState::Recording);
  // 200 .. 500 ms and 700 ms .. the end: about 18 + 18 of the ~60 cycles
  CHECK_TEXT(run.rec.written >= 30 && run.rec.written <= 42, std::to_string(run.rec.written).c_str());
  LONGS_EQUAL(run.rec.offered, run.rec.written);
  LONGS_EQUAL(0, run.rec.dropped);
  replay::RecordingOptions ro;
  ro.dir = run.dir;
  ro.progress = false;
  const replay::RecordingResult r = replay::replay_recording(ro);
  STRCMP_EQUAL("", r.error.c_str());
  CHECK_TEXT(r.stopped.find("started by a record-start COMMAND at cycle ") != std::string::npos,
             r.stopped.c_str());
  CHECK_TEXT(r.stopped.find("no known state to play from") != std::string::npos, r.stopped.c_str());
  LONGS_EQUAL(0, r.cycles);
  LONGS_EQUAL(0, r.identical);
  const std::string s = replay::format_recording_summary(r);
  CHECK_TEXT(s.find("reproduced nothing") != std::string::npos, s.c_str());
  CHECK_TEXT(s.find("every CAN frame bit for bit") == std::string::npos, s.c_str());
}

// Recorded from the first cycle, then a stop / start gap: the replay
// reproduces the cycles up to the stop bit for bit and names the gap.
TEST(Recording, AStopStartGapIsNamedAndTheCyclesBeforeItReproduced) {
  const std::string in = command_line(icd::Command::RecordStop, 1, 300) +
                         command_line(icd::Command::RecordStart, 2, 600);
  const CommandRun run = command_run("rec_gap", {}, in);
  LONGS_EQUAL(1, run.rec.starts);
  LONGS_EQUAL(1, run.rec.stops);
  LONGS_EQUAL(2, run.rec.segments);
  replay::RecordingOptions ro;
  ro.dir = run.dir;
  ro.progress = false;
  const replay::RecordingResult r = replay::replay_recording(ro);
  STRCMP_EQUAL("", r.error.c_str());
  CHECK_TEXT(r.stopped.find("were not recorded (a record-stop COMMAND, then a record-start)") !=
                 std::string::npos,
             r.stopped.c_str());
  // 0 .. 300 ms: the stop's cycle is the last before the gap, all identical
  CHECK_TEXT(r.cycles >= 15 && r.cycles <= 21, std::to_string(r.cycles).c_str());
  LONGS_EQUAL(r.cycles, r.identical);
  CHECK_FALSE(r.differs);
  CHECK_TEXT(r.stopped.find("compared up to cycle " + std::to_string(r.cycles)) !=
                 std::string::npos,
             r.stopped.c_str());
}

// [recorder] enabled = false: no ring; a record-start is rejected as "no
// recorder" (counted with the rejections the FC sees in STATUS_B), a
// record-stop accepted without effect.
TEST(Recording, ARecordStartWithTheRecorderDisabledIsRejectedAsNoRecorder) {
  const std::string in = command_line(icd::Command::RecordStart, 1, 100) +
                         command_line(icd::Command::RecordStop, 2, 200);
  const CommandRun run =
      command_run("rec_off", {"enabled = true  # start", "enabled = false  # start"}, in);
  CHECK_TRUE(run.state == recorder::RecorderState::Disabled);
  LONGS_EQUAL(1, run.commands.no_recorder);
  LONGS_EQUAL(1, run.commands.rejected());
  LONGS_EQUAL(1, run.commands.accepted);
  CHECK_FALSE(fs::exists(run.dir));
}
