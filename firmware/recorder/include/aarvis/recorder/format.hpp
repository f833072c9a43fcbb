#pragma once
// The flight recorder's file format (README.md): a recording folder holds
// segments `run-RRRRRR-seg-SSSSSS.arec`; a segment is a sequence of framed
// records, the first a SegmentHeader, then one CycleEntry (+ its pixels) per
// recorded cycle. Every record is
//
//   RecordFrame {magic 'AREC', type, payload length, CRC-32 of the payload}
//   payload (length bytes)
//
// so a reader tells a complete record from one cut by a power loss (fewer
// bytes than the frame says) and from a corrupt one (CRC mismatch), and
// never reads either as data. Integers are the writer's byte order
// (little-endian on both boards); the structs are written as they lie in
// memory, zeroed first, so padding is zero and the CRC deterministic.
#include <cstddef>
#include <cstdint>

#include "aarvis/hal/can_bus.hpp"

namespace aarvis::recorder {

inline constexpr std::uint32_t kRecordMagic = 0x43455241U;  // "AREC" on disk
inline constexpr std::uint32_t kFormatVersion = 1;
enum RecordType : std::uint32_t { kTypeHeader = 1, kTypeCycle = 2 };

struct RecordFrame {
  std::uint32_t magic = kRecordMagic;
  std::uint32_t type = 0;
  std::uint32_t length = 0;  // payload bytes after this frame
  std::uint32_t crc = 0;     // CRC-32 (IEEE 802.3) of the payload
};
static_assert(sizeof(RecordFrame) == 16, "the on-disk frame is 16 bytes");

// Largest payload a reader accepts: a cycle entry and a full 1280 x 1024 frame.
inline constexpr std::uint32_t kMaxPayload = 2U * 1024U * 1024U;

enum class Mode : std::uint8_t { Full = 0, Roi = 1 };
const char* to_string(Mode m) noexcept;

inline constexpr int kTextCapacity = 256;
inline constexpr int kIdCapacity = 64;

struct SegmentHeader {
  std::uint32_t format_version = kFormatVersion;
  std::uint32_t run = 0;      // run number in the folder (one per firmware start)
  std::uint32_t segment = 0;  // 1, 2, ... within the run
  std::uint8_t mode = 0;      // Mode
  std::uint8_t reserved[3] = {};
  std::int32_t decimation = 1;  // Roi: the full frame kept every Nth pixel and row
  std::int32_t width = 0;       // the camera's frame size
  std::int32_t height = 0;
  std::uint64_t config_hash = 0;  // FNV-1a 64 of the configuration file's bytes
  char build_id[kIdCapacity] = {};  // version and git commit of the firmware that wrote it
  char board[32] = {};
  char config_path[kTextCapacity] = {};
  char scenario_dir[kTextCapacity] = {};  // host-sim: the {scenario} directory; else empty
};

// Per-cycle caps of what the taps keep; more sets kFlagCapped and the rest is
// not kept (the replay then says the cycle cannot be reproduced).
inline constexpr int kMaxClockReads = 24;
inline constexpr int kMaxCanTx = 12;
inline constexpr int kMaxCanRx = 16;
inline constexpr int kMaxCanStatus = 8;

enum EntryFlag : std::uint32_t {
  kFlagCapped = 1U << 0,      // a tap hit its per-cycle cap: inputs incomplete
  kFlagPixels = 1U << 1,      // the acquired frame's pixels follow (full or roi layout)
  kFlagAcquired = 1U << 2,    // acquire_latest was called this cycle
  kFlagLumaNull = 1U << 3,    // the driver's frame had no luma plane
  // The first record after a record-start COMMAND (or of a run that waited
  // for one: record_at_start = false): the cycles before it were not
  // recorded, so the replay has no known state to play it from.
  kFlagRecordStart = 1U << 4,
};

struct CanEntry {
  std::uint32_t id = 0;
  std::uint8_t extended = 0;
  std::uint8_t dlc = 0;
  std::uint8_t result = 0;  // hal::CanTxResult of a send
  std::uint8_t reserved = 0;
  std::uint8_t data[8] = {};
  std::int64_t timestamp_ns = 0;
};

struct CanStatusEntry {
  std::uint8_t state = 0;  // hal::CanControllerState
  std::uint8_t tx_queue_full = 0;
  std::uint8_t link_up = 1;
  std::uint8_t reserved = 0;
  std::uint32_t tx_frames = 0;
  std::uint32_t tx_dropped = 0;
  std::uint32_t rx_frames = 0;
  std::uint32_t error_frames = 0;
  std::uint32_t link_down_errors = 0;
};

// One cycle: what the executive did (the CycleRecord's facts), and every
// input it read (clock readings, the camera's answer and pixels, CAN frames
// received and CAN status), and every CAN frame it sent: the replay plays the
// inputs back and compares the sends.
struct CycleEntry {
  std::uint32_t flags = 0;
  std::uint32_t skipped = 0;
  std::uint64_t index = 0;  // period boundary k
  // The firmware's cycle number, 1, 2, ... from its first cycle, recording or
  // not: a gap is cycles dropped (ring full) or not recorded (stopped).
  std::uint64_t recorded = 0;
  std::int64_t start_ns = 0;   // the executive's grid anchor
  std::int64_t deadline_ns = 0;
  std::int64_t wake_ns = 0;
  std::int64_t end_ns = 0;
  std::int64_t stage_ns[4] = {};
  // State, criteria, measurement and filtered output.
  std::uint8_t frame_condition = 0;  // executive::FrameCondition
  std::uint8_t camera_status = 0;    // hal::CameraStatus of the cycle
  std::uint8_t overran = 0;
  std::uint8_t output_state = 0;     // executive::OutputState
  std::uint8_t measurement_valid = 0;
  std::uint8_t vision_state = 0;     // executive::VisionState
  std::uint8_t filtered_valid = 0;
  std::uint8_t raw_valid = 0;
  std::uint32_t frame_sequence = 0;
  std::uint16_t integrity = 0;
  std::uint16_t reserved16 = 0;
  double criteria[4] = {};  // MAE, jump x/y, jump width, inside percent
  double measured_m[3] = {};
  double measured_sigma_m[3] = {};
  double filtered_m[3] = {};
  double filtered_sigma_m[3] = {};
  std::int64_t latency_ns = 0;
  // Inputs, in the order read.
  std::int32_t clock_reads = 0;
  std::int32_t can_tx = 0;
  std::int32_t can_rx = 0;
  std::int32_t can_status = 0;
  std::int64_t clock_ns[kMaxClockReads] = {};
  CanEntry tx[kMaxCanTx] = {};
  CanEntry rx[kMaxCanRx] = {};
  CanStatusEntry status[kMaxCanStatus] = {};
  // The camera's answer to acquire_latest (kFlagAcquired).
  std::uint8_t acquire_status = 0;  // hal::CameraStatus
  std::uint8_t pixel_format = 0;    // hal::PixelFormat as the driver said
  std::uint8_t reserved8[2] = {};
  std::int32_t frame_width = 0;
  std::int32_t frame_height = 0;
  std::int32_t pixel_step = 1;
  std::int64_t stride_bytes = 0;
  std::int64_t exposure_ns = 0;
  std::uint32_t sequence = 0;
  // Pixels (kFlagPixels): Full: width x height Y8; Roi: the crop
  // (roi_w x roi_h Y8 at roi_x, roi_y), then the full frame decimated
  // (dec_w x dec_h Y8).
  std::int32_t roi_x = 0;
  std::int32_t roi_y = 0;
  std::int32_t roi_w = 0;
  std::int32_t roi_h = 0;
  std::int32_t dec_w = 0;
  std::int32_t dec_h = 0;
  std::uint32_t pixel_bytes = 0;
  std::uint32_t reserved32 = 0;
};

// CRC-32 (IEEE 802.3, reflected, init and xor-out 0xFFFFFFFF), table-driven.
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0) noexcept;
// FNV-1a 64 of n bytes: the configuration's fingerprint in the header.
std::uint64_t fnv1a64(const void* data, std::size_t n) noexcept;

// The canonical segment file name.
void segment_name(std::uint32_t run, std::uint32_t segment, char* out, int cap) noexcept;
// Parses a segment file name; false if it is not one.
bool parse_segment_name(const char* name, std::uint32_t& run, std::uint32_t& segment) noexcept;

}  // namespace aarvis::recorder
