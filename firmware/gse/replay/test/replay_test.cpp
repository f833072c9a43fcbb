// aarvis-replay: replay == the firmware's own lock-step run, named errors for
// bad inputs, the report with all its pictures.
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"
#include "aarvis/bsp/host_sim_board.hpp"
#include "aarvis/png/png_writer.hpp"
#include "replay.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;
namespace fs = std::filesystem;

namespace {
constexpr int kFrames = 48;

// A simulator scenario (straight move towards the drogue at 400 mm/s, 60 Hz).
std::string scenario_dir() {
  static bool done = false;
  const std::string dir = std::string(AARVIS_TEST_TMP) + "/replay_scenario";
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

struct Recorded {
  std::vector<executive::CycleRecord> cycles;
};
void record(const executive::CycleRecord& r, void* ctx) {
  static_cast<Recorded*>(ctx)->cycles.push_back(r);
}

std::string tmp(const char* name) { return std::string(AARVIS_TEST_TMP) + "/" + name; }

std::string error_of(const replay::Options& o) {
  try {
    (void)replay::run(o);
  } catch (const replay::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string frame_file(int k) {
  char m[16];
  (void)std::snprintf(m, sizeof m, "%06d.pgm", k);
  return m;
}

// A fresh copy of the test scenario (frames, assets, truth) at `name`.
std::string copy_scenario(const std::string& name) {
  const std::string dst = tmp(name.c_str());
  fs::remove_all(dst);
  fs::create_directories(fs::path(dst).parent_path());
  fs::copy(scenario_dir(), dst, fs::copy_options::recursive);
  return dst;
}

// The scenario's frames 0..5 in a copy named `name` (to alter before a replay).
std::string six_frame_copy(const std::string& name) {
  const std::string dir = copy_scenario(name);
  for (int k = 6; k < kFrames; ++k) fs::remove(dir + "/frames/" + frame_file(k));
  return dir;
}

// Options that replay `dir` quietly, without pictures, into a fresh tmp(out).
replay::Options quiet_options(const std::string& dir, const char* out) {
  replay::Options o;
  o.input = dir;
  o.out_dir = tmp(out);
  fs::remove_all(o.out_dir);
  o.progress = false;
  o.pictures = false;
  return o;
}

// A raw Y8 stream of the scenario's first n frames (their rasters).
std::string raw_of_scenario(const char* name, int n) {
  const std::string raw = tmp(name);
  std::ofstream f(raw, std::ios::binary);
  for (int k = 0; k < n; ++k) {
    const std::string pgm = read_text(scenario_dir() + "/frames/" + frame_file(k));
    f << pgm.substr(pgm.size() - 640 * 480);
  }
  return raw;
}

replay::Options raw_options(const std::string& raw, const std::string& out) {
  const std::string dir = scenario_dir();
  replay::Options o;
  o.raw_file = raw;
  o.raw_width = 640;
  o.raw_height = 480;
  o.raw_rate_hz = 60.0;
  o.calib = dir + "/calib.yaml";
  o.mask = dir + "/probe_mask.pgm";
  o.templates = dir + "/templates";
  o.out_dir = out;
  fs::remove_all(out);
  o.progress = false;
  return o;
}

int csv_lines(const std::string& path) {
  std::ifstream csv(path);
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  return lines;
}
}  // namespace

TEST_GROUP(Replay){};

TEST(Replay, SameOutputsAsTheFirmwaresOwnLockStepRunFromAPlainFrameDirectory) {
  const std::string dir = scenario_dir();
  // The firmware's own lock-step run of the scenario.
  Recorded fw_run;
  {
    const auto host = std::make_unique<bsp::HostSimFirmware>();
    app::Firmware& fw = host->firmware;
    app::Options o;
    o.scenario = dir.c_str();
    const std::string log = tmp("fw.candump.log");
    o.can_log = log.c_str();
    o.lockstep = true;
    o.lockstep_counts_compute = false;
    o.quiet = true;
    io::ErrorText err;
    CHECK_TEXT(fw.init(o, err), err.c_str());
    fw.set_observer(record, &fw_run);
    fw.run_loop();
  }
  // The replay, from a plain directory of PGM frames with the assets given apart.
  const std::string plain = tmp("plain_frames");
  fs::remove_all(plain);
  fs::create_directories(plain);
  for (int k = 0; k < kFrames; ++k) {
    char n[32];
    (void)std::snprintf(n, sizeof n, "/rec_%04d.pgm", k);
    fs::copy_file(
        dir + "/frames/" +
            [&] {
              char m[16];
              (void)std::snprintf(m, sizeof m, "%06d.pgm", k);
              return std::string(m);
            }(),
        plain + n);
  }
  replay::Options ro;
  ro.input = plain;
  ro.calib = dir + "/calib.yaml";
  ro.mask = dir + "/probe_mask.pgm";
  ro.templates = dir + "/templates";
  ro.truth = dir + "/truth.csv";
  ro.out_dir = tmp("replay_out_plain");
  fs::remove_all(ro.out_dir);
  ro.pictures = false;
  ro.progress = false;
  const replay::Result res = replay::run(ro);

  std::vector<const executive::CycleRecord*> fresh;
  for (const auto& c : fw_run.cycles) {
    if (c.frame == executive::FrameCondition::Fresh) fresh.push_back(&c);
  }
  LONGS_EQUAL(kFrames, static_cast<long>(fresh.size()));
  LONGS_EQUAL(fresh.size(), res.rows.size());
  for (const replay::FrameRow& r : res.rows) STRCMP_EQUAL(replay::kStatusProcessed, r.status.c_str());
  int valid = 0;
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    const executive::CycleRecord& c = *fresh[i];
    const replay::FrameRow& r = res.rows[i];
    LONGS_EQUAL(c.frame_sequence, r.frame);
    CHECK_EQUAL(c.report.raw_valid, r.raw_valid);  // the published flag (docs/integrity.md)
    CHECK_EQUAL(c.report.filtered_valid, r.filtered_valid);
    // Positions where the row has them (a measurement, a filtered estimate).
    for (int a = 0; a < 3 && r.measured; ++a) {
      DOUBLES_EQUAL(c.measurement.position_m[a], r.raw_m[a], 0.0);
      DOUBLES_EQUAL(c.measurement.sigma_m[a], r.raw_sigma_m[a], 0.0);
    }
    for (int a = 0; a < 3 && r.filtered_valid; ++a) {
      DOUBLES_EQUAL(c.report.filtered_m[a], r.filt_m[a], 0.0);
      DOUBLES_EQUAL(c.report.filtered_sigma_m[a], r.filt_sigma_m[a], 0.0);
    }
    DOUBLES_EQUAL(c.measurement.criteria.mae, r.mae_coarse, 0.0);
    DOUBLES_EQUAL(c.measurement.criteria.inside_percent, r.inside_percent, 0.0);
    valid += r.raw_valid ? 1 : 0;
  }
  // The sequence is tracked (not a trivially all-lost comparison), and the
  // summary counts what the rows say.
  CHECK(valid > kFrames / 2);
  LONGS_EQUAL(valid, res.summary.valid);
  LONGS_EQUAL(kFrames - valid, res.summary.lost);
  CHECK(res.summary.have_truth);
  LONGS_EQUAL(valid, res.summary.rmse_samples);
  CHECK(res.summary.rmse_m[0] > 0.0 && res.summary.rmse_m[0] < 0.5);
  CHECK(fs::file_size(ro.out_dir + "/frames.csv") > 0);
}

TEST(Replay, ReportWithAllItsPictures) {
  replay::Options ro;
  ro.input = scenario_dir();
  ro.out_dir = tmp("replay_out_report");
  fs::remove_all(ro.out_dir);
  ro.overlay_every = 16;
  ro.progress = false;
  const replay::Result res = replay::run(ro);
  std::ifstream md(ro.out_dir + "/report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  CHECK(contains(text, "RMSE raw vs truth"));
  CHECK(contains(text, "criteria.png"));
  CHECK(contains(text, "position.png"));
  // Every Nth frame (0, 16, 32) at least, plus state changes; all PNG files.
  CHECK(res.pictures.size() >= 5);
  int overlays = 0;
  for (const std::string& p : res.pictures) {
    const std::string path = ro.out_dir + "/" + p;
    std::ifstream f(path, std::ios::binary);
    char sig[8] = {};
    f.read(sig, 8);
    CHECK_TEXT(f && sig[1] == 'P' && sig[2] == 'N' && sig[3] == 'G', path.c_str());
    CHECK_TEXT(contains(text, p), p.c_str());
    overlays += contains(p, "overlays/") ? 1 : 0;
  }
  CHECK(overlays >= 3);
  CHECK(fs::exists(ro.out_dir + "/criteria.png"));
  CHECK(fs::exists(ro.out_dir + "/position.png"));
  // The header's row count equals the rows (one per frame).
  std::ifstream csv(ro.out_dir + "/frames.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  LONGS_EQUAL(kFrames + 1, lines);
}

TEST(Replay, RawStreamIsConvertedAndAWrongSizeIsNamed) {
  const std::string raw = tmp("stream.y8");
  {
    std::ofstream f(raw, std::ios::binary);
    // Three flat frames of different greys (three equal ones would be
    // refused as frozen after the first: the executive's image check).
    for (const char grey : {'\x40', '\x41', '\x42'}) {
      f << std::string(static_cast<std::size_t>(640 * 480), grey);
    }
  }
  const std::string out = tmp("raw_frames");
  fs::remove_all(out);
  LONGS_EQUAL(3, replay::convert_raw(raw, 640, 480, out));
  replay::check_pgm(out + "/frames/000002.pgm", 640, 480);
  {
    std::ofstream f(raw, std::ios::binary | std::ios::app);
    f << "xyz";
  }
  try {
    (void)replay::convert_raw(raw, 640, 480, out);
    FAIL("no error for a size that is not a multiple of the frame");
  } catch (const replay::InputError& e) {
    const std::string m = e.what();
    CHECK_TEXT(contains(m, raw) && contains(m, "not a multiple"), m.c_str());
  }
  replay::Options o;
  o.raw_file = raw;
  o.raw_width = 640;
  o.raw_height = 480;
  o.raw_rate_hz = 30.0;
  o.out_dir = tmp("raw_out");
  fs::remove_all(o.out_dir);
  const std::string m = error_of(o);
  CHECK_TEXT(contains(m, "30 Hz") && contains(m, "frame_rate_hz"), m.c_str());
  o.raw_rate_hz = 60.0;
  fs::resize_file(raw, static_cast<std::uintmax_t>(3 * 640 * 480));
  const std::string m2 = error_of(o);
  CHECK_TEXT(contains(m2, "no calibration given"), m2.c_str());
  // With the assets, the raw stream plays through the firmware: 3 flat
  // frames, one row each, each processed, no drogue found.
  const std::string dir = scenario_dir();
  o.calib = dir + "/calib.yaml";
  o.mask = dir + "/probe_mask.pgm";
  o.templates = dir + "/templates";
  o.pictures = false;
  o.progress = false;
  const replay::Result res = replay::run(o);
  LONGS_EQUAL(3, res.rows.size());
  LONGS_EQUAL(0, res.summary.valid);
  LONGS_EQUAL(3, res.summary.lost);
  LONGS_EQUAL(0, res.summary.frozen);
}

TEST(Replay, TruncatedAndWrongSizeFramesAndABadCsvAreNamed) {
  const std::string dir = scenario_dir();
  const std::string bad = tmp("bad_frames");
  fs::remove_all(bad);
  fs::create_directories(bad);
  fs::copy_file(dir + "/frames/000000.pgm", bad + "/a.pgm");
  write_file(bad + "/b.pgm", "P5\n640 480\n255\n" + std::string(1000, '\0'));
  replay::Options o;
  o.input = bad;
  o.calib = dir + "/calib.yaml";
  o.mask = dir + "/probe_mask.pgm";
  o.templates = dir + "/templates";
  o.out_dir = tmp("bad_out");
  fs::remove_all(o.out_dir);
  o.progress = false;
  std::string m = error_of(o);
  CHECK_TEXT(contains(m, bad + "/b.pgm") && contains(m, "truncated"), m.c_str());

  write_file(bad + "/b.pgm", "P5\n320 240\n255\n" + std::string(320 * 240, '\0'));
  m = error_of(o);
  CHECK_TEXT(contains(m, "b.pgm") && contains(m, "320x240"), m.c_str());

  fs::copy_file(dir + "/frames/000001.pgm", bad + "/b.pgm", fs::copy_options::overwrite_existing);
  const std::string csv = tmp("bad_truth.csv");
  write_file(csv, "frame,t_s,x_probe_m,y_probe_m,z_probe_m\n0,0,1,2,3\n1,0.016,1,2\n");
  o.truth = csv;
  m = error_of(o);
  CHECK_TEXT(contains(m, csv + ":3:") && contains(m, "fields"), m.c_str());
  write_file(csv, "frame,t_s,x_probe_m,y_probe_m,z_probe_m\n0,0,1,2,abc\n");
  m = error_of(o);
  CHECK_TEXT(contains(m, csv + ":2:") && contains(m, "z_probe_m") && contains(m, "abc"), m.c_str());
  write_file(csv, "frame,t_s,x_m\n");
  m = error_of(o);
  CHECK_TEXT(contains(m, csv + ":1:") && contains(m, "x_probe_m"), m.c_str());
  o.truth.clear();
  o.templates = bad + "/no_such";
  m = error_of(o);
  CHECK_TEXT(contains(m, "no_such") && contains(m, "template"), m.c_str());
}

TEST(Replay, PngChecksumsAreTheStandardOnes) {
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  LONGS_EQUAL(0xCBF43926UL, replay::crc32(text, 9));  // the CRC-32 check value
  const std::uint8_t wiki[] = {'W', 'i', 'k', 'i', 'p', 'e', 'd', 'i', 'a'};
  LONGS_EQUAL(0x11E60398UL, replay::adler32(wiki, 9));
}

// ---- issue 19: nothing lost, nothing stale, nothing silently dropped ----

TEST(Replay, ForeignContentInTheOutputFolderIsRefusedAndKept) {
  const std::string out = tmp("out_foreign");
  replay::Options o = raw_options(raw_of_scenario("foreign.y8", 2), out);
  fs::create_directories(out + "/scenario/notes");
  write_file(out + "/scenario/notes/log.txt", "x");
  o.pictures = false;
  const std::string m = error_of(o);
  CHECK_TEXT(contains(m, "did not write") && contains(m, "scenario/"), m.c_str());
  STRCMP_EQUAL("x", read_text(out + "/scenario/notes/log.txt").c_str());
  CHECK_FALSE(fs::exists(out + "/frames.csv"));
}

TEST(Replay, AnOutputFolderOverlappingTheInputIsRefusedAndTheInputKept) {
  // The recording given is inside the output folder (p/scenario, --out p).
  const std::string p = tmp("out_overlap");
  fs::remove_all(p);
  const std::string rec = copy_scenario("out_overlap/scenario");
  replay::Options o;
  o.input = rec;
  o.out_dir = p;
  o.progress = false;
  o.pictures = false;
  std::string m = error_of(o);
  CHECK_TEXT(contains(m, "overlaps the input"), m.c_str());
  CHECK(fs::exists(rec + "/frames/000000.pgm"));
  CHECK(fs::exists(rec + "/calib.yaml"));
  // A raw replay's staged frames replayed with a new calibration into the
  // same folder: refused, the staged frames kept.
  const std::string h = tmp("out_restage");
  fs::remove_all(h);
  replay::Options r = raw_options(raw_of_scenario("restage.y8", 2), h);
  r.pictures = false;
  (void)replay::run(r);
  replay::Options again;
  again.input = h + "/scenario";
  again.calib = scenario_dir() + "/calib.yaml";
  again.out_dir = h;
  again.progress = false;
  m = error_of(again);
  CHECK_TEXT(contains(m, "overlaps the input"), m.c_str());
  CHECK(fs::exists(h + "/scenario/frames/000001.pgm"));
  // The output folder inside the input is refused too.
  o.out_dir = rec + "/replay";
  m = error_of(o);
  CHECK_TEXT(contains(m, "overlaps the input"), m.c_str());
}

TEST(Replay, ARerunReplacesThePreviousRunAndAFailedRunLeavesNoResult) {
  const std::string out = tmp("out_rerun");
  fs::remove_all(out);
  replay::Options o;
  o.input = scenario_dir();
  o.out_dir = out;
  o.overlay_every = 16;
  o.progress = false;
  (void)replay::run(o);
  CHECK(fs::exists(out + "/report.md"));
  CHECK(fs::exists(out + "/overlays"));
  // A rerun without pictures: the old report, overlays and plots are gone.
  o.pictures = false;
  (void)replay::run(o);
  CHECK(fs::exists(out + "/frames.csv"));
  LONGS_EQUAL(kFrames + 1, csv_lines(out + "/frames.csv"));
  CHECK_FALSE(fs::exists(out + "/report.md"));
  CHECK_FALSE(fs::exists(out + "/overlays"));
  CHECK_FALSE(fs::exists(out + "/plot.dat"));
  // A rerun that fails (a template folder that does not exist) leaves no
  // frames.csv of the run before.
  o.templates = out + "/../no_such_templates";
  const std::string m = error_of(o);
  CHECK_TEXT(contains(m, "no_such_templates"), m.c_str());
  CHECK_FALSE(fs::exists(out + "/frames.csv"));
  // ... and an error in the firmware's init (a mask of the wrong size)
  // removes what the run had staged.
  const std::string small = tmp("small_mask.pgm");
  write_file(small, "P5\n64 48\n255\n" + std::string(64 * 48, '\0'));
  o.templates.clear();
  o.mask = small;
  const std::string m2 = error_of(o);
  CHECK_TEXT(contains(m2, small + ": probe mask is 64x48"), m2.c_str());  // the user's path
  CHECK_FALSE(contains(m2, "scenario/probe_mask.pgm"));
  CHECK_FALSE(fs::exists(out + "/frames.csv"));
  CHECK_FALSE(fs::exists(out + "/scenario"));
}

TEST(Replay, AGapOrALoopInTheFrameNumberingIsRefusedNamingTheFrame) {
  const std::string dir = copy_scenario("gap_scenario");
  fs::remove(dir + "/frames/000030.pgm");
  replay::Options o;
  o.input = dir;
  o.out_dir = tmp("gap_out");
  fs::remove_all(o.out_dir);
  o.progress = false;
  o.pictures = false;
  std::string m = error_of(o);
  CHECK_TEXT(contains(m, "frames/000030.pgm is missing"), m.c_str());
  fs::copy_file(scenario_dir() + "/frames/000030.pgm", dir + "/frames/000030.pgm");
  fs::remove(dir + "/frames/000003.pgm");
  fs::create_symlink("000003.pgm", dir + "/frames/000003.pgm");  // a link to itself
  m = error_of(o);
  CHECK_TEXT(contains(m, "000003.pgm") && contains(m, "Too many levels of symbolic links"), m.c_str());
}

TEST(Replay, AFramesFolderStartingAt000001IsRefused) {
  const std::string dir = copy_scenario("from1_scenario");
  fs::remove(dir + "/frames/000000.pgm");
  replay::Options o;
  o.input = dir;
  o.out_dir = tmp("from1_out");
  fs::remove_all(o.out_dir);
  o.progress = false;
  o.pictures = false;
  const std::string m = error_of(o);
  CHECK_TEXT(contains(m, "frames/000000.pgm is missing"), m.c_str());
}

TEST(Replay, EveryInputFrameHasARowThatSaysWhetherItWasProcessed) {
  // Frames 0..5 of the scenario with frame 2 black: six rows, frame 2's
  // says unusable.
  const std::string dir = six_frame_copy("status_scenario");
  write_file(dir + "/frames/000002.pgm", "P5\n640 480\n255\n" + std::string(640 * 480, '\0'));
  const replay::Options o = quiet_options(dir, "status_out");
  const replay::Result res = replay::run(o);
  LONGS_EQUAL(6, res.rows.size());
  STRCMP_EQUAL(replay::kStatusUnusable, res.rows[2].status.c_str());
  STRCMP_EQUAL(replay::kStatusProcessed, res.rows[3].status.c_str());
  LONGS_EQUAL(5, res.summary.processed);
  LONGS_EQUAL(1, res.summary.unusable);
  CHECK(contains(replay::format_summary(res.summary), "1 unusable"));
  const std::string csv = read_text(o.out_dir + "/frames.csv");
  CHECK(contains(csv, "frame,status,t_s,"));
  CHECK(contains(csv, "\n2,unusable,"));
  LONGS_EQUAL(7, csv_lines(o.out_dir + "/frames.csv"));
}

TEST(Replay, AFrameThatRepeatsTheLastImageIsFrozenAndNotProcessed) {
  // Frames 0..5 with frames 3 and 4 byte copies of frame 2 (a stuck sensor
  // handing out old content under new sequence numbers): their rows say
  // frozen, the summary counts them, frame 5 is processed again.
  const std::string dir = six_frame_copy("frozen_scenario");
  for (const int k : {3, 4}) {
    fs::copy_file(dir + "/frames/" + frame_file(2), dir + "/frames/" + frame_file(k),
                  fs::copy_options::overwrite_existing);
  }
  const replay::Result res = replay::run(quiet_options(dir, "frozen_out"));
  LONGS_EQUAL(6, res.rows.size());
  STRCMP_EQUAL(replay::kStatusProcessed, res.rows[2].status.c_str());
  STRCMP_EQUAL(replay::kStatusFrozen, res.rows[3].status.c_str());
  STRCMP_EQUAL(replay::kStatusFrozen, res.rows[4].status.c_str());
  STRCMP_EQUAL(replay::kStatusProcessed, res.rows[5].status.c_str());
  LONGS_EQUAL(2, res.summary.frozen);
  LONGS_EQUAL(4, res.summary.processed);
  CHECK(contains(replay::format_summary(res.summary), "2 frozen"));
}

TEST(Replay, AFrameWhoseProbeOutlineMovedSaysSoAndIsNotProcessed) {
  // Frames 0..13, frame 12's raster 8 px to the right (a mount slip, edge
  // column replicated): rows 0-8 are processed but refused while the probe
  // outline is learned (power-up), frame 12 is `moved`, 13 processed again.
  const std::string dir = copy_scenario("moved_scenario");
  for (int k = 14; k < kFrames; ++k) fs::remove(dir + "/frames/" + frame_file(k));
  const std::string path = dir + "/frames/" + frame_file(12);
  std::string pgm = read_text(path);
  const std::string header = "P5\n640 480\n255\n";
  CHECK(pgm.compare(0, header.size(), header) == 0);
  for (int y = 0; y < 480; ++y) {
    char* row = &pgm[header.size() + static_cast<std::size_t>(y) * 640];
    for (int x = 639; x >= 8; --x) row[x] = row[x - 8];
    for (int x = 0; x < 8; ++x) row[x] = row[8];
  }
  write_file(path, pgm);
  const replay::Options o = quiet_options(dir, "moved_out");
  const replay::Result res = replay::run(o);
  LONGS_EQUAL(14, res.rows.size());
  for (int k = 0; k < 9; ++k) {
    STRCMP_EQUAL(replay::kStatusProcessed, res.rows[k].status.c_str());
    STRCMP_EQUAL("learning", res.rows[k].probe_outline.c_str());
    CHECK_FALSE(res.rows[k].raw_valid);
    CHECK(contains(res.rows[k].integrity, "image"));
  }
  STRCMP_EQUAL("in-place", res.rows[11].probe_outline.c_str());
  CHECK(res.rows[11].probe_outline_share >= 0.5);  // the share the check judged
  CHECK(std::isnan(res.rows[3].probe_outline_share));  // not checked while learning
  STRCMP_EQUAL(replay::kStatusMoved, res.rows[12].status.c_str());
  // A moved row says which test refused it: the share under 0.5 here.
  STRCMP_EQUAL("moved", res.rows[12].probe_outline.c_str());
  CHECK(res.rows[12].probe_outline_share < 0.5);
  STRCMP_EQUAL(replay::kStatusProcessed, res.rows[13].status.c_str());
  LONGS_EQUAL(1, res.summary.moved);
  LONGS_EQUAL(9, res.summary.outline_learning);
  const std::string text = replay::format_summary(res.summary);
  CHECK_TEXT(contains(text, "probe outline: in-place (frames moved 1, refused while learning 9)"),
             text.c_str());
  CHECK(contains(read_text(o.out_dir + "/frames.csv"), "\n12,moved,"));
}

TEST(Replay, FramesCsvColumnsAreNamedOnceInOrder) {
  const std::vector<replay::CsvColumn> c = replay::csv_columns();
  STRCMP_EQUAL("frame", c[0].name);
  STRCMP_EQUAL("status", c[1].name);
  std::set<std::string> names;
  for (const replay::CsvColumn& col : c) CHECK_TEXT(names.insert(col.name).second, col.name);
  CHECK(names.count("centre_visible") == 1 && names.count("probe_x_m") == 1);
  replay::FrameRow r;
  r.frame = 7;
  r.status = replay::kStatusNotDelivered;
  r.raw_valid = true;  // not processed: no measurement is written
  r.raw_m[0] = 1.5;
  for (const replay::CsvColumn& col : c) {
    const std::string cell = col.cell(r);
    if (std::string(col.name) == "frame") STRCMP_EQUAL("7", cell.c_str());
    if (std::string(col.name) == "probe_x_m") STRCMP_EQUAL("", cell.c_str());
  }
}

TEST(Replay, AYuyvRecordingIsRefusedAndAGreyOneIsNot) {
  // 3 frames as YUYV (Y from the scenario, neutral chroma): 6 GREY-sized frames.
  const std::string grey = raw_of_scenario("grey.y8", 3);
  const std::string bytes = read_text(grey);
  std::string yuyv;
  for (char y : bytes) {
    yuyv += y;
    yuyv += static_cast<char>(128);
  }
  const std::string raw = tmp("yuyv.y8");
  write_file(raw, yuyv);
  try {
    (void)replay::check_raw(raw, 640, 480, true);
    FAIL("a YUYV stream was accepted as GREY");
  } catch (const replay::InputError& e) {
    CHECK_TEXT(contains(e.what(), raw + ": looks like YUYV"), e.what());
  }
  LONGS_EQUAL(6, replay::check_raw(raw, 640, 480, false));  // --assume-grey
  LONGS_EQUAL(3, replay::check_raw(grey, 640, 480, true));
}

TEST(Replay, MissingRawSizeIsNamed) {
  replay::Options o = raw_options(raw_of_scenario("nowidth.y8", 1), tmp("nowidth_out"));
  o.raw_width = 0;
  std::string m = error_of(o);
  CHECK_TEXT(contains(m, "--width is missing") && contains(m, "640x480"), m.c_str());
  o.raw_width = 640;
  o.raw_height = 0;
  m = error_of(o);
  CHECK_TEXT(contains(m, "--height is missing"), m.c_str());
}
