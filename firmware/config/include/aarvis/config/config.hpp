#pragma once
// The board configuration: one TOML file per board (bsp/<board>/config.toml),
// read once at init with toml++ (exceptions off: the parse_result API).
//
// Strict: every key below must be present (no silent defaults), no other key
// is allowed, each has a type and a range, and NaN/inf are refused. The
// first problem gives an error naming the file, the key and the line.
// Relative paths are resolved against the config file's folder; a path that
// starts with "{scenario}/" is resolved against the scenario directory given
// to load() (host-sim). Every key is documented in docs/configuration.md.
//
// Plain fixed-size data: no heap after load() returns.
#include <cstddef>
#include <cstdint>

#include "aarvis/io/error_text.hpp"

namespace aarvis::config {

inline constexpr int kPathCapacity = 512;
inline constexpr int kNameCapacity = 32;

enum class PoseEstimator : std::uint8_t { Homography, Ellipse };

struct LoopConfig {
  std::int64_t period_ns = 16'666'667;
  std::int64_t late_wakeup_ns = 500'000;
  std::int64_t acquire_budget_ns = 2'000'000;
  std::int64_t detect_track_budget_ns = 10'000'000;
  std::int64_t pose_budget_ns = 1'000'000;
  std::int64_t publish_budget_ns = 1'000'000;
  std::int64_t acquire_timeout_ns = 2'000'000;
  std::int64_t stale_frame_age_ns = 50'000'000;
  int status_rate_hz = 5;
};

struct CameraConfig {
  char device[kPathCapacity] = "scenario";
  int width = 640;
  int height = 480;
  double frame_rate_hz = 60.0;
  std::int64_t sim_readout_ns = 4'000'000;
};

// paths.drogue_model's value for "measure the model from the template bank".
inline constexpr const char kModelFromTemplates[] = "templates";

struct PathsConfig {
  char calibration[kPathCapacity] = {};
  char probe_mask[kPathCapacity] = {};
  char templates[kPathCapacity] = {};
  // A drogue model file (docs/drogue-model.md), or "templates".
  char drogue_model[kPathCapacity] = {};
  bool drogue_model_from_templates = true;
};

// A network interface name as Linux takes it: 1 .. 15 characters (IFNAMSIZ
// 16 with the NUL), here letters, digits, '_', '-' and '.', not "." or "..".
inline constexpr int kMaxInterfaceName = 15;

struct CanConfig {
  char interface[kNameCapacity] = "vcan0";
  std::uint32_t base_id = 0x300;  // 11-bit; the ICD uses base_id .. base_id + 12
  std::uint8_t node_id = 0;       // NODE_STATUS NodeId, 1..127 (0: not configured)
};

struct PoseConfig {
  PoseEstimator estimator = PoseEstimator::Homography;
  double drogue_diameter_m = 0.6;
  double centre_diameter_m = 0.2;  // dark coupling centre (ellipse pose, detector ratio)
  double pixel_sigma = 0.5;        // stated pixel noise of the covariance, px
};

struct FilterSettings {
  double accel_noise = 2.0;             // m/s^2/sqrt(Hz)
  double initial_velocity_sigma = 2.0;  // m/s
  std::int64_t coast_time_ns = 500'000'000;
};

// [integrity] (docs/integrity.md): the alert limit, the protection level's
// error model and the checks' thresholds (every key required, as elsewhere).
struct IntegritySettings {
  double alert_limit_m = 0.25;
  double k = 5.33;                            // quantile of the integrity risk
  double floor_m[3] = {0.015, 0.003, 0.003};  // floor_x_m, floor_y_m, floor_z_m
  double unmonitored_scale = 0.03;
  double gate_sigma = 5.0;
  int confirm_measurements = 3;
  int max_rejections = 6;
  double max_accel_mps2 = 40.0;
  double min_appearance_zncc = 0.5;
  double rim_tolerance = 0.05;
  double centre_tolerance = 0.05;
  bool probe_outline_check = true;
};

struct TrackerSettings {
  double thr_a = 50.0;  // MAE, grey levels
  double thr_b_xy_px = 8.0;
  double thr_b_width_px = 5.0;
  double thr_c_percent = 15.0;
  int pyramid_levels = 3;
  double epsilon = 1e-5;
  int max_iterations = 100;
  int finest_max_iterations = 0;  // level 0's own cap (0: max_iterations)
  int patience = 10;
  bool gain_bias = true;  // illumination: "gain-bias" (robust) or "none" (paper)
  // thrA's MAE holds the photometric gain within this factor of the last
  // accepted frame's (0: the free fit; algo/tracker/README.md).
  double mae_photometric_band = 1.25;
};

struct DetectorSettings {
  double ncc_threshold = 0.6;  // ccThr
  int dark_threshold = 40;     // grey level of the dark centre
  int max_templates = 10;      // K
};

// The [board] keys of a Linux board (arm64-mc) beyond `name`: the camera
// driver, the SocketCAN options and the real-time set-up. The camera's
// device, size and rate are [camera]; the CAN interface and IDs are [can];
// the data paths are [paths] (shared with host-sim). host-sim has none.
enum class CameraBackend : std::uint8_t { V4l2, Libcamera };
// RGB888/BGR888: libcamera backend only (converted to luma; vimc has no other).
enum class CameraFormat : std::uint8_t { Grey, Yuyv, Rgb888, Bgr888 };
inline constexpr int kMaxCanRxIds = 16;

struct BoardConfig {
  bool linux_board = false;  // the keys below were read (board.name = arm64-mc)
  CameraBackend camera_backend = CameraBackend::V4l2;
  CameraFormat camera_format = CameraFormat::Grey;
  int camera_buffers = 4;                       // mmap buffers, 2..8
  int camera_input = -1;                        // >= 0: VIDIOC_S_INPUT; -1 unchanged
  std::int64_t camera_reopen_ns = 500'000'000;  // after the device is lost
  std::int64_t can_bitrate = 500'000;           // informational (set by ip link)
  std::uint32_t can_rx_ids[kMaxCanRxIds] = {};
  int can_rx_id_count = 0;
  bool can_error_frames = true;
  int can_sndbuf_bytes = 0;       // > 0: SO_SNDBUF
  int rt_fifo_priority = 0;       // 1..99 SCHED_FIFO, 0 none
  bool rt_lock_memory = false;    // mlockall
  int rt_cpu = -1;                // pin, -1 none
  int rt_prefault_stack_kib = 0;  // <= 1024
};

// [recorder] (firmware/recorder): the flight recorder. `enabled` allocates
// it at init (or not at all); it then records from the first cycle
// (record_at_start) or from a record-start COMMAND, until a record-stop.
enum class RecorderMode : std::uint8_t { Full, Roi };
struct RecorderSettings {
  bool enabled = false;
  bool record_at_start = true;  // false: wait for a record-start COMMAND
  char dir[kPathCapacity] = {};  // the recording folder, resolved like [paths]
  RecorderMode mode = RecorderMode::Full;
  int decimation = 4;   // roi: the full frame kept every Nth pixel and row
  int segment_mb = 64;  // MiB per segment file
  int total_mb = 1024;  // MiB of segments in dir, the oldest deleted first
  int ring_slots = 32;  // cycles the ring holds before a record is dropped
};

struct Config {
  char file[kPathCapacity] = {};  // the file it was read from
  char board[kNameCapacity] = {};
  BoardConfig board_hw;
  LoopConfig loop;
  CameraConfig camera;
  PathsConfig paths;
  CanConfig can;
  PoseConfig pose;
  FilterSettings filter;
  IntegritySettings integrity;
  TrackerSettings tracker;
  DetectorSettings detector;
  RecorderSettings recorder;
};

// The caller's copy of a configuration file while load() checks and parses
// it (init only; a file of kCapacity bytes or more is refused). 64 KiB:
// static storage or a member of a once-allocated object, never a local.
struct ConfigText {
  static constexpr std::size_t kCapacity = std::size_t{1} << 16;
  char bytes[kCapacity];
};

// Reads and validates `path` (a regular file: a FIFO or directory is refused,
// never waited on), using `text` for the file's bytes. scenario_dir may be
// null (then a "{scenario}/" path is an error). board, if not null, is the
// board that will run it: a file whose board.name differs is refused at
// board.name, before that board's keys are read. On failure returns false
// with the error.
bool load(const char* path, const char* scenario_dir, ConfigText& text, Config& out,
          io::ErrorText& error, const char* board = nullptr) noexcept;

// Same, from text (tests); `name` stands for the file in messages and
// relative paths are resolved against base_dir.
bool parse(const char* text, const char* name, const char* base_dir, const char* scenario_dir,
           Config& out, io::ErrorText& error, const char* board = nullptr) noexcept;

const char* to_string(PoseEstimator e) noexcept;
const char* to_string(CameraBackend b) noexcept;
const char* to_string(CameraFormat f) noexcept;
const char* to_string(RecorderMode m) noexcept;

}  // namespace aarvis::config
