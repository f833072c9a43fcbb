// The scenario writer's output folder (issue 19 items 4 and 22): a rerun
// into an earlier aarvis-sim output replaces exactly that run's files, a
// folder holding anything else is refused before anything is written or
// deleted, and the default rate is the board camera's 60 Hz.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"

// CppUTest last: its leak detector redefines operator new.
#include "CppUTest/TestHarness.h"

using namespace aarvis::sim;
namespace fs = std::filesystem;

namespace {

// x-400 at 160x120 (fast under ASan), at the default rate.
WriteSummary write_x400(const fs::path& dir, double duration_s) {
  Options o;
  o.width = 160;
  o.height = 120;
  o.duration_s = duration_s;
  auto sc = Scenario::make("x-400", o);
  return write_scenario(*sc, dir.string());
}

int count_entries(const fs::path& dir) {
  return static_cast<int>(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}));
}

int count_lines(const fs::path& p) {
  std::ifstream f(p);
  return static_cast<int>(
      std::count(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>(), '\n'));
}

void touch(const fs::path& p) { std::ofstream(p) << "not aarvis-sim's\n"; }

// The message of the runtime_error write_x400 throws, or "" if none.
std::string refusal(const fs::path& dir, double duration_s) {
  try {
    (void)write_x400(dir, duration_s);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

fs::path fresh(const char* name) {
  const fs::path p = fs::path(AARVIS_TEST_TMP) / name;
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST_GROUP(ScenarioWriter){};

TEST(ScenarioWriter, DefaultRateIsTheBoardCameraRate) {
  DOUBLES_EQUAL(60.0, Options{}.rate_hz, 0.0);
  const fs::path d = fresh("writer_rate");
  LONGS_EQUAL(30, write_x400(d, 0.5).frames);
  std::ifstream txt(d / "scenario.txt");
  const std::string all((std::istreambuf_iterator<char>(txt)), std::istreambuf_iterator<char>());
  CHECK(all.find("\nrate_hz: 60\n") != std::string::npos);
  fs::remove_all(d);
}

TEST(ScenarioWriter, RerunReplacesOnlyTheEarlierRunsFiles) {
  const fs::path d = fresh("writer_rerun");
  LONGS_EQUAL(30, write_x400(d, 0.5).frames);
  touch(d / "notes.txt");  // the user's, at the top level: kept
  fs::create_directories(d / "replay");
  touch(d / "replay" / "report.md");
  const WriteSummary s = write_x400(d, 0.1);
  LONGS_EQUAL(6, s.frames);
  // 30 frames, 10 templates, index, mask, calib, drogue model, truth, scenario.txt.
  LONGS_EQUAL(30 + 10 + 1 + 1 + 1 + 1 + 1 + 1, s.replaced_files);
  LONGS_EQUAL(6, count_entries(d / "frames"));  // before: 30 (6 new + 24 stale)
  LONGS_EQUAL(1 + 6, count_lines(d / "truth.csv"));
  LONGS_EQUAL(10 + 1, count_entries(d / "templates"));
  CHECK(fs::exists(d / "notes.txt"));
  CHECK(fs::exists(d / "replay" / "report.md"));
  fs::remove_all(d);
}

TEST(ScenarioWriter, FolderOfSomethingElseIsRefusedAndKept) {
  const fs::path d = fresh("writer_foreign");
  fs::create_directories(d / "frames");
  touch(d / "frames" / "000000.pgm");
  const std::string e = refusal(d, 0.1);
  STRCMP_CONTAINS("writer_foreign: the folder is not empty and not an aarvis-sim output", e.c_str());
  CHECK(fs::exists(d / "frames" / "000000.pgm"));
  LONGS_EQUAL(1, count_entries(d));  // nothing written beside it
  // An empty folder is fine.
  fs::remove_all(d);
  fs::create_directories(d);
  LONGS_EQUAL(6, write_x400(d, 0.1).frames);
  fs::remove_all(d);
}

TEST(ScenarioWriter, ForeignFilesInFramesOrTemplatesAreRefusedNotDeleted) {
  const fs::path d = fresh("writer_mixed");
  (void)write_x400(d, 0.1);
  touch(d / "frames" / "000006.pgm");  // not one of the 6 frames it wrote
  std::string e = refusal(d, 0.05);
  STRCMP_CONTAINS("frames/000006.pgm: not written by aarvis-sim", e.c_str());
  LONGS_EQUAL(7, count_entries(d / "frames"));  // nothing removed
  CHECK(fs::exists(d / "scenario.txt"));
  fs::remove(d / "frames" / "000006.pgm");
  touch(d / "templates" / "mine.pgm");
  e = refusal(d, 0.05);
  STRCMP_CONTAINS("templates/mine.pgm: not written by aarvis-sim", e.c_str());
  CHECK(fs::exists(d / "templates" / "mine.pgm"));
  fs::remove_all(d);
}
