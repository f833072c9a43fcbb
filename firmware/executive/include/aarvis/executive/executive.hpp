#pragma once
// The deterministic rate group: one cycle every period_ns on absolute
// deadlines of the monotonic clock (deadline k = start + k * period, computed,
// never accumulated: no drift). Each cycle:
//
//   wake at the deadline -> acquire the newest frame -> detect-or-track ->
//   pose -> filter + publish DROGUE_POS/QUALITY (STATUS every Nth cycle)
//
// Slips are counted the way F Prime's rate groups count them:
//  - late wake-up: woke more than late_wakeup_ns after the deadline;
//  - stage budget overrun: a stage took longer than its budget;
//  - cycle overrun: the cycle ended after the next deadline. Overrun policy:
//    the executive never runs cycles back to back to catch up; it skips to
//    the first period boundary after the cycle's end, counts every boundary
//    it passed as a skipped period, and sets the report's overrun_flag of the
//    next cycle and the cycle-overrun health bit in the next STATUS.
// A late wake-up or a stage budget overrun sets the timing-slip health bit
// of the next STATUS (StatusReport::timing_slips() counts all three).
// No heap: everything is sized at construction.
#include <cstdint>

#include "aarvis/executive/cycle_work.hpp"
#include "aarvis/executive/histogram.hpp"
#include "aarvis/executive/kalman.hpp"
#include "aarvis/executive/link.hpp"
#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/hal/health.hpp"
#include "aarvis/integrity/protection.hpp"

namespace aarvis::executive {

inline constexpr std::int64_t kDefaultPeriodNs = 16'666'667;

enum Stage : int { kAcquire = 0, kDetectTrack = 1, kPose = 2, kPublish = 3, kStageCount = 4 };
const char* stage_name(int stage) noexcept;

struct ExecutiveConfig {
  std::int64_t period_ns = kDefaultPeriodNs;
  std::int64_t late_wakeup_ns = 500'000;
  std::int64_t stage_budget_ns[kStageCount] = {2'000'000, 10'000'000, 1'000'000, 1'000'000};
  std::int64_t acquire_timeout_ns = 2'000'000;   // how long acquire waits for a frame
  std::int64_t stale_frame_age_ns = 50'000'000;  // older frames are not processed
  int status_period_cycles = 12;                 // STATUS every 12th cycle: 5 Hz
  // Expected frame size (0: not checked). A frame of another size, a null
  // plane, a pixel step other than 1 (grey) / 2 (YUYV luma) or a stride too
  // small for its rows is refused as WrongFormat, whatever the driver said.
  int frame_width = 0;
  int frame_height = 0;
  // Image check of every fresh frame on a 32 x 24 grid of samples: at least
  // unusable_fraction of them <= dark_level, or >= bright_level, makes the
  // frame Unusable (black: lens cap, sensor fault; saturated: sun, flash).
  bool image_check = true;
  int dark_level = 8;
  int bright_level = 247;
  double unusable_fraction = 0.98;
  // Frozen-image check on the same samples: a frame with a new sequence
  // number whose every sample between dark_level and bright_level equals the
  // last checked frame's is Frozen (old content: a live sensor's temporal
  // noise makes hundreds of equal samples impossible; a 1 s freeze was
  // published valid 42 cm off before this check). At least
  // frozen_min_samples such samples are needed for a verdict: a nearly
  // clipped frame proves nothing. Off only for a camera that repeats its
  // image on purpose (the instruction-count program's fixed test frame).
  bool frozen_check = true;
  int frozen_min_samples = 64;
  FilterConfig filter;
  // Innovation gate, track confirmation, protection levels, alert limit.
  integrity::IntegrityConfig integrity;
};

struct StageTimes {
  std::int64_t ns[kStageCount] = {};
};

struct ExecutiveCounters {
  std::uint32_t cycles = 0;
  std::uint32_t late_wakeups = 0;
  std::uint32_t cycle_overruns = 0;
  std::uint32_t skipped_periods = 0;
  std::uint32_t budget_overruns[kStageCount] = {};
  std::uint32_t fresh_frames = 0;
  std::uint32_t stale_frames = 0;
  std::uint32_t repeated_frames = 0;
  std::uint32_t missing_frames = 0;       // no frame: timeout or camera error (incl. wrong format)
  std::uint32_t camera_faults = 0;        // cycles whose camera status was not Ok
  std::uint32_t wrong_format_frames = 0;  // frames refused by the executive's format check
  std::uint32_t unusable_frames = 0;      // black or saturated frames (image check)
  std::uint32_t frozen_frames = 0;        // new sequence, the last frame's image (image check)
  std::uint32_t moved_images = 0;         // fresh frames the work found moved (image_moved)
  std::uint32_t sequence_gaps = 0;        // frames never handed out: sum of sequence gaps
  std::uint32_t measurements = 0;         // valid pose measurements
  std::uint32_t detections = 0;           // Detecting -> Tracking transitions
  std::uint32_t track_losses = 0;         // Tracking -> Detecting transitions
  std::uint32_t coasting_cycles = 0;
  std::uint32_t lost_resets = 0;  // Lost entered: the vision work was sent back to detection
  std::uint32_t commands = 0;
  std::uint32_t record_commands = 0;  // of them, record-start / record-stop (handed on)
  // Integrity (docs/integrity.md): measurements not fused, by the first reason.
  std::uint32_t integrity_faults = 0;    // the pipeline flagged the measurement
  std::uint32_t gate_rejections = 0;     // outside the innovation gate
  std::uint32_t unconfirmed = 0;         // fused, but the track was not yet confirmed
  std::uint32_t over_alert_limit = 0;    // fused, PL above the alert limit
  std::uint32_t integrity_resets = 0;    // tracks ended by max_rejections in a row
  std::uint32_t reach_rejections = 0;    // a new track out of reach of the last valid estimate
  std::uint32_t filter_starts = 0;       // a measurement started a new filter (DROGUE_TIME)
  DurationHistogram cycle_time{20'000};    // wake to end of publish, 20 us bins
  DurationHistogram wake_latency{2'000};   // wake minus deadline, 2 us bins (4 ms range)
  DurationHistogram send_latency{20'000};  // exposure to send, 20 us bins
  std::int64_t max_stage_ns[kStageCount] = {};
};

// A record-start / record-stop COMMAND accepted this cycle (the last one if
// several came): the executive does not record, firmware/app starts or
// stops the flight recorder on it after the cycle.
enum class RecordCommand : std::uint8_t { None, Start, Stop };

// What one cycle did (for the live line, the summary and the tests).
struct CycleRecord {
  std::uint64_t index = 0;  // period boundary number k
  std::int64_t deadline_ns = 0;
  std::int64_t wake_ns = 0;
  std::int64_t end_ns = 0;
  StageTimes stages;
  FrameCondition frame = FrameCondition::Missing;
  hal::CameraStatus camera = hal::CameraStatus::Ok;
  std::uint32_t frame_sequence = 0;
  bool overran = false;       // ended after the next deadline
  std::uint32_t skipped = 0;  // period boundaries skipped after this cycle
  Measurement measurement;
  PositionReport report;
  RecordCommand record_command = RecordCommand::None;
};

enum class Mode : std::uint8_t { Standby, Track };

class Executive {
 public:
  // `health` may be null. All references must outlive the executive.
  Executive(const ExecutiveConfig& config, hal::Clock& clock, hal::Camera& camera, CycleWork& work,
            Link& link, hal::Health* health) noexcept;

  // Anchors the deadline grid: deadline k = anchor + k * period (k >= 1),
  // anchor = now, or a given time (to phase the cycles to the camera).
  void start() noexcept;
  void start(std::int64_t anchor_ns) noexcept;
  // Runs one cycle: sleeps until the next deadline, then does the work.
  const CycleRecord& step() noexcept;

  void set_mode(Mode m) noexcept { mode_ = m; }
  Mode mode() const noexcept { return mode_; }
  const ExecutiveCounters& counters() const noexcept { return counters_; }
  const CycleRecord& last() const noexcept { return record_; }
  std::int64_t start_ns() const noexcept { return start_ns_; }
  std::int64_t next_deadline_ns() const noexcept { return deadline(next_k_); }
  const DroguePositionFilter& filter() const noexcept { return filter_; }
  StatusReport status() const noexcept;

 private:
  std::int64_t deadline(std::uint64_t k) const noexcept {
    return start_ns_ + static_cast<std::int64_t>(k) * config_.period_ns;
  }
  void apply_commands() noexcept;
  FrameCondition acquire(hal::Frame& frame, hal::CameraStatus& status, bool& held) noexcept;
  bool frame_format_ok(const hal::Frame& f) const noexcept;
  // The image check of a fresh frame: Fresh, Unusable or Frozen. Keeps the
  // frame's samples as the next frame's reference.
  FrameCondition check_image(const hal::Frame& f) noexcept;
  void build_report(const Measurement& m, const CycleInput& in, std::int64_t send_ns) noexcept;
  // Whether a new track's measurement (its PL `pl`) lies where the drogue
  // can have gone since the last valid estimate (IntegrityConfig::max_accel_mps2).
  bool within_reach(const Measurement& m, const Eigen::Vector3d& pl) const noexcept;
  // Gate, fuse and bound this cycle's measurement; returns whether it was fused.
  bool fuse_measurement(const Measurement& m, PositionReport& r) noexcept;
  void restart_track() noexcept;

  ExecutiveConfig config_;
  hal::Clock& clock_;
  hal::Camera& camera_;
  CycleWork& work_;
  Link& link_;
  hal::Health* health_;
  DroguePositionFilter filter_;
  Mode mode_ = Mode::Track;
  std::int64_t start_ns_ = 0;
  std::uint64_t next_k_ = 1;
  bool have_last_sequence_ = false;
  std::uint32_t last_sequence_ = 0;
  static constexpr int kImageSampleCols = 32;
  static constexpr int kImageSampleRows = 24;
  static constexpr int kImageSamples = kImageSampleCols * kImageSampleRows;
  std::uint8_t last_samples_[kImageSamples] = {};  // the last checked frame's samples
  bool have_last_samples_ = false;
  bool overrun_pending_ = false;       // for the next DROGUE_POS
  bool overrun_since_status_ = false;  // for the next STATUS: a cycle overrun
  bool slip_since_status_ = false;     // for the next STATUS: late wake-up / budget overrun
  bool stale_since_status_ = false;
  bool camera_fault_since_status_ = false;
  bool last_tracking_ = false;
  bool had_track_ = false;  // a track existed and coasted out: Lost, not Detecting
  bool lost_reset_ = false;  // the work was reset to detection on entering Lost
  int confirmed_ = 0;        // consecutive fused measurements of this track
  int rejections_ = 0;       // consecutive measurements not fused while the filter runs
  bool unconfirmed_in_filter_ = false;  // the filter holds a measurement not yet confirmed
  std::int64_t last_exposure_ns_ = 0;
  // The last valid estimate (DROGUE_POS valid), for the reachability check
  // of the next track: a fault held long enough to end a track (a shifted
  // raster, a spliced stream) starts a new one at a place the drogue cannot
  // have reached (12 frames of a raster shift were published 104 cm off).
  struct LastValid {
    bool valid = false;
    std::int64_t t_ns = 0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_sigma = Eigen::Vector3d::Zero();
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  };
  LastValid last_valid_{};
  std::uint32_t status_sequence_ = 0;
  std::int64_t max_cycle_since_status_ = 0;
  ExecutiveCounters counters_;
  CycleRecord record_;
};

}  // namespace aarvis::executive
