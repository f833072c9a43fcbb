#pragma once
// The aarvis CAN interface (ICD, docs/icd.md; DBC docs/aarvis.dbc): classic
// CAN, 11-bit IDs at base_id + offset, 8-byte frames, little-endian (Intel)
// signals, every frame E2E protected (e2e.hpp).
//
// Encoders take plain structs in physical units and write a CanFrame (id,
// extended = false, dlc = 8, data; timestamp_ns is left as it is). Decoders
// check the length and the signal ranges (not the E2E protection: that is
// E2eChecker's job) and return physical values.
//
// Quantisation: raw = round(value * scale) with scale = 1 / resolution (an
// integer: 1000 for mm), rounding half away from zero, saturated to the
// field's range; NaN encodes as 0. The decoded value is raw / scale in double
// (the double nearest the exact value), so decode(encode(v)) equals
// quantize(v) bit for bit (see the quantize_* helpers, which the pipeline
// may use to compare its own output with what the bus carries).
#include <cmath>
#include <cstdint>

#include "aarvis/icd/e2e.hpp"

namespace aarvis::icd {

// ---- message identifiers ---------------------------------------------------

enum class MessageType : std::uint8_t {
  DroguePos = 0,       // filtered position estimate, 60 Hz
  DrogueQuality = 1,   // sigma of DroguePos per axis, 60 Hz
  DrogueCriteria = 2,  // switching-criteria values and latency, 60 Hz
  DrogueRaw = 3,       // raw (unfiltered) measurement, 60 Hz
  StatusA = 4,         // health, overrun / dropped-frame counters, 1-10 Hz
  StatusB = 5,         // CAN error and command counters, 1-10 Hz
  StatusC = 6,         // software version, uptime, 1-10 Hz
  Command = 7,         // flight controller -> aarvis, on demand
  DrogueIntegrity = 8,  // protection levels and reason word of DroguePos, 60 Hz
  // ICD v2 (docs/icd.md, "Change log"):
  DrogueVel = 9,    // filtered velocity and its sigma, 60 Hz
  DrogueTime = 10,  // sample time, time-sync state, filter resets, mode, ICD version, 60 Hz
  NodeStatus = 11,  // health word, node id, mode, uptime (DroneCAN NodeStatus style), 1-10 Hz
  TimeSync = 12,    // flight controller -> aarvis: its clock (DroneCAN GlobalTimeSync style)
};
inline constexpr std::uint8_t kMessageCount = 13;
inline constexpr std::uint8_t kIcdVersion = 2;  // DROGUE_TIME IcdVersion

inline constexpr std::uint32_t kDefaultBaseId = 0x300;
inline constexpr std::uint32_t kMaxStandardId = 0x7FF;

// Data IDs (E2E, never transmitted), indexed by MessageType.
inline constexpr std::uint8_t kDataIds[kMessageCount] = {
    0xA1, 0xA2, 0xA3, 0xA4, 0xB1, 0xB2, 0xB3, 0xC1, 0xA5, 0xA6, 0xA7, 0xB4, 0xC2};

constexpr std::uint8_t data_id(MessageType type) noexcept {
  return kDataIds[static_cast<std::uint8_t>(type)];
}

const char* to_string(MessageType type) noexcept;  // "DROGUE_POS", ...

// CAN ID assignment: message m has ID base_id + m (13 consecutive IDs).
struct IdMap {
  std::uint32_t base_id = kDefaultBaseId;

  // base_id + 12 must be a valid 11-bit ID (base_id 0 .. 0x7F3).
  constexpr bool valid() const noexcept { return base_id + kMessageCount - 1U <= kMaxStandardId; }
  constexpr std::uint32_t id(MessageType type) const noexcept {
    return base_id + static_cast<std::uint32_t>(type);
  }
  // True and the type if `can_id` (standard) is one of the ICD IDs.
  bool lookup(std::uint32_t can_id, MessageType& type) const noexcept;
};

// ---- physical-value structs ------------------------------------------------

// Pipeline state, as carried by DROGUE_POS (3 bits).
enum class TrackState : std::uint8_t {
  Standby = 0,    // commanded to standby: no processing
  Detecting = 1,  // L = 1: searching (no valid position)
  Tracking = 2,   // tracking, position measured this cycle
  Coasting = 3,   // drogue briefly lost: filter prediction, valid, flagged
  Lost = 4,       // coast time exceeded, no valid position
};
inline constexpr std::uint8_t kTrackStateCount = 5;
const char* to_string(TrackState state) noexcept;  // "standby", ...

// Where a raw measurement came from (DROGUE_RAW, 3 bits).
enum class RawSource : std::uint8_t { None = 0, Detector = 1, Tracker = 2 };
inline constexpr std::uint8_t kRawSourceCount = 3;
const char* to_string(RawSource source) noexcept;

// DROGUE_POS: the filtered estimate, predicted to the send instant, in the
// probe frame (x forward along the probe, y right, z down), metres.
// int16 mm each: range -32.768 .. 32.767 m, resolution 1 mm.
struct DroguePos {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  TrackState state = TrackState::Standby;
  bool valid = false;  // PX4 rel_pos_valid: true while Tracking or Coasting
};

// DROGUE_QUALITY: 1-sigma of DroguePos per axis (PX4 cov_x = sigma_x^2),
// uint16 mm each: 0 .. 65.535 m, resolution 1 mm.
struct DrogueQuality {
  double sigma_x_m = 0.0;
  double sigma_y_m = 0.0;
  double sigma_z_m = 0.0;
};

// DROGUE_CRITERIA: the paper's switching criteria of this cycle, and the
// latency from the exposure of the frame to the send of DROGUE_POS.
struct DrogueCriteria {
  double mae_coarse = 0.0;      // MAE at the coarsest level, grey levels: 0..127.5, 0.5
  double roi_jump_xy_px = 0.0;  // max |dx|, |dy| of the ROI, px: 0..25.5, 0.1
  double roi_jump_w_px = 0.0;   // |d width| of the ROI, px: 0..25.5, 0.1
  double in_image_pct = 0.0;    // template pixels inside the image, %: 0..100, 0.5
  double latency_ms = 0.0;      // exposure -> send, ms: 0..655.34, 0.01 (saturates)
  // False when this cycle processed no camera frame (none, stale, repeated,
  // refused): latency is then undefined and sent as raw kLatencyRawNoFrame;
  // latency_ms decodes as 0 and must be ignored.
  bool latency_valid = true;
  bool fired_mae = false;       // MAE > thrA
  bool fired_jump = false;      // jump > thrB
  bool fired_in_image = false;  // in-image share < thrC
};

inline constexpr std::uint32_t kLatencyRawNoFrame = 0xFFFF;

// DROGUE_RAW: the raw measurement of this cycle (pose of the tracked ROI at
// the exposure instant, unfiltered), probe frame, same scaling as DroguePos.
struct DrogueRaw {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;
  RawSource source = RawSource::None;
  bool valid = false;
};

// DROGUE_INTEGRITY (docs/icd.md, docs/integrity.md): the protection level of
// this cycle's DROGUE_POS per axis and the integrity reason word. A PL is
// rounded up to the next 0.01 m (the bus never understates a bound); one of
// 40.95 m or more, or none (no estimate), is sent as raw 4095 and decodes as
// +infinity.
struct DrogueIntegrity {
  double pl_x_m = 0.0;
  double pl_y_m = 0.0;
  double pl_z_m = 0.0;
  std::uint16_t reasons = 0;  // integrity::Fault bits 0..9; 10, 11 reserved (0)
};
inline constexpr std::uint32_t kPlRawUnavailable = 4095;
inline constexpr std::uint16_t kReasonsDefinedMask = 0x03FF;
std::uint32_t to_raw_pl(double metres) noexcept;  // 12-bit, rounded up
double quantize_pl_m(double metres) noexcept;     // = decoded DrogueIntegrity

// Health fault bits of STATUS_A (1 = fault present in the last status interval).
namespace health {
inline constexpr std::uint8_t kCameraFault = 1U << 0U;    // camera timeout / lost / format
inline constexpr std::uint8_t kFrameStale = 1U << 1U;     // a frame older than the max age
// A cycle ended after the next deadline (periods were skipped).
inline constexpr std::uint8_t kCycleOverrun = 1U << 2U;
inline constexpr std::uint8_t kCanDegraded = 1U << 3U;    // error-passive, bus-off or TX drops
inline constexpr std::uint8_t kCommandReject = 1U << 4U;  // a COMMAND frame was rejected
inline constexpr std::uint8_t kPipelineFault = 1U << 5U;  // pipeline error (pose failed, ...)
// A late wake-up or a stage budget overrun (the cycle may still have ended in time).
inline constexpr std::uint8_t kTimingSlip = 1U << 6U;
inline constexpr std::uint8_t kDefinedMask = 0x7F;  // bit 7 reserved (0)
}  // namespace health

// STATUS_A. Counters are totals since start, sent modulo 2^16 (receivers
// take differences); they decode as the low 16 bits.
struct StatusA {
  bool tracking_enabled = false;     // mode: 0 standby, 1 track (last accepted command)
  std::uint8_t health = 0;           // health:: bits
  // Timing slips: late wake-ups + stage budget overruns + skipped periods.
  // It advances in an interval exactly when kCycleOverrun or kTimingSlip is set.
  std::uint32_t timing_slips = 0;
  std::uint32_t dropped_frames = 0;  // camera frames not processed (stale, errors)
  double cycle_time_max_ms = 0.0;    // max cycle time in the interval: 0..25.5 ms, 0.1
};

// STATUS_B: counters since start, modulo 2^16.
struct StatusB {
  std::uint32_t can_errors = 0;  // TX drops + bus error frames
  std::uint32_t commands_accepted = 0;
  std::uint32_t commands_rejected = 0;  // all CommandStatus other than Accepted
};

// STATUS_C: software version and uptime (seconds, modulo 2^24 = 194 days).
struct StatusC {
  std::uint8_t version_major = 0;
  std::uint8_t version_minor = 0;
  std::uint8_t version_patch = 0;
  std::uint32_t uptime_s = 0;
};

// ---- ICD v2 ------------------------------------------------------------------

// DROGUE_VEL: the Kalman velocity of DROGUE_POS's estimate, probe frame, and
// its 1-sigma per axis. Velocity s11 at 0.01 m/s (-10.24 .. 10.23 m/s,
// saturated); sigma u6 at 0.02 m/s, rounded up, 63 = 1.26 m/s or more, or none.
struct DrogueVel {
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double vz_mps = 0.0;
  double sigma_vx_mps = HUGE_VAL;  // decodes as +infinity for raw 63
  double sigma_vy_mps = HUGE_VAL;
  double sigma_vz_mps = HUGE_VAL;
  bool valid = false;  // an estimate exists (tracking or coasting)
};
inline constexpr std::uint32_t kSigmaVelRawNone = 63;
double quantize_velocity_mps(double mps) noexcept;   // = decoded DrogueVel.vx_mps
double quantize_sigma_vel_mps(double mps) noexcept;  // = decoded sigma (rounded up)

// How DROGUE_TIME's sample time relates to the FC's clock.
enum class TimeSyncState : std::uint8_t {
  None = 0,      // never synchronised: sample time on aarvis's clock (us since start)
  Synced = 1,    // on the FC's clock, from a TIME_SYNC within the sync timeout
  Holdover = 2,  // on the FC's clock, last offset older than the sync timeout
};
inline constexpr std::uint8_t kTimeSyncStateCount = 3;
const char* to_string(TimeSyncState s) noexcept;

// The estimate's mode (DROGUE_TIME Mode).
enum class EstimateMode : std::uint8_t {
  Standby = 0,   // commanded standby: no processing
  Search = 1,    // no filter running (detecting, lost)
  Estimate = 2,  // the filter runs: DROGUE_POS is its estimate
};
inline constexpr std::uint8_t kEstimateModeCount = 3;
const char* to_string(EstimateMode m) noexcept;

// DROGUE_TIME: when this cycle's DROGUE_POS is true (its prediction instant)
// in microseconds, mod 2^32 (71.6 min; receivers unwrap against their own
// clock), which clock, how often the filter (re)started, and the ICD version.
struct DrogueTime {
  std::uint32_t sample_time_us = 0;
  TimeSyncState sync = TimeSyncState::None;
  std::uint8_t filter_resets = 0;  // filter starts since power-up, mod 256
  EstimateMode mode = EstimateMode::Search;
  std::uint8_t icd_version = kIcdVersion;  // 4 bits
};

// NODE_STATUS health, DroneCAN NodeStatus style.
enum class NodeHealth : std::uint8_t { Ok = 0, Warning = 1, Error = 2, Critical = 3 };
const char* to_string(NodeHealth h) noexcept;
// DroneCAN NodeStatus mode subset.
enum class NodeMode : std::uint8_t { Operational = 0, Initialization = 1, Maintenance = 2 };
inline constexpr std::uint8_t kNodeModeCount = 3;
const char* to_string(NodeMode m) noexcept;

struct NodeStatus {
  NodeHealth health = NodeHealth::Ok;
  NodeMode mode = NodeMode::Initialization;
  std::uint8_t node_id = 0;  // 7 bits, 1..127 (0: not configured)
  std::uint32_t uptime_s = 0;
};

// TIME_SYNC (FC -> aarvis), two-step like DroneCAN's GlobalTimeSync: each
// frame carries the FC's clock at the transmission of its previous TIME_SYNC
// (48 bits, us; 0 in the first frame).
struct TimeSync {
  std::uint64_t previous_tx_time_us = 0;
};

// COMMAND codes (byte 2). 0 and 6..255 are invalid. 4 and 5 (record start /
// stop) drive the flight recorder (docs/icd.md, firmware/recorder).
enum class Command : std::uint8_t {
  Standby = 1,
  Track = 2,
  Reset = 3,
  RecordStart = 4,
  RecordStop = 5
};
const char* to_string(Command command) noexcept;

// ---- encode / decode ---------------------------------------------------------

enum class DecodeStatus : std::uint8_t {
  Ok,
  WrongLength,  // dlc != 8 or extended frame
  BadValue,     // enum out of range, reserved bits set, value above its range
};
const char* to_string(DecodeStatus status) noexcept;

void encode(const DroguePos& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const DrogueQuality& msg, std::uint8_t counter, const IdMap& ids,
            CanFrame& out) noexcept;
void encode(const DrogueCriteria& msg, std::uint8_t counter, const IdMap& ids,
            CanFrame& out) noexcept;
void encode(const DrogueRaw& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const StatusA& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const StatusB& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const StatusC& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(Command command, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const DrogueIntegrity& msg, std::uint8_t counter, const IdMap& ids,
            CanFrame& out) noexcept;

DecodeStatus decode(const CanFrame& frame, DroguePos& out) noexcept;
DecodeStatus decode(const CanFrame& frame, DrogueQuality& out) noexcept;
DecodeStatus decode(const CanFrame& frame, DrogueCriteria& out) noexcept;
DecodeStatus decode(const CanFrame& frame, DrogueRaw& out) noexcept;
DecodeStatus decode(const CanFrame& frame, StatusA& out) noexcept;
DecodeStatus decode(const CanFrame& frame, StatusB& out) noexcept;
DecodeStatus decode(const CanFrame& frame, StatusC& out) noexcept;
DecodeStatus decode(const CanFrame& frame, Command& out) noexcept;
DecodeStatus decode(const CanFrame& frame, DrogueIntegrity& out) noexcept;
void encode(const DrogueVel& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const DrogueTime& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const NodeStatus& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
void encode(const TimeSync& msg, std::uint8_t counter, const IdMap& ids, CanFrame& out) noexcept;
DecodeStatus decode(const CanFrame& frame, DrogueVel& out) noexcept;
DecodeStatus decode(const CanFrame& frame, DrogueTime& out) noexcept;
DecodeStatus decode(const CanFrame& frame, NodeStatus& out) noexcept;
DecodeStatus decode(const CanFrame& frame, TimeSync& out) noexcept;

// ---- quantisation (exactly what encode + decode do) --------------------------

std::int16_t to_raw_mm(double metres) noexcept;            // position fields
std::uint16_t to_raw_mm_unsigned(double metres) noexcept;  // sigma fields
double quantize_position_m(double metres) noexcept;        // = decoded DroguePos.x_m etc.
double quantize_sigma_m(double metres) noexcept;           // = decoded DrogueQuality

// ---- COMMAND receiver (aarvis side) ------------------------------------------

enum class CommandStatus : std::uint8_t {
  Accepted,
  WrongId,      // not the COMMAND ID, or an extended frame
  WrongLength,  // dlc != 8
  BadCrc,       // CRC mismatch
  WrongDataId,  // CRC matches another ICD message's data ID
  BadCounter,   // repeated or old counter (see CommandReceiver)
  BadValue,     // unknown command code or reserved bits set
  // A valid record-start to a sensor without a flight recorder
  // ([recorder] enabled = false): it cannot be carried out.
  NoRecorder,
};
const char* to_string(CommandStatus status) noexcept;

struct CommandCounters {
  std::uint32_t accepted = 0;
  std::uint32_t wrong_id = 0;
  std::uint32_t wrong_length = 0;
  std::uint32_t bad_crc = 0;
  std::uint32_t wrong_data_id = 0;
  std::uint32_t bad_counter = 0;
  std::uint32_t bad_value = 0;
  std::uint32_t no_recorder = 0;
  std::uint32_t rejected() const noexcept {
    return wrong_id + wrong_length + bad_crc + wrong_data_id + bad_counter + bad_value +
           no_recorder;
  }
};

// Validates COMMAND frames. Checks in order: ID, length, CRC (and data ID),
// counter, value. The first frame with a good CRC sets the counter reference;
// afterwards a frame is accepted only if its counter advanced by 1..
// kMaxCommandCounterDelta (mod 16): 0 is a repeat, larger steps are taken
// as old (reordered or replayed) frames. Only accepted frames move the
// reference. A rejected frame is counted and `out` is not written: never acted on.
// A receiver built with has_recorder = false (the firmware with [recorder]
// enabled = false) rejects a valid record-start as NoRecorder, after every
// other check: the FC sees it as a rejected command (STATUS_B, STATUS_A). A
// record-stop is accepted either way (nothing records: no effect).
inline constexpr std::uint8_t kMaxCommandCounterDelta = 7;

class CommandReceiver {
 public:
  CommandReceiver() = default;
  explicit CommandReceiver(const IdMap& ids, bool has_recorder = true) noexcept
      : ids_(ids), has_recorder_(has_recorder) {}

  CommandStatus receive(const CanFrame& frame, Command& out) noexcept;
  const CommandCounters& counters() const noexcept { return counters_; }
  void reset() noexcept;

 private:
  IdMap ids_{};
  bool has_recorder_ = true;
  bool synced_ = false;
  std::uint8_t last_counter_ = 0;
  CommandCounters counters_{};
};

// Transmit-side counters: one 4-bit alive counter per message type.
class AliveCounters {
 public:
  // Returns the counter to use for `type` now, and advances it.
  std::uint8_t next(MessageType type) noexcept;

 private:
  std::uint8_t counters_[kMessageCount] = {};
};

}  // namespace aarvis::icd
