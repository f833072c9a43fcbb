// ICD v2 messages (docs/icd.md, "Change log"): the encoders and decoders of
// DROGUE_VEL, DROGUE_TIME, NODE_STATUS and TIME_SYNC (declared in messages.hpp).
#include <cmath>
#include <cstdint>

#include "aarvis/icd/messages.hpp"

// ---- ICD v2: DROGUE_VEL, DROGUE_TIME, NODE_STATUS, TIME_SYNC ----------------------

namespace aarvis::icd {

namespace {

// `width` bits (<= 48) at start bit `at`, little-endian (Intel), as the DBC.
void put_bits(CanFrame& out, unsigned at, unsigned width, std::uint64_t raw) noexcept {
  for (unsigned b = 0; b < width; ++b) {
    const unsigned bitpos = at + b;
    const auto mask = static_cast<std::uint8_t>(1U << (bitpos % 8U));
    std::uint8_t& byte = out.data[bitpos / 8U];
    byte = ((raw >> b) & 1U) != 0U ? static_cast<std::uint8_t>(byte | mask)
                                   : static_cast<std::uint8_t>(byte & ~mask);
  }
}

std::uint64_t get_bits(const CanFrame& f, unsigned at, unsigned width) noexcept {
  std::uint64_t v = 0;
  for (unsigned b = 0; b < width; ++b) {
    const unsigned bitpos = at + b;
    if (((f.data[bitpos / 8U] >> (bitpos % 8U)) & 1U) != 0U) v |= std::uint64_t{1} << b;
  }
  return v;
}

std::int32_t get_signed(const CanFrame& f, unsigned at, unsigned width) noexcept {
  const auto u = static_cast<std::int64_t>(get_bits(f, at, width));
  const std::int64_t half = std::int64_t{1} << (width - 1U);
  return static_cast<std::int32_t>(u >= half ? u - 2 * half : u);
}

constexpr double kVelRes = 100.0;    // 0.01 m/s
constexpr double kSigmaVRes = 50.0;  // 0.02 m/s
constexpr std::int32_t kVelMin = -1024;
constexpr std::int32_t kVelMax = 1023;

std::int32_t to_raw_vel(double mps) noexcept {
  if (std::isnan(mps)) return 0;
  const double r = std::round(mps * kVelRes);
  if (r <= kVelMin) return kVelMin;
  if (r >= kVelMax) return kVelMax;
  return static_cast<std::int32_t>(r);
}

std::uint32_t to_raw_sigma_vel(double mps) noexcept {
  if (!(mps >= 0.0)) return mps < 0.0 ? 0U : kSigmaVelRawNone;  // NaN: none
  const double r = std::ceil(mps * kSigmaVRes);  // up: never understate
  if (!(r < static_cast<double>(kSigmaVelRawNone))) return kSigmaVelRawNone;
  return static_cast<std::uint32_t>(r);
}

double sigma_vel_of(std::uint32_t raw) noexcept {
  return raw == kSigmaVelRawNone ? HUGE_VAL : static_cast<double>(raw) / kSigmaVRes;
}

void begin(CanFrame& out, MessageType type, const IdMap& ids) noexcept {
  const std::int64_t timestamp_ns = out.timestamp_ns;
  out = CanFrame{};
  out.timestamp_ns = timestamp_ns;
  out.id = ids.id(type);
  out.dlc = kFrameLength;
}

}  // namespace

double quantize_velocity_mps(double mps) noexcept {
  return static_cast<double>(to_raw_vel(mps)) / kVelRes;
}
double quantize_sigma_vel_mps(double mps) noexcept { return sigma_vel_of(to_raw_sigma_vel(mps)); }

const char* to_string(TimeSyncState s) noexcept {
  switch (s) {
    case TimeSyncState::None:
      return "none";
    case TimeSyncState::Synced:
      return "synced";
    case TimeSyncState::Holdover:
      return "holdover";
  }
  return "?";
}

const char* to_string(EstimateMode m) noexcept {
  switch (m) {
    case EstimateMode::Standby:
      return "standby";
    case EstimateMode::Search:
      return "search";
    case EstimateMode::Estimate:
      return "estimate";
  }
  return "?";
}

const char* to_string(NodeHealth h) noexcept {
  switch (h) {
    case NodeHealth::Ok:
      return "ok";
    case NodeHealth::Warning:
      return "warning";
    case NodeHealth::Error:
      return "error";
    case NodeHealth::Critical:
      return "critical";
  }
  return "?";
}

const char* to_string(NodeMode m) noexcept {
  switch (m) {
    case NodeMode::Operational:
      return "operational";
    case NodeMode::Initialization:
      return "initialization";
    case NodeMode::Maintenance:
      return "maintenance";
  }
  return "?";
}

// DROGUE_VEL: 12 VelValid, 13-23 VX, 24-34 VY, 35-45 VZ (s11, 0.01 m/s),
// 46-51 SigmaVX, 52-57 SigmaVY, 58-63 SigmaVZ (u6, 0.02 m/s, 63 = none).
void encode(const DrogueVel& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  begin(out, MessageType::DrogueVel, ids);
  put_bits(out, 12, 1, msg.valid ? 1U : 0U);
  put_bits(out, 13, 11, static_cast<std::uint32_t>(to_raw_vel(msg.vx_mps)) & 0x7FFU);
  put_bits(out, 24, 11, static_cast<std::uint32_t>(to_raw_vel(msg.vy_mps)) & 0x7FFU);
  put_bits(out, 35, 11, static_cast<std::uint32_t>(to_raw_vel(msg.vz_mps)) & 0x7FFU);
  put_bits(out, 46, 6, to_raw_sigma_vel(msg.sigma_vx_mps));
  put_bits(out, 52, 6, to_raw_sigma_vel(msg.sigma_vy_mps));
  put_bits(out, 58, 6, to_raw_sigma_vel(msg.sigma_vz_mps));
  e2e_protect(out, data_id(MessageType::DrogueVel), counter);
}

DecodeStatus decode(const CanFrame& frame, DrogueVel& out) noexcept {
  if (frame.dlc != kFrameLength || frame.extended) return DecodeStatus::WrongLength;
  out.valid = get_bits(frame, 12, 1) != 0U;
  out.vx_mps = static_cast<double>(get_signed(frame, 13, 11)) / kVelRes;
  out.vy_mps = static_cast<double>(get_signed(frame, 24, 11)) / kVelRes;
  out.vz_mps = static_cast<double>(get_signed(frame, 35, 11)) / kVelRes;
  out.sigma_vx_mps = sigma_vel_of(static_cast<std::uint32_t>(get_bits(frame, 46, 6)));
  out.sigma_vy_mps = sigma_vel_of(static_cast<std::uint32_t>(get_bits(frame, 52, 6)));
  out.sigma_vz_mps = sigma_vel_of(static_cast<std::uint32_t>(get_bits(frame, 58, 6)));
  return DecodeStatus::Ok;
}

// DROGUE_TIME: 12-13 TimeSync, 14-15 reserved, 16-47 SampleTime (u32 us),
// 48-55 FilterResets, 56-59 Mode, 60-63 IcdVersion.
void encode(const DrogueTime& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  begin(out, MessageType::DrogueTime, ids);
  put_bits(out, 12, 2, static_cast<std::uint32_t>(msg.sync) & 3U);
  put_bits(out, 16, 32, msg.sample_time_us);
  put_bits(out, 48, 8, msg.filter_resets);
  put_bits(out, 56, 4, static_cast<std::uint32_t>(msg.mode) & 0x0FU);
  put_bits(out, 60, 4, msg.icd_version & 0x0FU);
  e2e_protect(out, data_id(MessageType::DrogueTime), counter);
}

DecodeStatus decode(const CanFrame& frame, DrogueTime& out) noexcept {
  if (frame.dlc != kFrameLength || frame.extended) return DecodeStatus::WrongLength;
  const auto sync = static_cast<std::uint8_t>(get_bits(frame, 12, 2));
  const auto mode = static_cast<std::uint8_t>(get_bits(frame, 56, 4));
  if (get_bits(frame, 14, 2) != 0U || sync >= kTimeSyncStateCount || mode >= kEstimateModeCount) {
    return DecodeStatus::BadValue;
  }
  out.sync = static_cast<TimeSyncState>(sync);
  out.sample_time_us = static_cast<std::uint32_t>(get_bits(frame, 16, 32));
  out.filter_resets = static_cast<std::uint8_t>(get_bits(frame, 48, 8));
  out.mode = static_cast<EstimateMode>(mode);
  out.icd_version = static_cast<std::uint8_t>(get_bits(frame, 60, 4));
  return DecodeStatus::Ok;
}

// NODE_STATUS: 12-13 Health, 14-15 reserved, 16-22 NodeId, 23 reserved,
// 24-26 Mode, 27-31 reserved, 32-63 Uptime (u32 s).
void encode(const NodeStatus& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  begin(out, MessageType::NodeStatus, ids);
  put_bits(out, 12, 2, static_cast<std::uint32_t>(msg.health) & 3U);
  put_bits(out, 16, 7, msg.node_id & 0x7FU);
  put_bits(out, 24, 3, static_cast<std::uint32_t>(msg.mode) & 7U);
  put_bits(out, 32, 32, msg.uptime_s);
  e2e_protect(out, data_id(MessageType::NodeStatus), counter);
}

DecodeStatus decode(const CanFrame& frame, NodeStatus& out) noexcept {
  if (frame.dlc != kFrameLength || frame.extended) return DecodeStatus::WrongLength;
  const auto mode = static_cast<std::uint8_t>(get_bits(frame, 24, 3));
  if (get_bits(frame, 14, 2) != 0U || get_bits(frame, 23, 1) != 0U || get_bits(frame, 27, 5) != 0U ||
      mode >= kNodeModeCount) {
    return DecodeStatus::BadValue;
  }
  out.health = static_cast<NodeHealth>(get_bits(frame, 12, 2));
  out.node_id = static_cast<std::uint8_t>(get_bits(frame, 16, 7));
  out.mode = static_cast<NodeMode>(mode);
  out.uptime_s = static_cast<std::uint32_t>(get_bits(frame, 32, 32));
  return DecodeStatus::Ok;
}

// TIME_SYNC: 12-15 reserved, 16-63 PreviousTxTime (u48 us).
void encode(const TimeSync& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  begin(out, MessageType::TimeSync, ids);
  put_bits(out, 16, 48, msg.previous_tx_time_us & 0xFFFFFFFFFFFFULL);
  e2e_protect(out, data_id(MessageType::TimeSync), counter);
}

DecodeStatus decode(const CanFrame& frame, TimeSync& out) noexcept {
  if (frame.dlc != kFrameLength || frame.extended) return DecodeStatus::WrongLength;
  if (get_bits(frame, 12, 4) != 0U) return DecodeStatus::BadValue;
  out.previous_tx_time_us = get_bits(frame, 16, 48);
  return DecodeStatus::Ok;
}

}  // namespace aarvis::icd
