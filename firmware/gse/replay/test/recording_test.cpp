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

#include "aarvis/bsp/host_sim_board.hpp"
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
