#pragma once
// aarvis-replay: the off-line mode. Plays a recorded sequence through the
// flight firmware itself (aarvis::app::Firmware on the host-sim board, in
// lock-step, with the firmware's configuration file), records one row per
// frame from the firmware's cycle observer and the pipeline's report, and
// writes a per-frame CSV, a summary against truth, overlay pictures, gnuplot
// plots and report.md. Host only: the standard library and exceptions are
// allowed here; every bad input raises replay::InputError naming the file
// (and line for CSV files).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace aarvis::replay {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Stopped by SIGINT/SIGTERM before the firmware ran (while checking or
// staging): nothing is kept. (A stop while the firmware runs is not an
// error: the results so far are written and marked interrupted.)
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  // Input, one of:
  std::string input;  // a scenario directory (frames/000000.pgm ...) or a directory of PGM frames
  std::string raw_file;  // a raw Y8/GREY stream (v4l2-ctl --stream-to=FILE)
  int raw_width = 0;
  int raw_height = 0;
  double raw_rate_hz = 0.0;
  bool yuyv_check = true;  // refuse a raw stream that looks like YUYV (--assume-grey: false)
  // Assets; empty: calib.yaml, probe_mask.pgm, templates/, truth.csv of the input directory.
  std::string calib;
  std::string mask;
  std::string templates;
  std::string truth;   // optional
  std::string config;  // empty: bsp/host-sim/config.toml of the source tree
  std::string out_dir = "replay-out";
  int overlay_every = 60;      // overlay every Nth frame (and every state change); 0: none
  int max_overlays = 400;      // cap on the number of overlay pictures
  bool pictures = true;        // overlays, plots, report.md
  bool progress = true;        // progress line on stderr
  bool count_compute = false;  // lock-step clock counts compute time (default: pure virtual time)
};

// One row per input frame; `status` says whether the pipeline processed it,
// and if not, why (kStatus*). Only processed rows have measurements.
constexpr const char* kStatusProcessed = "processed";
constexpr const char* kStatusUnusable = "unusable";          // nearly all black or saturated
constexpr const char* kStatusFrozen = "frozen";              // the last frame's image again
constexpr const char* kStatusMoved = "moved";  // the probe outline moved: the image's geometry
constexpr const char* kStatusStale = "stale";                // older than the stale-frame age
constexpr const char* kStatusStandby = "standby";            // tracker commanded to standby
constexpr const char* kStatusNotDelivered = "not_delivered";  // the camera never handed it out
constexpr const char* kStatusInterrupted = "interrupted";    // the run was stopped before it

struct FrameRow {
  std::uint32_t frame = 0;
  std::string status = kStatusProcessed;
  double t_s = 0.0;  // frame / frame rate
  std::uint32_t cycle = 0;
  std::string state;  // output state: detecting, tracking, coasting, lost, standby
  std::string ran;    // what the pipeline ran on the frame: detect | track
  int lost_flag = 1;  // the paper's L: 1 = the drogue was not found/kept on this frame
  bool roi_valid = false;
  double roi[4] = {};  // x, y, w, h (px)
  int levels = 0;
  double mae[4] = {};  // final MAE per tracker level (grey levels), track frames
  double mae_coarse = 0.0;
  double inside_percent = 0.0;
  double jump_xy_px = 0.0;
  double jump_w_px = 0.0;
  std::string
      criterion;  // tracker criterion fired (none, mae, jump, ...), or the detector's outcome
  bool raw_valid = false;
  double cam_m[3] = {};
  double raw_m[3] = {};
  double raw_sigma_m[3] = {};
  bool filtered_valid = false;
  double filt_m[3] = {};
  double filt_sigma_m[3] = {};
  double latency_s = 0.0;
  // Integrity (docs/integrity.md): raw_valid above is DROGUE_RAW's flag and
  // filtered_valid DROGUE_POS's (what the FC steers on); `measured` says a
  // position was computed (raw_m holds it, valid or not).
  bool measured = false;
  std::string integrity = "none";  // reason names, '+'-separated
  bool pl_valid = false;           // a protection level was computed
  double pl_m[3] = {};
  double filt_pl_m[3] = {};        // when the filter has an estimate
  bool have_filt_pl = false;
  double appearance_zncc = 0.0;    // NaN when not monitored
  double rim_scale_error = 0.0;    // NaN when not monitored
  double centre_ratio_error = 0.0; // NaN when not measured
  double inclination_deg = 0.0;    // NaN when not measured
  std::string probe_outline;       // the image geometry check (probe_outline_name)
  double probe_outline_share = 0.0;  // its share of points in place; NaN when not checked
  double probe_outline_zoom = 0.0;        // the zoom test's best zoom; NaN when not checked
  double probe_outline_zoom_score = 0.0;  // and its score (ProbeZoomCheck); NaN when not checked
  // Truth (when truth.csv is given)
  bool truth_valid = false;
  double truth_m[3] = {};
  // Truth at the instant DROGUE_POS is true (the send time: exposure + latency)
  bool truth_send_valid = false;
  double truth_send_m[3] = {};
  double truth_uv[2] = {};
  double frac_inside = 0.0;
  int centre_visible = 0;
};

struct LossSpell {
  std::uint32_t first_frame = 0;  // first frame without a valid output
  std::uint32_t frames = 0;
  std::uint32_t frames_in_view = 0;
  bool recovered = false;
  double recovery_s = 0.0;  // from the first lost frame to the next valid one
};

// Integrity against truth (integrity_report.hpp computes it).
struct IntegrityCounts {
  double alert_limit_m = 0.25;
  std::uint32_t with_truth = 0;   // measured frames that have truth
  std::uint32_t valid = 0;
  std::uint32_t nominal = 0;
  std::uint32_t misleading = 0;   // any axis
  std::uint32_t hazardous = 0;    // any axis
  std::uint32_t unavailable = 0;  // PL above the alert limit
  std::uint32_t refused = 0;      // a check fired (no PL)
  std::uint32_t refused_over_alert = 0;  // ... whose error was above the alert limit
  std::uint32_t misleading_axis[3] = {};
  std::uint32_t in_view = 0;      // frames with the drogue's centre in view (truth)
  std::uint32_t available = 0;    // ... of them valid
  double pl_median_m[3] = {};     // over valid frames
  double pl_p99_m[3] = {};
  double availability() const noexcept {
    return in_view > 0 ? static_cast<double>(available) / static_cast<double>(in_view) : 0.0;
  }
};

struct Summary {
  std::uint32_t frames = 0;        // frames in the sequence
  std::uint32_t processed = 0;     // frames the pipeline processed
  std::uint32_t unusable = 0;      // rows by status, when not processed
  std::uint32_t frozen = 0;
  std::uint32_t moved = 0;
  std::uint32_t stale = 0;
  std::uint32_t standby = 0;
  std::uint32_t not_delivered = 0;
  std::uint32_t not_reached = 0;  // after an interruption
  bool interrupted = false;       // stopped by a signal: the rows end early
  std::uint32_t valid = 0;         // frames with a valid measurement
  std::uint32_t lost = 0;          // processed frames without one
  std::uint32_t lost_in_view = 0;  // ... while the drogue was in view (truth)
  std::uint32_t detections = 0;
  std::uint32_t track_losses = 0;
  // The probe outline check (docs/integrity.md): its state after the run,
  // and the frames it refused as still learning (processed; the moved ones
  // are `moved` above).
  std::string probe_outline = "off";
  std::uint32_t outline_learning = 0;
  bool have_truth = false;
  std::uint32_t rmse_samples = 0;
  double rmse_m[3] = {};  // raw output vs truth over valid frames (the paper's RMSE)
  std::uint32_t rmse_filtered_samples = 0;
  double rmse_filtered_m[3] = {};  // filtered vs truth at send time
  double worst_error_m = 0.0;      // |raw - truth| while valid
  std::uint32_t worst_frame = 0;
  std::vector<LossSpell> spells;
  double rate_hz = 0.0;
  std::string scenario_dir;  // what the firmware played
  std::string config;
  IntegrityCounts integrity;  // when have_truth: the measurements (DROGUE_RAW + its PL)
  IntegrityCounts output;     // when have_truth: the published estimate (DROGUE_POS + DROGUE_INTEGRITY)
};

struct Result {
  std::vector<FrameRow> rows;
  Summary summary;
  std::vector<std::string> pictures;  // files written (relative to out_dir)
};

// Checks a raw Y8 stream: its size is a whole number of width*height
// frames and (yuyv_check) it does not look like YUYV (see yuyv_like);
// returns the frame count, InputError naming the file otherwise.
std::uint32_t check_raw(const std::string& raw_file, int width, int height, bool yuyv_check);

// Whether bytes look like packed YUYV rather than grey: in YUYV every other
// byte is chroma, so neighbouring bytes differ much more than bytes two
// apart (|x[j+1]-x[j]| > 2 |x[j+2]-x[j]| on average, and > 8 grey levels);
// in a grey image neighbours are at least as alike as bytes two apart.
// A scene near mid-grey (128) everywhere cannot be told apart: then false.
bool yuyv_like(const std::uint8_t* bytes, std::size_t n);

// Converts a raw Y8 stream into dir/frames/%06d.pgm (check_raw first);
// returns the frame count. `before_write`, if given, is told each file
// (relative to dir) before it is written.
std::uint32_t convert_raw(const std::string& raw_file, int width, int height,
                          const std::string& dir, bool yuyv_check = true,
                          const std::function<void(const std::string&)>& before_write = {});

// Checks a P5 frame (the one reader, io::read_pgm_header: header and size)
// against the configured size; InputError naming the file otherwise.
void check_pgm(const std::string& path, int width, int height);

// Runs the whole replay (stage, firmware, CSV, summary, pictures, report).
Result run(const Options& options);

// Only the firmware run of an already staged scenario directory (tests).
std::vector<FrameRow> run_firmware(const std::string& scenario_dir, const std::string& config,
                                   const std::string& can_log, bool count_compute,
                                   const std::function<void(std::uint32_t)>& progress = {});

// frames.csv: its columns, by name, in order (frames_csv.cpp). A column is
// added in one place: its name and how a row's cell is written.
struct CsvColumn {
  const char* name;
  std::function<std::string(const FrameRow&)> cell;  // "" for an undefined value
};
std::vector<CsvColumn> csv_columns();
void write_csv(const std::vector<FrameRow>& rows, const std::string& path);
std::string format_summary(const Summary& s);
// The frames not processed, by status ("2 unusable (...), 1 stale").
std::string not_processed_text(const Summary& s);

}  // namespace aarvis::replay
