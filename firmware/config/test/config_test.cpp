#include "aarvis/config/config.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include <CppUTest/TestHarness.h>

using aarvis::config::Config;
using aarvis::io::ErrorText;

namespace {
aarvis::config::ConfigText g_text;  // 64 KiB: static, as load()'s callers hold it
const std::string kBoardFile = std::string(AARVIS_SOURCE_DIR) + "/bsp/host-sim/config.toml";

std::string board_text() {
  std::ifstream in(kBoardFile);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Replaces the first occurrence of `from` (must exist).
std::string edit(const std::string& from, const std::string& to) {
  std::string s = board_text();
  const auto at = s.find(from);
  CHECK_TEXT(at != std::string::npos, from.c_str());
  return s.replace(at, from.size(), to);
}

bool parse(const std::string& text, Config& c, ErrorText& e) {
  return aarvis::config::parse(text.c_str(), "board.toml", "/etc/aarvis", "/scn", c, e);
}

void expect_error(const std::string& text, const char* part1, const char* part2) {
  Config c;
  ErrorText e;
  CHECK_FALSE_TEXT(parse(text, c, e), part1);
  STRCMP_CONTAINS("board.toml", e.c_str());
  STRCMP_CONTAINS(part1, e.c_str());
  STRCMP_CONTAINS(part2, e.c_str());
}
}  // namespace

TEST_GROUP(Config){};

TEST(Config, TheHostSimBoardFileLoadsWithThePaperDefaults) {
  Config c;
  ErrorText e;
  CHECK_TEXT(aarvis::config::load(kBoardFile.c_str(), "/tmp/scn", g_text, c, e), e.c_str());
  STRCMP_EQUAL("host-sim", c.board);
  LONGS_EQUAL(16'666'667, c.loop.period_ns);
  LONGS_EQUAL(50'000'000, c.loop.stale_frame_age_ns);
  LONGS_EQUAL(500'000'000, c.filter.coast_time_ns);
  LONGS_EQUAL(0x300, c.can.base_id);
  LONGS_EQUAL(42, c.can.node_id);  // ICD 2 NODE_STATUS NodeId
  STRCMP_EQUAL("vcan0", c.can.interface);
  CHECK_TRUE(c.pose.estimator == aarvis::config::PoseEstimator::Homography);
  DOUBLES_EQUAL(50.0, c.tracker.thr_a, 0.0);
  DOUBLES_EQUAL(8.0, c.tracker.thr_b_xy_px, 0.0);
  DOUBLES_EQUAL(5.0, c.tracker.thr_b_width_px, 0.0);
  DOUBLES_EQUAL(15.0, c.tracker.thr_c_percent, 0.0);
  LONGS_EQUAL(3, c.tracker.pyramid_levels);
  DOUBLES_EQUAL(1e-5, c.tracker.epsilon, 0.0);
  LONGS_EQUAL(30, c.tracker.max_iterations);  // 60 Hz worst case, not the paper's 100
  LONGS_EQUAL(8, c.tracker.finest_max_iterations);  // level 0 refines only (target-budget.md)
  CHECK_TRUE(c.tracker.gain_bias);
  DOUBLES_EQUAL(0.20, c.pose.centre_diameter_m, 0.0);
  DOUBLES_EQUAL(0.5, c.pose.pixel_sigma, 0.0);
  LONGS_EQUAL(10, c.tracker.patience);
  LONGS_EQUAL(4'000'000, c.camera.sim_readout_ns);
  STRCMP_EQUAL("/tmp/scn/calib.yaml", c.paths.calibration);
  STRCMP_EQUAL("/tmp/scn/templates", c.paths.templates);
}

TEST(Config, RelativePathsResolveAgainstTheConfigFolder) {
  Config c;
  ErrorText e;
  CHECK_TEXT(parse(edit("\"{scenario}/probe_mask.pgm\"", "\"masks/probe.pgm\""), c, e), e.c_str());
  STRCMP_EQUAL("/etc/aarvis/masks/probe.pgm", c.paths.probe_mask);
  CHECK_TEXT(parse(edit("\"{scenario}/probe_mask.pgm\"", "\"/abs/p.pgm\""), c, e), e.c_str());
  STRCMP_EQUAL("/abs/p.pgm", c.paths.probe_mask);
}

TEST(Config, MissingKeyNamesTableKeyAndLine) {
  expect_error(edit("coast_time_ms = 500", ""), "missing key 'coast_time_ms'", "[filter]");
  // The tracker takes at most 100 iterations a level: 101 used to pass the
  // file (1 .. 1000) and fail the tracker's init without naming the key.
  expect_error(edit("max_iterations = 30", "max_iterations = 101"),
               "'tracker.max_iterations' = 101 is out of range [1, 100]", "board.toml:");
  expect_error(edit("finest_max_iterations = 8", "finest_max_iterations = 101"),
               "'tracker.finest_max_iterations' = 101 is out of range [0, 100]", "board.toml:");
  expect_error(edit("coast_time_ms = 500", ""), "board.toml:", "(an integer)");
  expect_error(edit("probe_outline_check = true", ""), "missing key 'probe_outline_check'",
               "[integrity]");
  expect_error(edit("probe_outline_check = true", "probe_outline_check = 1"),
               "'integrity.probe_outline_check' must be a boolean", "board.toml:");
}

TEST(Config, MissingTable) {
  expect_error(edit("[detector]", "[detectorx]"), "unknown table or key 'detectorx'", ":");
  std::string t = board_text();
  t = t.substr(0, t.find("[detector]"));
  expect_error(t, "missing table [detector]", "board.toml");
}

TEST(Config, UnknownKeyNamesItsLine) {
  // Inserted after "name" (line 7 of the file, under "[board]" on line 6).
  expect_error(edit("name = \"host-sim\"", "name = \"host-sim\"\nnmae = 1"),
               "unknown key 'board.nmae'", "board.toml:8:");
}

TEST(Config, WrongType) {
  expect_error(edit("period_ns = 16666667", "period_ns = 16666667.0"),
               "'loop.period_ns' must be an integer", "got a float");
  expect_error(edit("interface = \"vcan0\"", "interface = false"),
               "'can.interface' must be a string", "got a boolean");
  expect_error(edit("estimator = \"homography\"", "estimator = 3"),
               "'pose.estimator' must be a string", ":");
}

TEST(Config, NanAndInfAreRefused) {
  expect_error(edit("thr_a = 50.0", "thr_a = nan"), "'tracker.thr_a' must be a finite number", ":");
  expect_error(edit("accel_noise = 2.0", "accel_noise = inf"),
               "'filter.accel_noise' must be a finite", ":");
}

TEST(Config, OutOfRange) {
  expect_error(edit("thr_c_percent = 15.0", "thr_c_percent = 150.0"),
               "'tracker.thr_c_percent' = 150", "out of range [0, 100]");
  expect_error(edit("base_id = 0x300", "base_id = 0x7FF"), "'can.base_id' = 2047", "out of range");
  // ICD 2: base_id + 12 must be an 11-bit ID; NodeId is 7 bits.
  expect_error(edit("base_id = 0x300", "base_id = 0x7F4"), "'can.base_id' = 2036", "out of range");
  expect_error(edit("node_id = 42", "node_id = 128"), "'can.node_id' = 128",
               "out of range");
  expect_error(edit("status_rate_hz = 5", "status_rate_hz = 0"), "'loop.status_rate_hz' = 0",
               "[1, 10] Hz");
  expect_error(edit("late_wakeup_us = 500", "late_wakeup_us = 20000"), "'loop.late_wakeup_us'",
               "out of range");
  expect_error(edit("estimator = \"homography\"", "estimator = \"pnp\""),
               "'pose.estimator' = \"pnp\"", "homography, ellipse");
}

TEST(Config, SyntaxErrorAndMissingFile) {
  expect_error(edit("[loop]", "[loop"), "TOML syntax error", "board.toml:");
  Config c;
  ErrorText e;
  CHECK_FALSE(aarvis::config::load("/nonexistent/aarvis.toml", nullptr, g_text, c, e));
  STRCMP_CONTAINS("/nonexistent/aarvis.toml", e.c_str());
}

TEST(Config, LoadRefusesAFileThatFillsTheCallersTextBuffer) {
  const std::string path = std::string(AARVIS_TEST_TMP) + "/config_too_large.toml";
  const std::string text = board_text();
  {
    // The board file padded with a comment to exactly kCapacity bytes.
    std::ofstream out(path, std::ios::binary);
    out << text << '#' << std::string(aarvis::config::ConfigText::kCapacity - text.size() - 2, 'x')
        << '\n';
  }
  Config c;
  ErrorText e;
  CHECK_FALSE(aarvis::config::load(path.c_str(), "/tmp/scn", g_text, c, e));
  STRCMP_EQUAL((path + ": larger than 65535 bytes").c_str(), e.c_str());
  {
    // One byte less fits, and the padded file is the board file.
    std::ofstream out(path, std::ios::binary);
    out << text << '#' << std::string(aarvis::config::ConfigText::kCapacity - text.size() - 3, 'x')
        << '\n';
  }
  CHECK_TEXT(aarvis::config::load(path.c_str(), "/tmp/scn", g_text, c, e), e.c_str());
  STRCMP_EQUAL("host-sim", c.board);
}

TEST(Config, ScenarioPathWithoutAScenarioIsAnError) {
  Config c;
  ErrorText e;
  CHECK_FALSE(aarvis::config::parse(board_text().c_str(), "board.toml", ".", nullptr, c, e));
  STRCMP_CONTAINS("'paths.calibration' uses {scenario}", e.c_str());
}

TEST(Config, CentreMustBeSmallerThanTheDrogue) {
  expect_error(edit("centre_diameter_m = 0.20", "centre_diameter_m = 0.70"),
               "'pose.centre_diameter_m' = 0.7 must be less than", "board.toml:");
}

TEST(Config, IlluminationModelIsOneOfTheKnownNames) {
  expect_error(edit("illumination = \"gain-bias\"", "illumination = \"hdr\""),
               "'tracker.illumination' = \"hdr\"", "gain-bias, none");
  Config c;
  ErrorText e;
  CHECK_TEXT(parse(edit("illumination = \"gain-bias\"", "illumination = \"none\""), c, e),
             e.c_str());
  CHECK_FALSE(c.tracker.gain_bias);
}

TEST(Config, MaePhotometricBandIsZeroOrOneToEight) {
  expect_error(edit("mae_photometric_band = 1.25", "mae_photometric_band = 0.5"),
               "'tracker.mae_photometric_band' = 0.5 must be 0 (free fit) or 1 .. 8",
               "board.toml:");
  expect_error(edit("mae_photometric_band = 1.25", "mae_photometric_band = 9.0"),
               "'tracker.mae_photometric_band' = 9 is out of range", "board.toml:");
  Config c;
  ErrorText e;
  CHECK_TEXT(parse(edit("mae_photometric_band = 1.25", "mae_photometric_band = 0.0"), c, e),
             e.c_str());
  DOUBLES_EQUAL(0.0, c.tracker.mae_photometric_band, 0.0);
  CHECK_TEXT(parse(edit("mae_photometric_band = 1.25", "mae_photometric_band = 2"), c, e),
             e.c_str());
  DOUBLES_EQUAL(2.0, c.tracker.mae_photometric_band, 0.0);
}

// ---- arm64-mc: the [board] keys of the Linux board --------------------------
namespace {
const std::string kArmFile = std::string(AARVIS_SOURCE_DIR) + "/bsp/arm64-mc/config.toml";

std::string arm_edit(const std::string& from, const std::string& to) {
  std::ifstream in(kArmFile);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  const auto at = s.find(from);
  CHECK_TEXT(at != std::string::npos, from.c_str());
  return s.replace(at, from.size(), to);
}
}  // namespace

TEST(Config, TheArm64McBoardFileLoadsItsBoardKeys) {
  Config c;
  ErrorText e;
  CHECK_TEXT(aarvis::config::load(kArmFile.c_str(), nullptr, g_text, c, e), e.c_str());
  STRCMP_EQUAL("arm64-mc", c.board);
  const aarvis::config::BoardConfig& b = c.board_hw;
  CHECK_TRUE(b.linux_board);
  CHECK_TRUE(b.camera_backend == aarvis::config::CameraBackend::V4l2);
  CHECK_TRUE(b.camera_format == aarvis::config::CameraFormat::Grey);
  LONGS_EQUAL(4, b.camera_buffers);
  LONGS_EQUAL(-1, b.camera_input);
  LONGS_EQUAL(2, b.can_rx_id_count);  // COMMAND and TIME_SYNC
  LONGS_EQUAL(0x307, b.can_rx_ids[0]);
  LONGS_EQUAL(0x30C, b.can_rx_ids[1]);
  LONGS_EQUAL(80, b.rt_fifo_priority);
  STRCMP_EQUAL("can0", c.can.interface);
  STRCMP_EQUAL("/dev/video0", c.camera.device);
  STRCMP_EQUAL("/opt/aarvis/share/calibration.yaml", c.paths.calibration);
  // host-sim has no Linux board keys.
  Config h;
  CHECK_TEXT(aarvis::config::load(kBoardFile.c_str(), "/tmp/scn", g_text, h, e), e.c_str());
  CHECK_FALSE(h.board_hw.linux_board);
}

TEST(Config, RgbCameraFormatsNeedTheLibcameraBackend) {
  // v4l2 (the arm64-mc file's backend) refuses them: the V4L2 driver has no RGB path.
  expect_error(arm_edit("camera_format = \"GREY\"", "camera_format = \"RGB888\""),
               "'board.camera_format' = \"RGB888\" needs camera_backend = \"libcamera\"",
               "board.toml:");
  std::string text = arm_edit("camera_format = \"GREY\"", "camera_format = \"BGR888\"");
  const std::string from = "camera_backend = \"v4l2\"";
  const auto at = text.find(from);
  CHECK_TRUE(at != std::string::npos);
  text.replace(at, from.size(), "camera_backend = \"libcamera\"");
  Config c;
  ErrorText e;
  CHECK_TEXT(parse(text, c, e), e.c_str());
  CHECK_TRUE(c.board_hw.camera_backend == aarvis::config::CameraBackend::Libcamera);
  CHECK_TRUE(c.board_hw.camera_format == aarvis::config::CameraFormat::Bgr888);
  STRCMP_EQUAL("BGR888", aarvis::config::to_string(c.board_hw.camera_format));
}

TEST(Config, Arm64McBoardKeysAreCheckedByName) {
  const auto arm_error = [](const std::string& text, const char* part1, const char* part2) {
    expect_error(text, part1, part2);
  };
  arm_error(arm_edit("camera_backend = \"v4l2\"", "camera_backend = \"gstreamer\""),
            "'board.camera_backend' = \"gstreamer\"", "v4l2, libcamera");
  arm_error(arm_edit("camera_format = \"GREY\"", "camera_format = \"NV12\""),
            "'board.camera_format' = \"NV12\"", "GREY, YUYV, RGB888, BGR888");
  arm_error(arm_edit("camera_format = \"GREY\"", "camera_format = \"BGR888\""),
            "'board.camera_format' = \"BGR888\"", "needs camera_backend = \"libcamera\"");
  arm_error(arm_edit("camera_buffers = 4", "camera_buffers = 9"), "'board.camera_buffers' = 9",
            "out of range");
  arm_error(arm_edit("can_rx_ids = [0x307, 0x30C]", "can_rx_ids = [0x306, 0x30C]"), "'board.can_rx_ids'",
            "COMMAND ID 0x307");
  arm_error(arm_edit("can_rx_ids = [0x307, 0x30C]", "can_rx_ids = [0x307, 0x800]"),
            "'board.can_rx_ids' element 1 = 2048", "11-bit");
  arm_error(arm_edit("can_rx_ids = [0x307, 0x30C]", "can_rx_ids = []"), "'board.can_rx_ids' must hold",
            "1 .. 16");
  arm_error(arm_edit("rt_fifo_priority = 80", "rt_fifo_priority = 100"),
            "'board.rt_fifo_priority' = 100", "[0, 99]");
  arm_error(arm_edit("rt_lock_memory = true", ""), "missing key 'rt_lock_memory'", "board.toml:");
  arm_error(arm_edit("frame_rate_hz = 60", "frame_rate_hz = 59.94"),
            "'camera.frame_rate_hz' = 59.94", "whole frame rates");
  // A Linux board key on host-sim is unknown there.
  expect_error(edit("name = \"host-sim\"", "name = \"host-sim\"\ncamera_format = \"GREY\""),
               "unknown key 'board.camera_format'", "board.toml:");
}

// ---- issue 19: names the candump log and SocketCAN would misread, FIFOs ----

TEST(Config, CanInterfaceIsALinuxInterfaceName) {
  // A blank splits every candump line; a newline ends it; Linux cuts a name
  // at 15 characters (IFNAMSIZ).
  expect_error(edit("interface = \"vcan0\"", "interface = \"vcan 0\""),
               "board.toml:34: 'can.interface' has character 0x20 at position 5",
               "letters, digits");
  expect_error(edit("interface = \"vcan0\"", "interface = \"vcan0\\n\""),
               "'can.interface' has character 0x0A at position 6", ":34:");
  expect_error(edit("interface = \"vcan0\"", "interface = \"abcdefghijklmnop\""),
               "'can.interface' = \"abcdefghijklmnop\" is 16 characters, more than Linux's 15",
               "IFNAMSIZ");
  expect_error(edit("interface = \"vcan0\"", "interface = \"..\""), "is not an interface name",
               ":34:");
  Config c;
  ErrorText e;
  CHECK_TEXT(parse(edit("interface = \"vcan0\"", "interface = \"can-fd_0.1abcde\""), c, e),
             e.c_str());
  STRCMP_EQUAL("can-fd_0.1abcde", c.can.interface);
}

TEST(Config, AnotherBoardsFileIsRefusedAtBoardName) {
  // board.name = "arm64-mc" read for host-sim used to fail on arm64-mc's
  // keys ("missing key camera_backend").
  Config c;
  ErrorText e;
  const std::string text = edit("name = \"host-sim\"", "name = \"arm64-mc\"");
  CHECK_FALSE(aarvis::config::parse(text.c_str(), "board.toml", "/etc", "/scn", c, e, "host-sim"));
  STRCMP_CONTAINS("board.toml:7: 'board.name' = \"arm64-mc\": this configuration is for board "
                  "arm64-mc, not host-sim",
                  e.c_str());
  CHECK_TEXT(aarvis::config::load(kBoardFile.c_str(), "/scn", g_text, c, e, "host-sim"),
             e.c_str());
}

TEST(Config, AFifoIsRefusedNotWaitedOn) {
  const std::string fifo = std::string(AARVIS_TEST_TMP) + "/config.fifo";
  (void)::unlink(fifo.c_str());
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  Config c;
  ErrorText e;
  CHECK_FALSE(aarvis::config::load(fifo.c_str(), nullptr, g_text, c, e));
  STRCMP_CONTAINS("config.fifo: the configuration file is a FIFO, not a regular file", e.c_str());
  CHECK_FALSE(aarvis::config::load(AARVIS_TEST_TMP, nullptr, g_text, c, e));
  STRCMP_CONTAINS("the configuration file is a directory", e.c_str());
}

TEST(Config, TheRecorderTableIsReadStrictly) {
  Config c;
  ErrorText e;
  CHECK_TEXT(parse(board_text(), c, e), e.c_str());
  CHECK_FALSE(c.recorder.enabled);
  CHECK_TRUE(c.recorder.record_at_start);  // the board file keeps today's behaviour
  STRCMP_EQUAL("/scn/recordings", c.recorder.dir);
  CHECK_TRUE(c.recorder.mode == aarvis::config::RecorderMode::Full);
  LONGS_EQUAL(32, c.recorder.ring_slots);
  CHECK_TEXT(parse(edit("mode = \"full\"", "mode = \"roi\""), c, e), e.c_str());
  CHECK_TRUE(c.recorder.mode == aarvis::config::RecorderMode::Roi);
  CHECK_TEXT(parse(edit("\"{scenario}/recordings\"", "\"rec\""), c, e), e.c_str());
  STRCMP_EQUAL("/etc/aarvis/rec", c.recorder.dir);
  expect_error(edit("[recorder]", "[recorderx]"), "unknown table or key 'recorderx'", ":");
  expect_error(edit("ring_slots = 32", ""), "missing key 'ring_slots'", "[recorder]");
  expect_error(edit("ring_slots = 32", "ring_slots = 1"), "'recorder.ring_slots' = 1",
               "out of range");
  expect_error(edit("mode = \"full\"", "mode = \"all\""), "'recorder.mode' = \"all\"", "full, roi");
  expect_error(edit("enabled = false", "enabled = 1"), "'recorder.enabled' must be a boolean", ":");
  expect_error(edit("total_mb = 1024", "total_mb = 10"), "'recorder.total_mb' = 10",
               "less than segment_mb = 64");
  CHECK_TEXT(parse(edit("record_at_start = true", "record_at_start = false"), c, e), e.c_str());
  CHECK_FALSE(c.recorder.record_at_start);
  expect_error(edit("record_at_start = true", ""), "missing key 'record_at_start'", "[recorder]");
  expect_error(edit("record_at_start = true", "record_at_start = \"no\""),
               "'recorder.record_at_start' must be a boolean", ":");
  expect_error(edit("segment_mb = 64", "segment_mb = 64\nsegmnt = 1"),
               "unknown key 'recorder.segmnt'", ":");
}
