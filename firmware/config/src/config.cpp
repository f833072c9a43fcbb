// toml++ is built without exceptions (TOML_EXCEPTIONS 0: toml::parse_result)
// so this init-only library keeps the flight rules; toml++ itself allocates
// while parsing, which is allowed at init (nothing here runs in the loop).
#define TOML_EXCEPTIONS 0
#include <toml++/toml.h>

#include "aarvis/config/config.hpp"
#include "aarvis/io/regular_file.hpp"
#include "toml_reader.hpp"
#include "toml_subset.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>

namespace aarvis::config {

const char* to_string(PoseEstimator e) noexcept {
  return e == PoseEstimator::Homography ? "homography" : "ellipse";
}
const char* to_string(CameraBackend b) noexcept {
  return b == CameraBackend::V4l2 ? "v4l2" : "libcamera";
}
const char* to_string(RecorderMode m) noexcept {
  return m == RecorderMode::Roi ? "roi" : "full";
}

const char* to_string(CameraFormat f) noexcept {
  switch (f) {
    case CameraFormat::Grey:
      return "GREY";
    case CameraFormat::Yuyv:
      return "YUYV";
    case CameraFormat::Rgb888:
      return "RGB888";
    case CameraFormat::Bgr888:
      return "BGR888";
  }
  return "?";
}

namespace {

using detail::line_of;
using detail::Reader;
using detail::type_name;

bool resolve(const char* file, int line, const char* key, const char* value, const char* base_dir,
             const char* scenario_dir, char* out, io::ErrorText& error) noexcept {
  constexpr const char kScenario[] = "{scenario}/";
  int n = 0;
  if (std::strncmp(value, kScenario, sizeof kScenario - 1) == 0) {
    if (scenario_dir == nullptr || scenario_dir[0] == '\0') {
      error.set("%s:%d: '%s' uses {scenario} but no scenario directory was given", file, line, key);
      return false;
    }
    n = std::snprintf(out, kPathCapacity, "%s/%s", scenario_dir, value + sizeof kScenario - 1);
  } else if (value[0] == '/') {
    n = std::snprintf(out, kPathCapacity, "%s", value);
  } else {
    n = std::snprintf(out, kPathCapacity, "%s/%s", base_dir, value);
  }
  if (n < 0 || n >= kPathCapacity) {
    error.set("%s:%d: '%s' resolves to a path longer than %d characters", file, line, key,
              kPathCapacity - 1);
    return false;
  }
  return true;
}

// [board] of arm64-mc: every key required (docs/configuration.md).
void read_linux_board(Reader& r, const toml::table& t, const char* name, BoardConfig& b) noexcept {
  static const char* const k[] = {"name",
                                  "camera_backend",
                                  "camera_format",
                                  "camera_buffers",
                                  "camera_input",
                                  "camera_reopen_ms",
                                  "can_bitrate",
                                  "can_rx_ids",
                                  "can_error_frames",
                                  "can_sndbuf_bytes",
                                  "rt_fifo_priority",
                                  "rt_lock_memory",
                                  "rt_cpu",
                                  "rt_prefault_stack_kib"};
  r.only(t, "board", k, 14);
  char word[kNameCapacity];
  int line = 0;
  if (r.string(t, "board", "camera_backend", word, kNameCapacity, &line)) {
    if (std::strcmp(word, "v4l2") == 0) {
      b.camera_backend = CameraBackend::V4l2;
    } else if (std::strcmp(word, "libcamera") == 0) {
      b.camera_backend = CameraBackend::Libcamera;
    } else {
      r.fail("%s:%d: 'board.camera_backend' = \"%s\" is not one of v4l2, libcamera", name, line,
             word);
    }
  }
  if (r.string(t, "board", "camera_format", word, kNameCapacity, &line)) {
    if (std::strcmp(word, "GREY") == 0) {
      b.camera_format = CameraFormat::Grey;
    } else if (std::strcmp(word, "YUYV") == 0) {
      b.camera_format = CameraFormat::Yuyv;
    } else if (std::strcmp(word, "RGB888") == 0 || std::strcmp(word, "BGR888") == 0) {
      // Converted to luma by the libcamera backend (vimc offers only these).
      b.camera_format = word[0] == 'R' ? CameraFormat::Rgb888 : CameraFormat::Bgr888;
      if (b.camera_backend != CameraBackend::Libcamera) {
        r.fail("%s:%d: 'board.camera_format' = \"%s\" needs camera_backend = \"libcamera\"", name,
               line, word);
      }
    } else {
      r.fail("%s:%d: 'board.camera_format' = \"%s\" is not one of GREY, YUYV, RGB888, BGR888", name,
             line, word);
    }
  }
  (void)r.integer(t, "board", "camera_buffers", 2, 8, "buffers", b.camera_buffers);
  (void)r.integer(t, "board", "camera_input", -1, 255, "(-1 = unchanged)", b.camera_input);
  std::int64_t v = 0;
  if (r.integer(t, "board", "camera_reopen_ms", 10, 60'000, "ms", v)) {
    b.camera_reopen_ns = v * 1'000'000;
  }
  (void)r.integer(t, "board", "can_bitrate", 10'000, 1'000'000, "bit/s", b.can_bitrate);
  r.id_array(t, "board", "can_rx_ids", kMaxCanRxIds, b.can_rx_ids, b.can_rx_id_count);
  (void)r.boolean(t, "board", "can_error_frames", b.can_error_frames);
  (void)r.integer(t, "board", "can_sndbuf_bytes", 0, 1 << 24, "bytes", b.can_sndbuf_bytes);
  (void)r.integer(t, "board", "rt_fifo_priority", 0, 99, "(0 = SCHED_OTHER)", b.rt_fifo_priority);
  (void)r.boolean(t, "board", "rt_lock_memory", b.rt_lock_memory);
  (void)r.integer(t, "board", "rt_cpu", -1, 1023, "(-1 = no affinity)", b.rt_cpu);
  (void)r.integer(t, "board", "rt_prefault_stack_kib", 0, 1024, "KiB", b.rt_prefault_stack_kib);
  b.linux_board = r.ok();
}

// One reader per top-level table, called in the file's documented order
// (docs/configuration.md): each reads its whole table, and once a read has
// failed every later one is a no-op (Reader keeps the first error).

// [board]: name, then the Linux board's keys (arm64-mc) or nothing more.
// Returns the line of board.name (0 if not read), for the checks below.
int read_board(Reader& r, const toml::table& root, const char* name, const char* expected,
               Config& c) noexcept {
  const toml::table* t = r.table(root, "board");
  if (t == nullptr) return 0;
  int line = 0;
  if (r.string(*t, "board", "name", c.board, kNameCapacity, &line) &&
      std::strcmp(c.board, "host-sim") != 0 && std::strcmp(c.board, "arm64-mc") != 0) {
    r.fail("%s:%d: 'board.name' = \"%s\" is not one of host-sim, arm64-mc", name, line, c.board);
  }
  // Another board's file fails on that board's keys otherwise ("missing key
  // camera_backend"): name the real cause first.
  if (r.ok() && expected != nullptr && std::strcmp(c.board, expected) != 0) {
    r.fail("%s:%d: 'board.name' = \"%s\": this configuration is for board %s, not %s", name,
           line, c.board, c.board, expected);
  }
  if (r.ok() && std::strcmp(c.board, "arm64-mc") == 0) {
    read_linux_board(r, *t, name, c.board_hw);
  } else {
    static const char* const k[] = {"name"};
    r.only(*t, "board", k, 1);
  }
  return line;
}

void read_loop(Reader& r, const toml::table& root, LoopConfig& l) noexcept {
  const toml::table* t = r.table(root, "loop");
  if (t == nullptr) return;
  static const char* const k[] = {
      "period_ns",      "late_wakeup_us",    "acquire_budget_us",  "detect_track_budget_us",
      "pose_budget_us", "publish_budget_us", "acquire_timeout_us", "stale_frame_age_ms",
      "status_rate_hz"};
  r.only(*t, "loop", k, 9);
  std::int64_t v = 0;
  (void)r.integer(*t, "loop", "period_ns", 1'000'000, 1'000'000'000, "ns", l.period_ns);
  const std::int64_t period_us = l.period_ns / 1000;
  if (r.integer(*t, "loop", "late_wakeup_us", 1, period_us, "us", v)) l.late_wakeup_ns = v * 1000;
  if (r.integer(*t, "loop", "acquire_budget_us", 1, period_us, "us", v))
    l.acquire_budget_ns = v * 1000;
  if (r.integer(*t, "loop", "detect_track_budget_us", 1, period_us, "us", v))
    l.detect_track_budget_ns = v * 1000;
  if (r.integer(*t, "loop", "pose_budget_us", 1, period_us, "us", v)) l.pose_budget_ns = v * 1000;
  if (r.integer(*t, "loop", "publish_budget_us", 1, period_us, "us", v))
    l.publish_budget_ns = v * 1000;
  if (r.integer(*t, "loop", "acquire_timeout_us", 0, period_us, "us", v))
    l.acquire_timeout_ns = v * 1000;
  if (r.integer(*t, "loop", "stale_frame_age_ms", 1, 1000, "ms", v))
    l.stale_frame_age_ns = v * 1'000'000;
  (void)r.integer(*t, "loop", "status_rate_hz", 1, 10, "Hz", l.status_rate_hz);
}

void read_camera(Reader& r, const toml::table& root, CameraConfig& cam) noexcept {
  const toml::table* t = r.table(root, "camera");
  if (t == nullptr) return;
  static const char* const k[] = {"device", "width", "height", "frame_rate_hz", "sim_readout_ms"};
  r.only(*t, "camera", k, 5);
  (void)r.string(*t, "camera", "device", cam.device, kPathCapacity);
  (void)r.integer(*t, "camera", "width", 16, 1280, "px", cam.width);
  (void)r.integer(*t, "camera", "height", 16, 1024, "px", cam.height);
  (void)r.real(*t, "camera", "frame_rate_hz", 1.0, 240.0, "Hz", cam.frame_rate_hz);
  double ms = 0.0;
  if (r.real(*t, "camera", "sim_readout_ms", 0.0, 100.0, "ms", ms)) {
    cam.sim_readout_ns = static_cast<std::int64_t>(std::llround(ms * 1e6));
  }
}

// False if a path does not resolve (error set; nothing more is read).
bool read_paths(Reader& r, const toml::table& root, const char* name, const char* base_dir,
                // cppcheck-suppress constParameter -- p's paths are written through outs[]
                const char* scenario_dir, PathsConfig& p, io::ErrorText& error) noexcept {
  const toml::table* t = r.table(root, "paths");
  if (t == nullptr) return true;
  static const char* const k[] = {"calibration", "probe_mask", "templates", "drogue_model"};
  r.only(*t, "paths", k, 4);
  char* outs[] = {p.calibration, p.probe_mask, p.templates, p.drogue_model};
  for (int i = 0; i < 4; ++i) {
    char raw[kPathCapacity];
    int line = 0;
    if (!r.string(*t, "paths", k[i], raw, kPathCapacity, &line)) continue;
    // drogue_model = "templates": measured from the template bank at init.
    if (i == 3 && std::strcmp(raw, kModelFromTemplates) == 0) {
      p.drogue_model_from_templates = true;
      (void)std::snprintf(p.drogue_model, kPathCapacity, "%s", kModelFromTemplates);
      continue;
    }
    if (i == 3) p.drogue_model_from_templates = false;
    char key[kNameCapacity];
    (void)std::snprintf(key, sizeof key, "paths.%s", k[i]);
    if (!resolve(name, line, key, raw, base_dir, scenario_dir, outs[i], error)) return false;
  }
  return true;
}

// can.interface becomes a SocketCAN ifr_name (IFNAMSIZ) and the second field
// of every candump line, where a blank would split the line: a name Linux
// would cut or refuse, or a candump reader would misread, is an error here.
void check_interface_name(Reader& r, const char* name, int line, const char* s) noexcept {
  const std::size_t n = std::strlen(s);
  if (n > static_cast<std::size_t>(kMaxInterfaceName)) {
    r.fail("%s:%d: 'can.interface' = \"%s\" is %zu characters, more than Linux's %d (IFNAMSIZ)",
           name, line, s, n, kMaxInterfaceName);
    return;
  }
  if (std::strcmp(s, ".") == 0 || std::strcmp(s, "..") == 0) {
    r.fail("%s:%d: 'can.interface' = \"%s\" is not an interface name", name, line, s);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) {
      r.fail("%s:%d: 'can.interface' has character 0x%02X at position %zu (an interface name is "
             "letters, digits, '_', '-', '.')",
             name, line, c, i + 1);
      return;
    }
  }
}

void read_can(Reader& r, const toml::table& root, const char* name, CanConfig& can) noexcept {
  const toml::table* t = r.table(root, "can");
  if (t == nullptr) return;
  static const char* const k[] = {"interface", "base_id", "node_id"};
  r.only(*t, "can", k, 3);
  int line = 0;
  if (r.string(*t, "can", "interface", can.interface, kNameCapacity, &line)) {
    check_interface_name(r, name, line, can.interface);
  }
  std::int64_t id = 0;
  // The ICD's 13 messages (ICD 2) use the 11-bit IDs base_id .. base_id + 12.
  if (r.integer(*t, "can", "base_id", 0, 0x7F3, "(11-bit CAN ID)", id)) {
    can.base_id = static_cast<std::uint32_t>(id);
  }
  // NODE_STATUS NodeId (ICD 2), DroneCAN's range; 0 = not configured.
  if (r.integer(*t, "can", "node_id", 0, 127, "(7-bit node id)", id)) {
    can.node_id = static_cast<std::uint8_t>(id);
  }
}

// The Linux board's keys against [can] and [camera] (read before).
void check_linux_board(Reader& r, const char* name, int board_line, const Config& c) noexcept {
  if (!r.ok() || !c.board_hw.linux_board) return;
  // The firmware must hear its COMMAND frames (ICD message 7).
  const std::uint32_t command_id = c.can.base_id + 7U;
  bool heard = false;
  for (int i = 0; i < c.board_hw.can_rx_id_count; ++i)
    heard = heard || c.board_hw.can_rx_ids[i] == command_id;
  if (!heard) {
    r.fail(
        "%s:%d: 'board.can_rx_ids' does not hold the COMMAND ID 0x%03X (can.base_id + 7): "
        "the firmware would never receive a command",
        name, board_line, command_id);
  }
  const double fps = c.camera.frame_rate_hz;
  if (std::fabs(fps - std::round(fps)) > 1e-9) {
    r.fail("%s: 'camera.frame_rate_hz' = %g: board %s sets whole frame rates (V4L2 1/fps)", name,
           fps, c.board);
  }
}

void read_pose(Reader& r, const toml::table& root, const char* name, PoseConfig& p) noexcept {
  const toml::table* t = r.table(root, "pose");
  if (t == nullptr) return;
  static const char* const k[] = {"estimator", "drogue_diameter_m", "centre_diameter_m",
                                  "pixel_sigma"};
  r.only(*t, "pose", k, 4);
  char est[kNameCapacity];
  int line = 0;
  if (r.string(*t, "pose", "estimator", est, kNameCapacity, &line)) {
    if (std::strcmp(est, "homography") == 0) {
      p.estimator = PoseEstimator::Homography;
    } else if (std::strcmp(est, "ellipse") == 0) {
      p.estimator = PoseEstimator::Ellipse;
    } else {
      r.fail("%s:%d: 'pose.estimator' = \"%s\" is not one of homography, ellipse", name, line, est);
    }
  }
  (void)r.real(*t, "pose", "drogue_diameter_m", 0.1, 3.0, "m", p.drogue_diameter_m);
  int cline = 0;
  if (r.real(*t, "pose", "centre_diameter_m", 0.01, 3.0, "m", p.centre_diameter_m, &cline) &&
      p.centre_diameter_m >= p.drogue_diameter_m) {
    r.fail("%s:%d: 'pose.centre_diameter_m' = %g must be less than drogue_diameter_m = %g", name,
           cline, p.centre_diameter_m, p.drogue_diameter_m);
  }
  (void)r.real(*t, "pose", "pixel_sigma", 0.01, 10.0, "px", p.pixel_sigma);
}

void read_filter(Reader& r, const toml::table& root, FilterSettings& f) noexcept {
  const toml::table* t = r.table(root, "filter");
  if (t == nullptr) return;
  static const char* const k[] = {"accel_noise", "initial_velocity_sigma", "coast_time_ms"};
  r.only(*t, "filter", k, 3);
  (void)r.real(*t, "filter", "accel_noise", 1e-3, 100.0, "m/s^2/sqrt(Hz)", f.accel_noise);
  (void)r.real(*t, "filter", "initial_velocity_sigma", 1e-3, 100.0, "m/s",
               f.initial_velocity_sigma);
  std::int64_t ms = 0;
  if (r.integer(*t, "filter", "coast_time_ms", 0, 10'000, "ms", ms)) {
    f.coast_time_ns = ms * 1'000'000;
  }
}

void read_integrity(Reader& r, const toml::table& root, IntegritySettings& g) noexcept {
  const toml::table* t = r.table(root, "integrity");
  if (t == nullptr) return;
  static const char* const k[] = {"alert_limit_m",     "k",
                                  "floor_x_m",         "floor_y_m",
                                  "floor_z_m",         "unmonitored_scale",
                                  "gate_sigma",        "confirm_measurements",
                                  "max_rejections",    "min_appearance_zncc",
                                  "rim_tolerance",     "centre_tolerance",
                                  "max_accel_mps2",    "probe_outline_check"};
  r.only(*t, "integrity", k, 14);
  const char* tn = "integrity";
  (void)r.real(*t, tn, "alert_limit_m", 0.01, 10.0, "m", g.alert_limit_m);
  (void)r.real(*t, tn, "k", 1.0, 10.0, "(sigma multiple)", g.k);
  (void)r.real(*t, tn, "floor_x_m", 0.0, 10.0, "m", g.floor_m[0]);
  (void)r.real(*t, tn, "floor_y_m", 0.0, 10.0, "m", g.floor_m[1]);
  (void)r.real(*t, tn, "floor_z_m", 0.0, 10.0, "m", g.floor_m[2]);
  (void)r.real(*t, tn, "unmonitored_scale", 0.0, 1.0, "(share)", g.unmonitored_scale);
  (void)r.real(*t, tn, "gate_sigma", 1.0, 100.0, "(sigma multiple)", g.gate_sigma);
  (void)r.integer(*t, tn, "confirm_measurements", 1, 60, "measurements", g.confirm_measurements);
  (void)r.integer(*t, tn, "max_rejections", 1, 600, "measurements", g.max_rejections);
  (void)r.real(*t, tn, "max_accel_mps2", 0.0, 1000.0, "m/s^2", g.max_accel_mps2);
  (void)r.real(*t, tn, "min_appearance_zncc", -1.0, 1.0, "(ZNCC)", g.min_appearance_zncc);
  (void)r.real(*t, tn, "rim_tolerance", 0.001, 0.5, "(share)", g.rim_tolerance);
  (void)r.real(*t, tn, "centre_tolerance", 0.001, 0.5, "(share)", g.centre_tolerance);
  (void)r.boolean(*t, tn, "probe_outline_check", g.probe_outline_check);
}

void read_tracker(Reader& r, const toml::table& root, const char* name,
                  TrackerSettings& s) noexcept {
  const toml::table* t = r.table(root, "tracker");
  if (t == nullptr) return;
  static const char* const k[] = {
      "thr_a",   "thr_b_xy_px",    "thr_b_width_px", "thr_c_percent", "pyramid_levels",
      "epsilon", "max_iterations", "finest_max_iterations", "patience", "illumination",
      "mae_photometric_band"};
  r.only(*t, "tracker", k, 11);
  (void)r.real(*t, "tracker", "thr_a", 0.0, 255.0, "grey levels", s.thr_a);
  (void)r.real(*t, "tracker", "thr_b_xy_px", 0.0, 1000.0, "px", s.thr_b_xy_px);
  (void)r.real(*t, "tracker", "thr_b_width_px", 0.0, 1000.0, "px", s.thr_b_width_px);
  (void)r.real(*t, "tracker", "thr_c_percent", 0.0, 100.0, "%", s.thr_c_percent);
  (void)r.integer(*t, "tracker", "pyramid_levels", 1, 5, "levels", s.pyramid_levels);
  (void)r.real(*t, "tracker", "epsilon", 1e-12, 1.0, "(parameter step norm)", s.epsilon);
  (void)r.integer(*t, "tracker", "max_iterations", 1, 100, "iterations", s.max_iterations);
  (void)r.integer(*t, "tracker", "finest_max_iterations", 0, 100, "iterations",
                  s.finest_max_iterations);
  (void)r.integer(*t, "tracker", "patience", 1, 1000, "iterations", s.patience);
  int bline = 0;
  if (r.real(*t, "tracker", "mae_photometric_band", 0.0, 8.0, "(gain factor)",
             s.mae_photometric_band, &bline) &&
      s.mae_photometric_band > 0.0 && s.mae_photometric_band < 1.0) {
    r.fail("%s:%d: 'tracker.mae_photometric_band' = %g must be 0 (free fit) or 1 .. 8", name, bline,
           s.mae_photometric_band);
  }
  char illum[kNameCapacity];
  int iline = 0;
  if (r.string(*t, "tracker", "illumination", illum, kNameCapacity, &iline)) {
    if (std::strcmp(illum, "gain-bias") == 0) {
      s.gain_bias = true;
    } else if (std::strcmp(illum, "none") == 0) {
      s.gain_bias = false;
    } else {
      r.fail("%s:%d: 'tracker.illumination' = \"%s\" is not one of gain-bias, none", name, iline,
             illum);
    }
  }
}

void read_detector(Reader& r, const toml::table& root, DetectorSettings& d) noexcept {
  const toml::table* t = r.table(root, "detector");
  if (t == nullptr) return;
  static const char* const k[] = {"ncc_threshold", "dark_threshold", "max_templates"};
  r.only(*t, "detector", k, 3);
  (void)r.real(*t, "detector", "ncc_threshold", 0.0, 1.0, "(NCC)", d.ncc_threshold);
  (void)r.integer(*t, "detector", "dark_threshold", 0, 255, "grey levels", d.dark_threshold);
  (void)r.integer(*t, "detector", "max_templates", 1, 10, "templates", d.max_templates);
}

// [recorder]: every key required, whether or not it is enabled.
bool read_recorder(Reader& r, const toml::table& root, const char* name, const char* base_dir,
                   const char* scenario_dir, RecorderSettings& rec, io::ErrorText& error) noexcept {
  const toml::table* t = r.table(root, "recorder");
  if (t == nullptr) return true;
  static const char* const k[] = {"enabled",    "record_at_start", "dir",       "mode",
                                  "decimation", "segment_mb",      "total_mb", "ring_slots"};
  r.only(*t, "recorder", k, 8);
  (void)r.boolean(*t, "recorder", "enabled", rec.enabled);
  (void)r.boolean(*t, "recorder", "record_at_start", rec.record_at_start);
  char raw[kPathCapacity];
  int line = 0;
  if (r.string(*t, "recorder", "dir", raw, kPathCapacity, &line) &&
      !resolve(name, line, "recorder.dir", raw, base_dir, scenario_dir, rec.dir, error)) {
    return false;
  }
  char word[kNameCapacity];
  if (r.string(*t, "recorder", "mode", word, kNameCapacity, &line)) {
    if (std::strcmp(word, "full") == 0) {
      rec.mode = RecorderMode::Full;
    } else if (std::strcmp(word, "roi") == 0) {
      rec.mode = RecorderMode::Roi;
    } else {
      r.fail("%s:%d: 'recorder.mode' = \"%s\" is not one of full, roi", name, line, word);
    }
  }
  (void)r.integer(*t, "recorder", "decimation", 1, 16, "(every Nth pixel)", rec.decimation);
  (void)r.integer(*t, "recorder", "segment_mb", 1, 1024, "MiB", rec.segment_mb);
  if (r.integer(*t, "recorder", "total_mb", 1, 1 << 20, "MiB", rec.total_mb) && r.ok() &&
      rec.total_mb < rec.segment_mb) {
    const toml::node* n = t->get(std::string_view("total_mb"));
    r.fail("%s:%d: 'recorder.total_mb' = %d is less than segment_mb = %d (one segment)", name,
           n != nullptr ? line_of(*n) : 0, rec.total_mb, rec.segment_mb);
  }
  (void)r.integer(*t, "recorder", "ring_slots", 2, 1024, "cycles", rec.ring_slots);
  return true;
}

bool read_all(const toml::table& root, const char* name, const char* base_dir,
              const char* scenario_dir, const char* board, Config& c,
              io::ErrorText& error) noexcept {
  Reader r(name, error);
  static const char* const kTables[] = {"board",  "loop",      "camera",  "paths",
                                        "can",    "pose",      "filter",  "integrity",
                                        "tracker", "detector", "recorder"};
  r.only(root, nullptr, kTables, 11);
  const int board_line = read_board(r, root, name, board, c);
  read_loop(r, root, c.loop);
  read_camera(r, root, c.camera);
  if (!read_paths(r, root, name, base_dir, scenario_dir, c.paths, error)) return false;
  read_can(r, root, name, c.can);
  check_linux_board(r, name, board_line, c);
  read_pose(r, root, name, c.pose);
  read_filter(r, root, c.filter);
  read_integrity(r, root, c.integrity);
  read_tracker(r, root, name, c.tracker);
  read_detector(r, root, c.detector);
  if (!read_recorder(r, root, name, base_dir, scenario_dir, c.recorder, error)) return false;
  return r.ok();
}

void dirname_of(const char* path, char* out, int cap) noexcept {
  const char* slash = std::strrchr(path, '/');
  if (slash == nullptr) {
    (void)std::snprintf(out, static_cast<std::size_t>(cap), ".");
  } else if (slash == path) {
    (void)std::snprintf(out, static_cast<std::size_t>(cap), "/");
  } else {
    (void)std::snprintf(out, static_cast<std::size_t>(cap), "%.*s", static_cast<int>(slash - path),
                        path);
  }
}

bool finish(toml::parse_result& result, const char* name, const char* base_dir,
            const char* scenario_dir, const char* board, Config& out,
            io::ErrorText& error) noexcept {
  if (!result) {
    const toml::parse_error& e = result.error();
    error.set("%s:%d: TOML syntax error: %.*s", name, static_cast<int>(e.source().begin.line),
              static_cast<int>(e.description().size()), e.description().data());
    return false;
  }
  Config c;
  (void)std::snprintf(c.file, sizeof c.file, "%s", name);
  if (!read_all(result.table(), name, base_dir, scenario_dir, board, c, error)) return false;
  out = c;
  return true;
}

}  // namespace

bool parse(const char* text, const char* name, const char* base_dir, const char* scenario_dir,
           Config& out, io::ErrorText& error, const char* board) noexcept {
  const std::size_t n = std::strlen(text);
  // The strict subset first (toml++ 3.3 asserts on malformed input, toml_subset.hpp).
  if (!check_toml_subset(name, text, n, error)) return false;
  toml::parse_result result = toml::parse(std::string_view(text), std::string_view(name));
  return finish(result, name, base_dir, scenario_dir, board, out, error);
}

bool load(const char* path, const char* scenario_dir, ConfigText& text, Config& out,
          io::ErrorText& error, const char* board) noexcept {
  std::size_t n = 0;
  if (!detail::read_checked_text(path, "configuration file", text, n, error)) return false;
  char base[kPathCapacity];
  dirname_of(path, base, kPathCapacity);
  // Parse the bytes just checked, not the file again.
  toml::parse_result result = toml::parse(std::string_view(text.bytes, n), std::string_view(path));
  return finish(result, path, base, scenario_dir, board, out, error);
}

}  // namespace aarvis::config
