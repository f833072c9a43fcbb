#include "aarvis/can_link/can_link.hpp"

#include <cmath>

namespace aarvis::can_link {

icd::TrackState to_icd(executive::OutputState s) noexcept {
  switch (s) {
    case executive::OutputState::Standby:
      return icd::TrackState::Standby;
    case executive::OutputState::Detecting:
      return icd::TrackState::Detecting;
    case executive::OutputState::Tracking:
      return icd::TrackState::Tracking;
    case executive::OutputState::Coasting:
      return icd::TrackState::Coasting;
    case executive::OutputState::Lost:
      return icd::TrackState::Lost;
  }
  return icd::TrackState::Lost;
}

CanLink::CanLink(const CanLinkConfig& config, hal::CanBus& bus) noexcept
    : config_(config), bus_(bus), ids_{config.base_id}, receiver_(icd::IdMap{config.base_id}, config.has_recorder) {}

bool CanLink::send(hal::CanFrame& f, std::int64_t t_ns) noexcept {
  f.timestamp_ns = t_ns;
  if (bus_.send(f) == hal::CanTxResult::Sent) {
    ++counters_.sent;
    return true;
  }
  ++counters_.send_failures;
  degraded_since_status_ = true;
  return false;
}

void CanLink::publish_position(const executive::PositionReport& r) noexcept {
  if (bus_.status().state != hal::CanControllerState::ErrorActive) degraded_since_status_ = true;
  hal::CanFrame f;
  icd::DroguePos pos;
  pos.x_m = r.filtered_m[0];
  pos.y_m = r.filtered_m[1];
  pos.z_m = r.filtered_m[2];
  pos.state = to_icd(r.state);
  pos.valid = r.filtered_valid;
  icd::encode(pos, alive_.next(icd::MessageType::DroguePos), ids_, f);
  send(f, r.send_ns);

  icd::DrogueQuality q;
  q.sigma_x_m = r.filtered_sigma_m[0];
  q.sigma_y_m = r.filtered_sigma_m[1];
  q.sigma_z_m = r.filtered_sigma_m[2];
  icd::encode(q, alive_.next(icd::MessageType::DrogueQuality), ids_, f);
  send(f, r.send_ns);

  icd::DrogueCriteria c;
  c.mae_coarse = r.criteria.mae;
  c.roi_jump_xy_px = r.criteria.jump_xy_px;
  c.roi_jump_w_px = r.criteria.jump_width_px;
  c.in_image_pct = r.criteria.inside_percent;
  c.latency_ms = static_cast<double>(r.latency_ns) * 1e-6;
  c.latency_valid = r.latency_valid;  // no frame this cycle: "no frame", not 0 ms
  c.fired_mae = r.criteria.mae > config_.thr_a;
  c.fired_jump = r.criteria.jump_xy_px > config_.thr_b_xy_px ||
                 r.criteria.jump_width_px > config_.thr_b_width_px;
  c.fired_in_image = r.raw_state == executive::VisionState::Tracking &&
                     r.criteria.inside_percent < config_.thr_c_percent;
  icd::encode(c, alive_.next(icd::MessageType::DrogueCriteria), ids_, f);
  send(f, r.send_ns);

  icd::DrogueRaw raw;
  raw.valid = r.raw_valid;
  if (r.raw_valid) {
    raw.x_m = r.raw_m[0];
    raw.y_m = r.raw_m[1];
    raw.z_m = r.raw_m[2];
    raw.source = r.raw_state == executive::VisionState::Tracking ? icd::RawSource::Tracker
                                                                 : icd::RawSource::Detector;
  }
  icd::encode(raw, alive_.next(icd::MessageType::DrogueRaw), ids_, f);
  send(f, r.send_ns);

  // The bound of the DROGUE_POS just sent (none without an estimate).
  icd::DrogueIntegrity in;
  const bool have_pl = r.filtered_pl_m.maxCoeff() > 0.0;
  in.pl_x_m = have_pl ? r.filtered_pl_m[0] : HUGE_VAL;
  in.pl_y_m = have_pl ? r.filtered_pl_m[1] : HUGE_VAL;
  in.pl_z_m = have_pl ? r.filtered_pl_m[2] : HUGE_VAL;
  in.reasons = r.integrity;
  icd::encode(in, alive_.next(icd::MessageType::DrogueIntegrity), ids_, f);
  send(f, r.send_ns);

  // ICD v2: the velocity and when this estimate is true (send_ns is its
  // prediction instant), on the FC's clock once TIME_SYNC gave an offset.
  icd::DrogueVel v;
  v.valid = r.filter_running;
  if (r.filter_running) {
    v.vx_mps = r.filtered_v_mps[0];
    v.vy_mps = r.filtered_v_mps[1];
    v.vz_mps = r.filtered_v_mps[2];
    v.sigma_vx_mps = r.filtered_v_sigma_mps[0];
    v.sigma_vy_mps = r.filtered_v_sigma_mps[1];
    v.sigma_vz_mps = r.filtered_v_sigma_mps[2];
  }
  icd::encode(v, alive_.next(icd::MessageType::DrogueVel), ids_, f);
  send(f, r.send_ns);

  icd::DrogueTime tm;
  std::int64_t fc_ns = r.send_ns;
  tm.sync = fc_time_ns(r.send_ns, fc_ns) ? sync_state(r.send_ns) : icd::TimeSyncState::None;
  tm.sample_time_us = static_cast<std::uint32_t>(static_cast<std::uint64_t>(fc_ns / 1000) & 0xFFFFFFFFU);
  tm.filter_resets = static_cast<std::uint8_t>(r.filter_starts & 0xFFU);
  tm.mode = r.state == executive::OutputState::Standby ? icd::EstimateMode::Standby
            : r.filter_running                         ? icd::EstimateMode::Estimate
                                                       : icd::EstimateMode::Search;
  icd::encode(tm, alive_.next(icd::MessageType::DrogueTime), ids_, f);
  send(f, r.send_ns);
}

icd::NodeHealth node_health(std::uint16_t h, bool can_degraded) noexcept {
  if ((h & executive::kHealthCameraFault) != 0) return icd::NodeHealth::Critical;  // cannot measure
  if ((h & executive::kHealthCycleOverrun) != 0 || can_degraded) return icd::NodeHealth::Error;
  if ((h & (executive::kHealthStaleFrames | executive::kHealthTimingSlip)) != 0) {
    return icd::NodeHealth::Warning;
  }
  return icd::NodeHealth::Ok;
}

bool CanLink::fc_time_ns(std::int64_t t_ns, std::int64_t& fc_ns) const noexcept {
  if (!have_offset_) return false;
  fc_ns = t_ns + offset_ns_;
  return true;
}

icd::TimeSyncState CanLink::sync_state(std::int64_t now_ns) const noexcept {
  if (!have_offset_) return icd::TimeSyncState::None;
  return now_ns - offset_at_ns_ <= config_.sync_timeout_ns ? icd::TimeSyncState::Synced
                                                           : icd::TimeSyncState::Holdover;
}

void CanLink::on_time_sync(const hal::CanFrame& f) noexcept {
  const icd::E2eResult e = sync_checker_.check(f);
  icd::TimeSync ts;
  if (!e.accepted() || icd::decode(f, ts) != icd::DecodeStatus::Ok) {
    ++sync_counters_.rejected;
    // The next frame carries this one's transmit time, whose receive time
    // is not to be trusted: no pair across a refused frame.
    have_prev_sync_ = false;
    return;
  }
  ++sync_counters_.accepted;
  const auto counter = icd::e2e_counter(f);
  const bool follows = have_prev_sync_ && counter == ((prev_sync_counter_ + 1U) & 0x0FU);
  // Only a frame that directly follows the previous one (counter + 1) carries
  // that one's transmit time; after a loss, wait for the next pair. As in
  // DroneCAN, a pair more than 1.1 s apart is not used: 16 lost frames would
  // look like counter + 1.
  constexpr std::int64_t kMaxSyncPeriodNs = 1'100'000'000;
  if (follows && ts.previous_tx_time_us != 0U &&
      f.timestamp_ns - prev_sync_rx_ns_ <= kMaxSyncPeriodNs) {
    offset_ns_ = static_cast<std::int64_t>(ts.previous_tx_time_us) * 1000 - prev_sync_rx_ns_;
    offset_at_ns_ = f.timestamp_ns;
    if (!have_offset_ || offset_ns_ < sync_counters_.offset_min_ns) {
      sync_counters_.offset_min_ns = offset_ns_;
    }
    if (!have_offset_ || offset_ns_ > sync_counters_.offset_max_ns) {
      sync_counters_.offset_max_ns = offset_ns_;
    }
    have_offset_ = true;
    ++sync_counters_.updates;
  }
  have_prev_sync_ = true;
  prev_sync_counter_ = counter;
  prev_sync_rx_ns_ = f.timestamp_ns;
}

void CanLink::publish_status(const executive::StatusReport& s) noexcept {
  const std::int64_t t = s.uptime_ns;  // timestamp only; the bus stamps its own time
  hal::CanFrame f;
  icd::StatusA a;
  a.tracking_enabled = (s.health & executive::kHealthStandby) == 0;
  std::uint8_t h = 0;
  if ((s.health & executive::kHealthCameraFault) != 0) h |= icd::health::kCameraFault;
  if ((s.health & executive::kHealthStaleFrames) != 0) h |= icd::health::kFrameStale;
  if ((s.health & executive::kHealthCycleOverrun) != 0) h |= icd::health::kCycleOverrun;
  if ((s.health & executive::kHealthTimingSlip) != 0) h |= icd::health::kTimingSlip;
  const hal::CanStatus bs = bus_.status();
  if (degraded_since_status_ || bs.state != hal::CanControllerState::ErrorActive) {
    h |= icd::health::kCanDegraded;
  }
  const std::uint32_t rejected = receiver_.counters().rejected();
  if (rejected != rejected_at_last_status_) h |= icd::health::kCommandReject;
  a.health = h;
  a.timing_slips = s.timing_slips();
  a.dropped_frames = s.stale_frames + s.dropped_frames;
  a.cycle_time_max_ms = static_cast<double>(s.max_cycle_ns) * 1e-6;
  icd::encode(a, alive_.next(icd::MessageType::StatusA), ids_, f);
  // The interval's latched bits are cleared only once a STATUS_A carrying
  // them went out; a refused STATUS_A keeps them for the next one.
  if (send(f, t)) {
    degraded_since_status_ = false;
    rejected_at_last_status_ = rejected;
  }

  icd::StatusB b;
  b.can_errors = counters_.send_failures + bs.error_frames;
  b.commands_accepted = receiver_.counters().accepted;
  b.commands_rejected = rejected;
  icd::encode(b, alive_.next(icd::MessageType::StatusB), ids_, f);
  send(f, t);

  icd::StatusC c;
  c.version_major = config_.version[0];
  c.version_minor = config_.version[1];
  c.version_patch = config_.version[2];
  c.uptime_s = static_cast<std::uint32_t>(s.uptime_ns / 1'000'000'000LL);
  icd::encode(c, alive_.next(icd::MessageType::StatusC), ids_, f);
  send(f, t);

  icd::NodeStatus n;
  n.health = node_health(s.health, (a.health & icd::health::kCanDegraded) != 0);
  n.mode = (s.health & executive::kHealthStandby) != 0 ? icd::NodeMode::Maintenance
                                                       : icd::NodeMode::Operational;
  n.node_id = config_.node_id;
  n.uptime_s = static_cast<std::uint32_t>(s.uptime_ns / 1'000'000'000LL);
  icd::encode(n, alive_.next(icd::MessageType::NodeStatus), ids_, f);
  send(f, t);
}

bool CanLink::poll_command(executive::Command& out) noexcept {
  constexpr int kMaxFramesPerPoll = 8;  // bounded per cycle; the rest wait
  for (int i = 0; i < kMaxFramesPerPoll; ++i) {
    hal::CanFrame f;
    if (!bus_.receive(f)) return false;
    if (!f.extended && f.id == ids_.id(icd::MessageType::TimeSync)) {
      on_time_sync(f);
      continue;
    }
    if (f.extended || f.id != ids_.id(icd::MessageType::Command)) continue;  // not for us
    icd::Command c{};
    if (receiver_.receive(f, c) != icd::CommandStatus::Accepted) continue;  // counted there
    switch (c) {
      case icd::Command::Standby:
        out = executive::Command::Standby;
        break;
      case icd::Command::Track:
        out = executive::Command::Track;
        break;
      case icd::Command::Reset:
        out = executive::Command::Reset;
        break;
      case icd::Command::RecordStart:
        out = executive::Command::RecordStart;
        break;
      case icd::Command::RecordStop:
        out = executive::Command::RecordStop;
        break;
    }
    return true;
  }
  return false;
}

executive::LinkCounters CanLink::counters() const noexcept {
  executive::LinkCounters c = counters_;
  c.commands_accepted = receiver_.counters().accepted;
  c.commands_rejected = receiver_.counters().rejected();
  return c;
}

}  // namespace aarvis::can_link
