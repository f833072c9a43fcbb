#include "aarvis/icd/messages.hpp"

#include <cmath>

namespace aarvis::icd {

namespace {

// raw = round(value * scale), half away from zero, saturated to [lo, hi];
// NaN -> 0. `scale` is LSBs per unit, an exact integer (1000, 100, 10, 2), so
// value * scale is exact or correctly rounded.
std::int32_t quantize(double value, double scale, std::int32_t lo, std::int32_t hi) noexcept {
  if (std::isnan(value)) {
    return 0;
  }
  const double scaled = std::round(value * scale);
  if (scaled <= static_cast<double>(lo)) {
    return lo;
  }
  if (scaled >= static_cast<double>(hi)) {
    return hi;
  }
  return static_cast<std::int32_t>(scaled);
}

// Scales in LSBs per physical unit (resolution = 1 / scale).
constexpr double kMm = 1000.0;                // position, sigma: 1 mm
constexpr double kMaeRes = 2.0;               // 0.5 grey level
constexpr double kJumpRes = 10.0;             // 0.1 px
constexpr double kInImageRes = 2.0;           // 0.5 %
constexpr double kLatencyRes = 100.0;         // 0.01 ms
constexpr double kCycleRes = 10.0;            // 0.1 ms
constexpr std::int32_t kInImageMaxRaw = 200;  // 100 %

void start(CanFrame& out, MessageType type, const IdMap& ids) noexcept {
  const std::int64_t timestamp_ns = out.timestamp_ns;
  out = CanFrame{};
  out.timestamp_ns = timestamp_ns;
  out.id = ids.id(type);
  out.dlc = kFrameLength;
}

void finish(CanFrame& out, MessageType type, std::uint8_t counter) noexcept {
  e2e_protect(out, data_id(type), counter);
}

void put_u8(CanFrame& out, std::size_t at, std::int32_t raw) noexcept {
  out.data[at] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(raw) & 0xFFU);
}

void put_u16(CanFrame& out, std::size_t at, std::uint32_t raw) noexcept {
  out.data[at] = static_cast<std::uint8_t>(raw & 0xFFU);
  out.data[at + 1] = static_cast<std::uint8_t>((raw >> 8U) & 0xFFU);
}

void put_i16(CanFrame& out, std::size_t at, std::int16_t raw) noexcept {
  put_u16(out, at, static_cast<std::uint16_t>(raw));
}

std::uint32_t get_u16(const CanFrame& f, std::size_t at) noexcept {
  return static_cast<std::uint32_t>(f.data[at]) |
         (static_cast<std::uint32_t>(f.data[at + 1]) << 8U);
}

std::int16_t get_i16(const CanFrame& f, std::size_t at) noexcept {
  const std::uint32_t u = get_u16(f, at);
  return static_cast<std::int16_t>(u >= 0x8000U ? static_cast<std::int32_t>(u) - 0x10000
                                                : static_cast<std::int32_t>(u));
}

std::uint8_t high_nibble(const CanFrame& f) noexcept {
  return static_cast<std::uint8_t>(f.data[1] >> 4U);
}

void set_high_nibble(CanFrame& f, std::uint32_t nibble) noexcept {
  f.data[1] = static_cast<std::uint8_t>((f.data[1] & 0x0FU) | ((nibble & 0x0FU) << 4U));
}

bool shape_ok(const CanFrame& f) noexcept { return f.dlc == kFrameLength && !f.extended; }

// Decoded value: raw / scale, the double nearest to the exact value.
double raw_to(std::int32_t raw, double scale) noexcept { return static_cast<double>(raw) / scale; }

std::uint32_t bit(bool b, std::uint32_t shift) noexcept { return (b ? 1U : 0U) << shift; }

void put_position(CanFrame& out, double x, double y, double z) noexcept {
  put_i16(out, 2, to_raw_mm(x));
  put_i16(out, 4, to_raw_mm(y));
  put_i16(out, 6, to_raw_mm(z));
}

void get_position(const CanFrame& f, double& x, double& y, double& z) noexcept {
  x = raw_to(get_i16(f, 2), kMm);
  y = raw_to(get_i16(f, 4), kMm);
  z = raw_to(get_i16(f, 6), kMm);
}

// 12-bit fields at bit offsets 16, 28, 40, 52 (little-endian, Intel).
void put_u12(CanFrame& out, int bit_offset, std::uint32_t raw) noexcept {
  for (int b = 0; b < 12; ++b) {
    const int at = bit_offset + b;
    const auto mask = static_cast<std::uint8_t>(1U << static_cast<unsigned>(at % 8));
    const std::size_t byte = static_cast<std::size_t>(at / 8);
    if (((raw >> static_cast<unsigned>(b)) & 1U) != 0U) {
      out.data[byte] = static_cast<std::uint8_t>(out.data[byte] | mask);
    } else {
      out.data[byte] = static_cast<std::uint8_t>(out.data[byte] & ~mask);
    }
  }
}

std::uint32_t get_u12(const CanFrame& f, int bit_offset) noexcept {
  std::uint32_t v = 0;
  for (int b = 0; b < 12; ++b) {
    const int at = bit_offset + b;
    if (((f.data[static_cast<std::size_t>(at / 8)] >> static_cast<unsigned>(at % 8)) & 1U) != 0U) {
      v |= 1U << static_cast<unsigned>(b);
    }
  }
  return v;
}

}  // namespace

// ---- names -------------------------------------------------------------------

const char* to_string(MessageType type) noexcept {
  switch (type) {
    case MessageType::DroguePos:
      return "DROGUE_POS";
    case MessageType::DrogueQuality:
      return "DROGUE_QUALITY";
    case MessageType::DrogueCriteria:
      return "DROGUE_CRITERIA";
    case MessageType::DrogueRaw:
      return "DROGUE_RAW";
    case MessageType::StatusA:
      return "STATUS_A";
    case MessageType::StatusB:
      return "STATUS_B";
    case MessageType::StatusC:
      return "STATUS_C";
    case MessageType::Command:
      return "COMMAND";
    case MessageType::DrogueIntegrity:
      return "DROGUE_INTEGRITY";
    case MessageType::DrogueVel:
      return "DROGUE_VEL";
    case MessageType::DrogueTime:
      return "DROGUE_TIME";
    case MessageType::NodeStatus:
      return "NODE_STATUS";
    case MessageType::TimeSync:
      return "TIME_SYNC";
  }
  return "?";
}

const char* to_string(TrackState state) noexcept {
  switch (state) {
    case TrackState::Standby:
      return "standby";
    case TrackState::Detecting:
      return "detecting";
    case TrackState::Tracking:
      return "tracking";
    case TrackState::Coasting:
      return "coasting";
    case TrackState::Lost:
      return "lost";
  }
  return "?";
}

const char* to_string(RawSource source) noexcept {
  switch (source) {
    case RawSource::None:
      return "none";
    case RawSource::Detector:
      return "detector";
    case RawSource::Tracker:
      return "tracker";
  }
  return "?";
}

const char* to_string(Command command) noexcept {
  switch (command) {
    case Command::Standby:
      return "standby";
    case Command::Track:
      return "track";
    case Command::Reset:
      return "reset";
    case Command::RecordStart:
      return "record-start";
    case Command::RecordStop:
      return "record-stop";
  }
  return "?";
}

const char* to_string(DecodeStatus status) noexcept {
  switch (status) {
    case DecodeStatus::Ok:
      return "ok";
    case DecodeStatus::WrongLength:
      return "wrong-length";
    case DecodeStatus::BadValue:
      return "bad-value";
  }
  return "?";
}

const char* to_string(CommandStatus status) noexcept {
  switch (status) {
    case CommandStatus::Accepted:
      return "accepted";
    case CommandStatus::WrongId:
      return "wrong-id";
    case CommandStatus::WrongLength:
      return "wrong-length";
    case CommandStatus::BadCrc:
      return "bad-crc";
    case CommandStatus::WrongDataId:
      return "wrong-data-id";
    case CommandStatus::BadCounter:
      return "bad-counter";
    case CommandStatus::BadValue:
      return "bad-value";
    case CommandStatus::NoRecorder:
      return "no-recorder";
  }
  return "?";
}

bool IdMap::lookup(std::uint32_t can_id, MessageType& type) const noexcept {
  if (can_id < base_id || can_id >= base_id + kMessageCount) {
    return false;
  }
  type = static_cast<MessageType>(can_id - base_id);
  return true;
}

// ---- quantisation ----------------------------------------------------------------

std::int16_t to_raw_mm(double metres) noexcept {
  return static_cast<std::int16_t>(quantize(metres, kMm, -32768, 32767));
}

std::uint16_t to_raw_mm_unsigned(double metres) noexcept {
  return static_cast<std::uint16_t>(quantize(metres, kMm, 0, 65535));
}

double quantize_position_m(double metres) noexcept { return raw_to(to_raw_mm(metres), kMm); }

double quantize_sigma_m(double metres) noexcept { return raw_to(to_raw_mm_unsigned(metres), kMm); }

// ---- DROGUE_POS --------------------------------------------------------------------

void encode(const DroguePos& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  start(out, MessageType::DroguePos, ids);
  set_high_nibble(out, (static_cast<std::uint32_t>(msg.state) & 0x07U) | bit(msg.valid, 3));
  put_position(out, msg.x_m, msg.y_m, msg.z_m);
  finish(out, MessageType::DroguePos, counter);
}

DecodeStatus decode(const CanFrame& frame, DroguePos& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  const std::uint8_t nibble = high_nibble(frame);
  const auto state = static_cast<std::uint8_t>(nibble & 0x07U);
  if (state >= kTrackStateCount) {
    return DecodeStatus::BadValue;
  }
  out.state = static_cast<TrackState>(state);
  out.valid = (nibble & 0x08U) != 0U;
  get_position(frame, out.x_m, out.y_m, out.z_m);
  return DecodeStatus::Ok;
}

// ---- DROGUE_QUALITY ---------------------------------------------------------------

void encode(const DrogueQuality& msg, std::uint8_t counter, const IdMap& ids,
            CanFrame& out) noexcept {
  start(out, MessageType::DrogueQuality, ids);
  put_u16(out, 2, to_raw_mm_unsigned(msg.sigma_x_m));
  put_u16(out, 4, to_raw_mm_unsigned(msg.sigma_y_m));
  put_u16(out, 6, to_raw_mm_unsigned(msg.sigma_z_m));
  finish(out, MessageType::DrogueQuality, counter);
}

DecodeStatus decode(const CanFrame& frame, DrogueQuality& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  if (high_nibble(frame) != 0U) {
    return DecodeStatus::BadValue;
  }
  out.sigma_x_m = raw_to(static_cast<std::int32_t>(get_u16(frame, 2)), kMm);
  out.sigma_y_m = raw_to(static_cast<std::int32_t>(get_u16(frame, 4)), kMm);
  out.sigma_z_m = raw_to(static_cast<std::int32_t>(get_u16(frame, 6)), kMm);
  return DecodeStatus::Ok;
}

// ---- DROGUE_CRITERIA -------------------------------------------------------------

void encode(const DrogueCriteria& msg, std::uint8_t counter, const IdMap& ids,
            CanFrame& out) noexcept {
  start(out, MessageType::DrogueCriteria, ids);
  set_high_nibble(out, bit(msg.fired_mae, 0) | bit(msg.fired_jump, 1) | bit(msg.fired_in_image, 2));
  put_u8(out, 2, quantize(msg.mae_coarse, kMaeRes, 0, 255));
  put_u8(out, 3, quantize(msg.roi_jump_xy_px, kJumpRes, 0, 255));
  put_u8(out, 4, quantize(msg.roi_jump_w_px, kJumpRes, 0, 255));
  put_u8(out, 5, quantize(msg.in_image_pct, kInImageRes, 0, kInImageMaxRaw));
  // The top raw value means "no frame this cycle", so a real latency saturates below it.
  const std::int32_t latency = quantize(msg.latency_ms, kLatencyRes, 0, static_cast<std::int32_t>(kLatencyRawNoFrame) - 1);
  put_u16(out, 6, msg.latency_valid ? static_cast<std::uint32_t>(latency) : kLatencyRawNoFrame);
  finish(out, MessageType::DrogueCriteria, counter);
}

DecodeStatus decode(const CanFrame& frame, DrogueCriteria& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  const std::uint8_t nibble = high_nibble(frame);
  if ((nibble & 0x08U) != 0U || frame.data[5] > kInImageMaxRaw) {
    return DecodeStatus::BadValue;
  }
  out.fired_mae = (nibble & 0x01U) != 0U;
  out.fired_jump = (nibble & 0x02U) != 0U;
  out.fired_in_image = (nibble & 0x04U) != 0U;
  out.mae_coarse = raw_to(frame.data[2], kMaeRes);
  out.roi_jump_xy_px = raw_to(frame.data[3], kJumpRes);
  out.roi_jump_w_px = raw_to(frame.data[4], kJumpRes);
  out.in_image_pct = raw_to(frame.data[5], kInImageRes);
  const std::uint32_t latency = get_u16(frame, 6);
  out.latency_valid = latency != kLatencyRawNoFrame;
  out.latency_ms = out.latency_valid ? raw_to(static_cast<std::int32_t>(latency), kLatencyRes) : 0.0;
  return DecodeStatus::Ok;
}

// ---- DROGUE_RAW ---------------------------------------------------------------------

void encode(const DrogueRaw& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  start(out, MessageType::DrogueRaw, ids);
  set_high_nibble(out, (static_cast<std::uint32_t>(msg.source) & 0x07U) | bit(msg.valid, 3));
  put_position(out, msg.x_m, msg.y_m, msg.z_m);
  finish(out, MessageType::DrogueRaw, counter);
}

DecodeStatus decode(const CanFrame& frame, DrogueRaw& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  const std::uint8_t nibble = high_nibble(frame);
  const auto source = static_cast<std::uint8_t>(nibble & 0x07U);
  if (source >= kRawSourceCount) {
    return DecodeStatus::BadValue;
  }
  out.source = static_cast<RawSource>(source);
  out.valid = (nibble & 0x08U) != 0U;
  get_position(frame, out.x_m, out.y_m, out.z_m);
  return DecodeStatus::Ok;
}

// ---- STATUS_A / B / C -------------------------------------------------------------

void encode(const StatusA& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  start(out, MessageType::StatusA, ids);
  set_high_nibble(out, bit(msg.tracking_enabled, 0));
  out.data[2] = static_cast<std::uint8_t>(msg.health & health::kDefinedMask);
  put_u16(out, 3, msg.timing_slips & 0xFFFFU);
  put_u16(out, 5, msg.dropped_frames & 0xFFFFU);
  put_u8(out, 7, quantize(msg.cycle_time_max_ms, kCycleRes, 0, 255));
  finish(out, MessageType::StatusA, counter);
}

DecodeStatus decode(const CanFrame& frame, StatusA& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  const std::uint8_t nibble = high_nibble(frame);
  if ((nibble & 0x0EU) != 0U || (frame.data[2] & ~health::kDefinedMask) != 0U) {
    return DecodeStatus::BadValue;
  }
  out.tracking_enabled = (nibble & 0x01U) != 0U;
  out.health = frame.data[2];
  out.timing_slips = get_u16(frame, 3);
  out.dropped_frames = get_u16(frame, 5);
  out.cycle_time_max_ms = raw_to(frame.data[7], kCycleRes);
  return DecodeStatus::Ok;
}

void encode(const StatusB& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  start(out, MessageType::StatusB, ids);
  put_u16(out, 2, msg.can_errors & 0xFFFFU);
  put_u16(out, 4, msg.commands_accepted & 0xFFFFU);
  put_u16(out, 6, msg.commands_rejected & 0xFFFFU);
  finish(out, MessageType::StatusB, counter);
}

DecodeStatus decode(const CanFrame& frame, StatusB& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  if (high_nibble(frame) != 0U) {
    return DecodeStatus::BadValue;
  }
  out.can_errors = get_u16(frame, 2);
  out.commands_accepted = get_u16(frame, 4);
  out.commands_rejected = get_u16(frame, 6);
  return DecodeStatus::Ok;
}

void encode(const StatusC& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  start(out, MessageType::StatusC, ids);
  out.data[2] = msg.version_major;
  out.data[3] = msg.version_minor;
  out.data[4] = msg.version_patch;
  out.data[5] = static_cast<std::uint8_t>(msg.uptime_s & 0xFFU);
  out.data[6] = static_cast<std::uint8_t>((msg.uptime_s >> 8U) & 0xFFU);
  out.data[7] = static_cast<std::uint8_t>((msg.uptime_s >> 16U) & 0xFFU);
  finish(out, MessageType::StatusC, counter);
}

DecodeStatus decode(const CanFrame& frame, StatusC& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  if (high_nibble(frame) != 0U) {
    return DecodeStatus::BadValue;
  }
  out.version_major = frame.data[2];
  out.version_minor = frame.data[3];
  out.version_patch = frame.data[4];
  out.uptime_s = static_cast<std::uint32_t>(frame.data[5]) |
                 (static_cast<std::uint32_t>(frame.data[6]) << 8U) |
                 (static_cast<std::uint32_t>(frame.data[7]) << 16U);
  return DecodeStatus::Ok;
}

// ---- COMMAND --------------------------------------------------------------------------

void encode(Command command, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept {
  start(out, MessageType::Command, ids);
  out.data[2] = static_cast<std::uint8_t>(command);
  finish(out, MessageType::Command, counter);
}

DecodeStatus decode(const CanFrame& frame, Command& out) noexcept {
  if (!shape_ok(frame)) {
    return DecodeStatus::WrongLength;
  }
  if (high_nibble(frame) != 0U) {
    return DecodeStatus::BadValue;
  }
  for (std::size_t i = 3; i < kFrameLength; ++i) {
    if (frame.data[i] != 0U) {
      return DecodeStatus::BadValue;
    }
  }
  const std::uint8_t code = frame.data[2];
  if (code < static_cast<std::uint8_t>(Command::Standby) ||
      code > static_cast<std::uint8_t>(Command::RecordStop)) {
    return DecodeStatus::BadValue;
  }
  out = static_cast<Command>(code);
  return DecodeStatus::Ok;
}

CommandStatus CommandReceiver::receive(const CanFrame& frame, Command& out) noexcept {
  CommandStatus status = CommandStatus::Accepted;
  const std::uint8_t id = data_id(MessageType::Command);
  std::uint8_t other = 0;
  Command command = Command::Standby;
  if (frame.extended || frame.id != ids_.id(MessageType::Command)) {
    status = CommandStatus::WrongId;
    ++counters_.wrong_id;
  } else if (frame.dlc != kFrameLength) {
    status = CommandStatus::WrongLength;
    ++counters_.wrong_length;
  } else if (e2e_crc(frame.data, id) != frame.data[0]) {
    if (find_other_data_id(frame, id, other)) {
      status = CommandStatus::WrongDataId;
      ++counters_.wrong_data_id;
    } else {
      status = CommandStatus::BadCrc;
      ++counters_.bad_crc;
    }
  } else {
    const std::uint8_t counter = e2e_counter(frame);
    const auto delta = static_cast<std::uint8_t>((counter - last_counter_) & 0x0F);
    if (synced_ && (delta == 0U || delta > kMaxCommandCounterDelta)) {
      status = CommandStatus::BadCounter;
      ++counters_.bad_counter;
    } else if (decode(frame, command) != DecodeStatus::Ok) {
      status = CommandStatus::BadValue;
      ++counters_.bad_value;
    } else if (command == Command::RecordStart && !has_recorder_) {
      status = CommandStatus::NoRecorder;  // like every rejection: the reference does not move
      ++counters_.no_recorder;
    } else {
      synced_ = true;
      last_counter_ = counter;
      ++counters_.accepted;
      out = command;
    }
  }
  return status;
}

void CommandReceiver::reset() noexcept {
  synced_ = false;
  last_counter_ = 0;
  counters_ = CommandCounters{};
}

std::uint8_t AliveCounters::next(MessageType type) noexcept {
  std::uint8_t& c = counters_[static_cast<std::uint8_t>(type)];
  const std::uint8_t now = c;
  c = static_cast<std::uint8_t>((c + 1U) & 0x0FU);
  return now;
}


// ---- DROGUE_INTEGRITY ----------------------------------------------------------

std::uint32_t to_raw_pl(double metres) noexcept {
  if (!(metres >= 0.0)) return metres < 0.0 ? 0U : kPlRawUnavailable;  // NaN: unavailable
  const double cm = std::ceil(metres * 100.0);  // up: the bus never understates a bound
  if (!(cm < static_cast<double>(kPlRawUnavailable))) return kPlRawUnavailable;
  return static_cast<std::uint32_t>(cm);
}

double quantize_pl_m(double metres) noexcept {
  const std::uint32_t raw = to_raw_pl(metres);
  return raw == kPlRawUnavailable ? HUGE_VAL : static_cast<double>(raw) / 100.0;
}

void encode(const DrogueIntegrity& msg, std::uint8_t counter, const IdMap& ids,
            CanFrame& out) noexcept {
  start(out, MessageType::DrogueIntegrity, ids);
  put_u12(out, 16, to_raw_pl(msg.pl_x_m));
  put_u12(out, 28, to_raw_pl(msg.pl_y_m));
  put_u12(out, 40, to_raw_pl(msg.pl_z_m));
  put_u12(out, 52, static_cast<std::uint32_t>(msg.reasons & kReasonsDefinedMask));
  finish(out, MessageType::DrogueIntegrity, counter);
}

DecodeStatus decode(const CanFrame& frame, DrogueIntegrity& out) noexcept {
  if (!shape_ok(frame)) return DecodeStatus::WrongLength;
  const std::uint32_t reasons = get_u12(frame, 52);
  if (high_nibble(frame) != 0U || (reasons & ~static_cast<std::uint32_t>(kReasonsDefinedMask)) != 0U) {
    return DecodeStatus::BadValue;
  }
  auto pl = [&](int at) {
    const std::uint32_t raw = get_u12(frame, at);
    return raw == kPlRawUnavailable ? HUGE_VAL : static_cast<double>(raw) / 100.0;
  };
  out.pl_x_m = pl(16);
  out.pl_y_m = pl(28);
  out.pl_z_m = pl(40);
  out.reasons = static_cast<std::uint16_t>(reasons);
  return DecodeStatus::Ok;
}

}  // namespace aarvis::icd

