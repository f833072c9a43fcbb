#include "aarvis/executive/executive.hpp"

#include <cmath>

#include "aarvis/integrity/faults.hpp"

namespace aarvis::executive {

const char* to_string(OutputState s) noexcept {
  switch (s) {
    case OutputState::Standby:
      return "standby";
    case OutputState::Detecting:
      return "detecting";
    case OutputState::Tracking:
      return "tracking";
    case OutputState::Coasting:
      return "coasting";
    case OutputState::Lost:
      return "lost";
  }
  return "unknown";
}

const char* stage_name(int stage) noexcept {
  switch (stage) {
    case kAcquire:
      return "acquire";
    case kDetectTrack:
      return "detect-or-track";
    case kPose:
      return "pose";
    case kPublish:
      return "publish";
    default:
      return "unknown";
  }
}

Executive::Executive(const ExecutiveConfig& config, hal::Clock& clock, hal::Camera& camera,
                     CycleWork& work, Link& link, hal::Health* health) noexcept
    : config_(config),
      clock_(clock),
      camera_(camera),
      work_(work),
      link_(link),
      health_(health),
      filter_(config.filter) {
  if (config_.period_ns <= 0) config_.period_ns = kDefaultPeriodNs;
  if (config_.status_period_cycles <= 0) config_.status_period_cycles = 1;
}

void Executive::start() noexcept { start(clock_.now_ns()); }

void Executive::start(std::int64_t anchor_ns) noexcept {
  start_ns_ = anchor_ns;
  next_k_ = 1;
}

void Executive::apply_commands() noexcept {
  // Bounded: at most a few commands per cycle; the rest wait for the next.
  constexpr int kMaxCommandsPerCycle = 4;
  for (int i = 0; i < kMaxCommandsPerCycle; ++i) {
    Command c{};
    if (!link_.poll_command(c)) break;
    ++counters_.commands;
    switch (c) {
      case Command::Standby:
        mode_ = Mode::Standby;
        break;
      case Command::Track:
        if (mode_ == Mode::Standby) {
          restart_track();
          had_track_ = false;
        }
        mode_ = Mode::Track;
        break;
      case Command::Reset:
        restart_track();
        last_tracking_ = false;
        had_track_ = false;
        break;
      case Command::RecordStart:
        record_.record_command = RecordCommand::Start;
        ++counters_.record_commands;
        break;
      case Command::RecordStop:
        record_.record_command = RecordCommand::Stop;
        ++counters_.record_commands;
        break;
    }
  }
}

bool Executive::frame_format_ok(const hal::Frame& f) const noexcept {
  if (f.luma == nullptr || f.width <= 0 || f.height <= 0) return false;
  if (config_.frame_width > 0 && f.width != config_.frame_width) return false;
  if (config_.frame_height > 0 && f.height != config_.frame_height) return false;
  const int pixel_step = f.format == hal::PixelFormat::Grey8 ? 1 : 2;
  if (f.pixel_step != pixel_step) return false;
  return f.stride_bytes >= static_cast<std::ptrdiff_t>(f.width) * pixel_step;
}

FrameCondition Executive::check_image(const hal::Frame& f) noexcept {
  if (!config_.image_check) return FrameCondition::Fresh;
  int dark = 0;
  int bright = 0;
  int live = 0;          // samples between the clipping levels
  int live_changed = 0;  // of them, different from the last checked frame's
  for (int r = 0; r < kImageSampleRows; ++r) {
    const int y = (2 * r + 1) * f.height / (2 * kImageSampleRows);
    const std::uint8_t* row = f.luma + static_cast<std::ptrdiff_t>(y) * f.stride_bytes;
    for (int c = 0; c < kImageSampleCols; ++c) {
      const int x = (2 * c + 1) * f.width / (2 * kImageSampleCols);
      const std::uint8_t v = row[static_cast<std::ptrdiff_t>(x) * f.pixel_step];
      std::uint8_t& previous = last_samples_[r * kImageSampleCols + c];
      if (v <= config_.dark_level) {
        ++dark;
      } else if (v >= config_.bright_level) {
        ++bright;
      } else {
        ++live;
        if (v != previous) ++live_changed;
      }
      previous = v;
    }
  }
  const bool had_reference = have_last_samples_;
  have_last_samples_ = true;
  const double limit = config_.unusable_fraction * static_cast<double>(kImageSamples);
  if (static_cast<double>(dark) >= limit || static_cast<double>(bright) >= limit) {
    return FrameCondition::Unusable;
  }
  if (config_.frozen_check && had_reference && live >= config_.frozen_min_samples &&
      live_changed == 0) {
    return FrameCondition::Frozen;
  }
  return FrameCondition::Fresh;
}

FrameCondition Executive::acquire(hal::Frame& frame, hal::CameraStatus& status,
                                  bool& held) noexcept {
  held = false;
  status = camera_.acquire_latest(frame, config_.acquire_timeout_ns);
  if (status != hal::CameraStatus::Ok) return FrameCondition::Missing;
  held = true;
  if (have_last_sequence_ && frame.sequence == last_sequence_) return FrameCondition::Repeated;
  // Frames the camera never handed out (driver drops, frames skipped for a
  // newer one, frames replaced by a repeat): the sequence gap. A sequence
  // that goes backwards (a driver restart) starts a new reference.
  if (have_last_sequence_) {
    const std::uint32_t d = frame.sequence - last_sequence_;
    if (d > 1U && d < 0x80000000U) counters_.sequence_gaps += d - 1U;
  }
  have_last_sequence_ = true;
  last_sequence_ = frame.sequence;
  if (!frame_format_ok(frame)) {
    // Defence in depth: the driver said Ok, but this is not the configured format.
    ++counters_.wrong_format_frames;
    status = hal::CameraStatus::WrongFormat;
    return FrameCondition::Missing;
  }
  const std::int64_t age = clock_.now_ns() - frame.exposure_ns;
  if (age > config_.stale_frame_age_ns) return FrameCondition::Stale;
  const FrameCondition image = check_image(frame);
  if (image == FrameCondition::Unusable) ++counters_.unusable_frames;
  if (image == FrameCondition::Frozen) ++counters_.frozen_frames;
  return image;
}

void Executive::restart_track() noexcept {
  work_.reset();
  filter_.reset();
  confirmed_ = 0;
  rejections_ = 0;
  lost_reset_ = true;  // the work is back to detection already: Lost does not reset it again
}

bool Executive::within_reach(const Measurement& m, const Eigen::Vector3d& pl) const noexcept {
  const integrity::IntegrityConfig& ic = config_.integrity;
  if (!last_valid_.valid || !(ic.max_accel_mps2 > 0.0)) return true;
  const std::int64_t since = m.exposure_ns - last_valid_.t_ns;
  const double dt = since > 0 ? static_cast<double>(since) * 1e-9 : 0.0;
  for (int a = 0; a < 3; ++a) {
    const double predicted = last_valid_.position[a] + last_valid_.velocity[a] * dt;
    const double vs = last_valid_.velocity_sigma[a] * dt;
    const double spread = std::sqrt(last_valid_.sigma[a] * last_valid_.sigma[a] + vs * vs);
    const double reach = ic.k * spread + last_valid_.bias[a] + pl[a] +
                         0.5 * ic.max_accel_mps2 * dt * dt;
    if (!(std::fabs(m.position_m[a] - predicted) <= reach)) return false;
  }
  return true;
}

bool Executive::fuse_measurement(const Measurement& m, PositionReport& r) noexcept {
  const integrity::IntegrityConfig& ic = config_.integrity;
  // The measurement's bound. The gate judges the measurement by all of it
  // (PL / k as its sigma); the filter fuses only the error model's sigma as
  // noise and carries the bias apart, so that averaging frames shrinks the
  // noise but not a scale error common to them (the filtered PL is k times
  // the filter's sigma plus the estimate's bias: a moderate plain run was
  // published valid 27 cm off under a filtered PL of 23 cm when the bias was
  // fused as noise, while every raw PL said 39-47 cm).
  const Eigen::Vector3d pl = integrity::protection_level(m.sigma_m, m.bias_m, ic);
  const Eigen::Vector3d gate_sigma = pl / ic.k;
  r.raw_pl_m = pl;
  if (!filter_.initialized()) confirmed_ = 0;  // a new track (start, reset, expiry)
  if (!filter_.initialized()) unconfirmed_in_filter_ = false;
  Eigen::Vector3d nu = Eigen::Vector3d::Zero();
  // The gate's prediction uncertainty is that of one period after the last
  // fused measurement, however many frames were refused since.
  if (filter_.initialized() &&
      filter_.innovation(m.exposure_ns, m.position_m, gate_sigma, nu, config_.period_ns) &&
      !(nu.maxCoeff() <= ic.gate_sigma)) {
    r.integrity |= integrity::kFaultInnovation;
    ++counters_.gate_rejections;
    // What comes after a refusal confirms itself again before it is
    // published (a zoomed frame window passed on its 3rd frame when the
    // gate still widened with the refused frames).
    confirmed_ = 0;
    return false;
  }
  // A track not yet confirmed (a new one, or one after a refusal) must be
  // where the drogue can have gone since the last valid estimate (after the
  // gate, which judges a running filter first): refused before it can start
  // a filter on a place the drogue cannot have reached.
  if (confirmed_ < ic.confirm_measurements && !within_reach(m, pl)) {
    r.integrity |= integrity::kFaultInnovation;
    ++counters_.reach_rejections;
    confirmed_ = 0;
    return false;
  }
  // Fused as noise: the error model's sigma; the bias rides beside it (kalman.hpp).
  if (!filter_.update(m.exposure_ns, m.position_m, integrity::effective_sigma(m.sigma_m, ic),
                      m.bias_m)) {
    return false;
  }
  ++confirmed_;
  unconfirmed_in_filter_ = confirmed_ < ic.confirm_measurements;
  if (unconfirmed_in_filter_) {
    r.integrity |= integrity::kFaultUnconfirmed;
    ++counters_.unconfirmed;
  } else if (!integrity::within_alert_limit(pl, ic)) {
    r.integrity |= integrity::kFaultProtection;
    ++counters_.over_alert_limit;
  } else {
    r.raw_valid = true;
  }
  return true;
}

void Executive::build_report(const Measurement& m, const CycleInput& in,
                             std::int64_t send_ns) noexcept {
  PositionReport& r = record_.report;
  r = PositionReport{};
  r.cycle = counters_.cycles;
  r.send_ns = send_ns;
  r.overrun_flag = overrun_pending_;
  r.stale_flag = in.condition == FrameCondition::Stale;
  overrun_pending_ = false;

  bool measured = false;
  r.integrity = m.integrity;
  // A frame the image check refused (black, saturated, frozen) says so in
  // the reason word: the FC sees why this cycle has no measurement.
  if (in.condition == FrameCondition::Unusable || in.condition == FrameCondition::Frozen) {
    r.integrity |= integrity::kFaultImage;
  }
  const bool attempted = m.valid || integrity::has_fault(m.integrity);
  if (mode_ == Mode::Track && integrity::has_fault(m.integrity)) ++counters_.integrity_faults;
  if (mode_ == Mode::Track && m.valid && !integrity::has_fault(m.integrity)) {
    const bool was_running = filter_.initialized();
    measured = fuse_measurement(m, r);
    if (measured && !was_running && filter_.initialized()) ++counters_.filter_starts;
    if (measured) {
      ++counters_.measurements;
      last_exposure_ns_ = m.exposure_ns;
      rejections_ = 0;
    }
  }
  // A track whose measurements keep failing the checks has lost the drogue
  // (or follows something else): back to detection and a new filter.
  if (mode_ == Mode::Track && attempted && !measured && filter_.initialized() &&
      ++rejections_ >= config_.integrity.max_rejections) {
    restart_track();
    ++counters_.integrity_resets;
  }
  if (in.condition == FrameCondition::Fresh && in.frame != nullptr) {
    r.exposure_ns = in.frame->exposure_ns;
    r.latency_ns = send_ns - in.frame->exposure_ns;
    r.latency_valid = true;
  } else {
    r.exposure_ns = last_exposure_ns_;
  }
  r.raw_fused = measured;
  if (measured) {
    r.raw_m = m.position_m;
    r.raw_sigma_m = m.sigma_m;
  }
  r.criteria = m.criteria;
  r.raw_state = m.state;
  r.filter_starts = counters_.filter_starts;

  if (mode_ == Mode::Standby) {
    filter_.reset();
    last_valid_.valid = false;  // a commanded stop: the next track starts afresh
    confirmed_ = 0;
    rejections_ = 0;
    had_track_ = false;
    r.state = OutputState::Standby;
    return;
  }
  const FilterEstimate e = filter_.evaluate(send_ns, measured);
  if (e.valid) {
    r.filter_running = true;
    r.filtered_v_mps = e.velocity;
    r.filtered_v_sigma_mps = e.velocity_sigma;
    r.filtered_m = e.position;
    r.filtered_sigma_m = e.sigma;
    r.filtered_pl_m = config_.integrity.k * e.sigma + e.bias;
    // A refused measurement was not fused: the estimate coasts on the
    // confirmed track and stays valid; one fused since, not yet confirmed,
    // makes the estimate unconfirmed too.
    r.filtered_valid = !unconfirmed_in_filter_ &&
                       integrity::within_alert_limit(r.filtered_pl_m, config_.integrity);
    if (r.filtered_valid) {
      last_valid_ = LastValid{true,       send_ns,  e.position, e.velocity,
                              e.sigma,    e.velocity_sigma, e.bias};
    }
  }
  if (measured) {
    r.state = OutputState::Tracking;
  } else if (e.valid) {
    r.state = OutputState::Coasting;
    ++counters_.coasting_cycles;
  } else if (had_track_) {
    r.state = OutputState::Lost;  // the coast time ran out; back to Detecting on reset
    // A track older than the coast time is not resumed: the drogue may be
    // anywhere now, and the tracker's small-motion assumption no longer
    // holds (a long camera outage resumed tracking 30 cm off). Back to
    // detection, once per loss.
    if (!lost_reset_) {
      work_.reset();
      confirmed_ = 0;
      rejections_ = 0;
      lost_reset_ = true;
      ++counters_.lost_resets;
    }
  } else {
    r.state = OutputState::Detecting;
  }
  if (measured) {
    had_track_ = true;
    lost_reset_ = false;
  }
}

const CycleRecord& Executive::step() noexcept {
  const std::uint64_t k = next_k_;
  std::int64_t dl = deadline(k);
  clock_.sleep_until(dl);
  const std::int64_t wake = clock_.now_ns();

  record_.index = k;
  record_.deadline_ns = dl;
  record_.wake_ns = wake;
  record_.overran = false;
  record_.skipped = 0;
  record_.record_command = RecordCommand::None;
  const std::int64_t late = wake - dl;
  counters_.wake_latency.add(late);
  if (late > config_.late_wakeup_ns) {
    ++counters_.late_wakeups;
    slip_since_status_ = true;
  }

  apply_commands();

  // Stage: acquire.
  hal::Frame frame{};
  hal::CameraStatus cam = hal::CameraStatus::Ok;
  bool held = false;
  const FrameCondition cond = acquire(frame, cam, held);
  const std::int64_t t_acq = clock_.now_ns();
  switch (cond) {
    case FrameCondition::Fresh:
      ++counters_.fresh_frames;
      break;
    case FrameCondition::Stale:
      ++counters_.stale_frames;
      stale_since_status_ = true;
      break;
    case FrameCondition::Repeated:
      ++counters_.repeated_frames;
      stale_since_status_ = true;  // the same data again: stale
      break;
    case FrameCondition::Missing:
      ++counters_.missing_frames;
      break;
    case FrameCondition::Unusable:
    case FrameCondition::Frozen:  // the camera's image stopped: a camera fault
      camera_fault_since_status_ = true;
      break;
  }
  if (cam != hal::CameraStatus::Ok) {
    ++counters_.camera_faults;
    camera_fault_since_status_ = true;
  }

  CycleInput in;
  in.frame = cond == FrameCondition::Fresh ? &frame : nullptr;
  in.camera = cam;
  in.condition = cond;
  in.now_ns = wake;
  in.deadline_ns = dl;

  // Stages: detect-or-track, pose.
  Measurement m;
  if (mode_ == Mode::Track) work_.detect_or_track(in);
  const std::int64_t t_det = clock_.now_ns();
  if (mode_ == Mode::Track) work_.estimate_pose(m);
  const std::int64_t t_pose = clock_.now_ns();
  if (cond == FrameCondition::Fresh && m.image_moved) {  // the camera's image moved
    ++counters_.moved_images;
    camera_fault_since_status_ = true;
  }
  if (held) camera_.release(frame);
  if (cond != FrameCondition::Fresh) m.valid = false;  // never publish an unprocessed frame

  const bool tracking = m.state == VisionState::Tracking;
  if (mode_ == Mode::Track) {
    if (tracking && !last_tracking_) ++counters_.detections;
    if (!tracking && last_tracking_) ++counters_.track_losses;
    last_tracking_ = tracking;
  }

  // Stage: filter + publish.
  build_report(m, in, t_pose);
  link_.publish_position(record_.report);
  if (record_.report.latency_valid) counters_.send_latency.add(record_.report.latency_ns);
  ++counters_.cycles;
  if (counters_.cycles % static_cast<std::uint32_t>(config_.status_period_cycles) == 0) {
    link_.publish_status(status());
    ++status_sequence_;
    overrun_since_status_ = false;
    slip_since_status_ = false;
    stale_since_status_ = false;
    camera_fault_since_status_ = false;
    max_cycle_since_status_ = 0;
  }
  const std::int64_t t_end = clock_.now_ns();

  StageTimes& st = record_.stages;
  st.ns[kAcquire] = t_acq - wake;
  st.ns[kDetectTrack] = t_det - t_acq;
  st.ns[kPose] = t_pose - t_det;
  st.ns[kPublish] = t_end - t_pose;
  for (int s = 0; s < kStageCount; ++s) {
    if (st.ns[s] > config_.stage_budget_ns[s]) {
      ++counters_.budget_overruns[s];
      slip_since_status_ = true;
    }
    if (st.ns[s] > counters_.max_stage_ns[s]) counters_.max_stage_ns[s] = st.ns[s];
  }
  counters_.cycle_time.add(t_end - wake);
  if (t_end - wake > max_cycle_since_status_) max_cycle_since_status_ = t_end - wake;

  // Next deadline; overrun policy: skip to the first boundary after t_end.
  std::uint64_t next = k + 1;
  if (t_end > deadline(next)) {
    record_.overran = true;
    ++counters_.cycle_overruns;
    overrun_pending_ = true;
    overrun_since_status_ = true;
    const std::int64_t past = t_end - start_ns_;
    const std::uint64_t first_after = static_cast<std::uint64_t>(past / config_.period_ns) + 1U;
    record_.skipped = static_cast<std::uint32_t>(first_after - next);
    counters_.skipped_periods += record_.skipped;
    next = first_after;
  }
  next_k_ = next;

  record_.end_ns = t_end;
  record_.frame = cond;
  record_.camera = cam;
  record_.frame_sequence = frame.sequence;
  record_.measurement = m;
  if (health_ != nullptr) {
    health_->kick_watchdog();
    health_->set_healthy(cam == hal::CameraStatus::Ok);
  }
  return record_;
}

StatusReport Executive::status() const noexcept {
  StatusReport s;
  s.sequence = status_sequence_;
  s.cycles = counters_.cycles;
  s.cycle_overruns = counters_.cycle_overruns;
  s.skipped_periods = counters_.skipped_periods;
  s.late_wakeups = counters_.late_wakeups;
  for (int i = 0; i < kStageCount; ++i) s.budget_overruns += counters_.budget_overruns[i];
  s.stale_frames = counters_.stale_frames;
  s.missing_frames = counters_.missing_frames;
  // Frames that existed but were never processed. The executive counts them
  // from the sequence numbers itself rather than trusting the driver's count.
  s.dropped_frames = counters_.sequence_gaps + counters_.wrong_format_frames +
                     counters_.unusable_frames + counters_.frozen_frames;
  const LinkCounters lc = link_.counters();
  s.can_errors = lc.send_failures;
  s.commands_rejected = lc.commands_rejected;
  s.max_cycle_ns = max_cycle_since_status_;
  s.uptime_ns = clock_.now_ns() - start_ns_;
  std::uint16_t h = 0;
  if (camera_fault_since_status_) h |= kHealthCameraFault;
  if (stale_since_status_) h |= kHealthStaleFrames;
  if (overrun_since_status_) h |= kHealthCycleOverrun;
  if (slip_since_status_) h |= kHealthTimingSlip;
  // CAN faults of the interval are latched by the link (it sees every send
  // and the controller state); see firmware/can_link/src/can_link.cpp.
  if (mode_ == Mode::Standby) h |= kHealthStandby;
  if (record_.report.state == OutputState::Coasting) h |= kHealthCoasting;
  s.health = h;
  return s;
}

}  // namespace aarvis::executive
