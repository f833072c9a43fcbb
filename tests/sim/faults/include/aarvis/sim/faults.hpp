#pragma once
// Fault injection on the host-sim board (docs/faults.md).
//
// A fault script is a small text file, one fault per line:
//
//   # fault            start-frame  count  [stall-ms]
//   camera_timeout     120          10
//   slow_stage         300          1      40
//
// `start-frame` is the scenario frame number at which the fault begins (the
// board's frame clock: the newest frame the camera has at the cycle); `count`
// is how many cycles it lasts, except for can_tx_queue_full (sends refused)
// and the command_* faults (bad COMMAND frames injected). Blank lines and
// '#' comments are ignored. The faults (to_string(FaultKind) is the script
// name):
//
//   camera_timeout     the sensor stalls: no frame for `count` cycles
//                      (Timeout); its sequence counter stops, so no gap
//   drop_frames        `count` frames lost in transport: those cycles time
//                      out, and the next frame shows a sequence gap of `count`
//   repeat_frame       the previous frame is handed out again (same sequence,
//                      exposure and pixels) instead of the next `count` ones
//   wrong_size         `count` frames claim half the configured width/height
//                      with status Ok (the executive must refuse them)
//   black_frame        `count` frames of all 0
//   saturated_frame    `count` frames of all 255
//   flash_frame        `count` frames brightened: 2 * p + 80, clamped to 255
//   can_tx_queue_full  the next `count` sends from start-frame on: QueueFull
//   can_error_passive  the controller reports error-passive for `count` cycles
//                      (frames still go out)
//   can_bus_off        bus-off for `count` cycles: every send refused
//                      (BusOff); then the controller recovers (error-active)
//   slow_stage         detect-or-track of `count` cycles takes stall-ms longer
//   command_bad_crc    one valid COMMAND track, then `count` standby commands
//                      whose CRC is wrong
//   command_old_counter  one valid track, then `count` standby commands with
//                      an old counter (3 behind the accepted one)
//   command_bad_mode   one valid track, then `count` commands of code 9
//
// The decorators wrap the board's parts: FaultyCamera (any hal::Camera),
// FaultyCanBus (any hal::CanBus), SlowWork (the executive's CycleWork). All
// three share one FaultState (the script, the frame clock, the tally of what
// was injected). Host-only code; nothing allocates after construction.
#include <cstdint>
#include <vector>

#include "aarvis/executive/cycle_work.hpp"
#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/can_bus.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::sim {

enum class FaultKind : std::uint8_t {
  CameraTimeout,
  DropFrames,
  RepeatFrame,
  WrongSize,
  BlackFrame,
  SaturatedFrame,
  FlashFrame,
  CanTxQueueFull,
  CanErrorPassive,
  CanBusOff,
  SlowStage,
  CommandBadCrc,
  CommandOldCounter,
  CommandBadMode,
};
inline constexpr int kFaultKindCount = 14;
const char* to_string(FaultKind kind) noexcept;

struct Fault {
  FaultKind kind = FaultKind::CameraTimeout;
  std::uint32_t start_frame = 0;
  std::uint32_t count = 0;
  double stall_ms = 0.0;  // slow_stage only
  int line = 0;           // in the script
};

struct FaultScript {
  static constexpr int kMaxFaults = 64;
  Fault faults[kMaxFaults];
  int count = 0;
};

// Parses a script (text = its contents, name for the messages). Errors name
// the file, the line and the field: "faults.txt:3: unknown fault 'x' (...)".
bool parse_fault_script(const char* text, const char* name, FaultScript& out,
                        io::ErrorText& error) noexcept;
bool load_fault_script(const char* path, FaultScript& out, io::ErrorText& error) noexcept;

// What was injected, per kind, in the units of `count` (cycles, frames,
// sends or bad COMMAND frames), and the consequences the board itself knows.
struct FaultTally {
  std::uint32_t injected[kFaultKindCount] = {};
  std::uint32_t can_refused = 0;     // sends refused (queue full + bus-off)
  std::uint32_t good_commands = 0;   // valid track commands sent before bad ones
  std::uint32_t bus_off_events = 0;  // bus-off periods entered (each recovers)
  std::uint32_t stalls = 0;          // slow_stage cycles
};

class FaultState {
 public:
  explicit FaultState(const FaultScript& script) noexcept : script_(script) {}
  const FaultScript& script() const noexcept { return script_; }
  // The newest scenario frame number seen by the camera (-1 before the first).
  std::int64_t frame() const noexcept { return frame_; }
  void set_frame(std::int64_t k) noexcept { frame_ = k; }
  // The first fault of `kind` whose [start, start + count) holds frame k.
  const Fault* active(FaultKind kind, std::int64_t k) const noexcept;
  FaultTally& tally() noexcept { return tally_; }
  const FaultTally& tally() const noexcept { return tally_; }
  // Counts one injected cycle of `kind` (once per frame number).
  void note(FaultKind kind) noexcept;

 private:
  FaultScript script_;
  std::int64_t frame_ = -1;
  std::int64_t noted_frame_[kFaultKindCount] = {-2, -2, -2, -2, -2, -2, -2,
                                                -2, -2, -2, -2, -2, -2, -2};
  FaultTally tally_;
};

class FaultyCamera final : public hal::Camera {
 public:
  // max_pixels: the largest frame (bytes of luma) the image faults rewrite.
  FaultyCamera(hal::Camera& inner, hal::Clock& clock, FaultState& state, int max_pixels);

  hal::CameraStatus start() noexcept override;
  void stop() noexcept override;
  hal::CameraStatus acquire_latest(hal::Frame& out, std::int64_t timeout_ns) noexcept override;
  void release(const hal::Frame& frame) noexcept override;
  hal::CameraCounters counters() const noexcept override;

 private:
  hal::CameraStatus fail_cycle(const hal::Frame& f, std::int64_t timeout_ns) noexcept;
  void rewrite(hal::Frame& f, FaultKind kind) noexcept;

  hal::Camera& inner_;
  hal::Clock& clock_;
  FaultState& state_;
  std::vector<std::uint8_t> image_;  // rewritten pixels (black, saturated, flash)
  std::uint32_t stalled_ = 0;        // frames the sensor did not make (camera_timeout)
  bool have_kept_ = false;           // the last frame released, kept for repeat_frame
  hal::Frame kept_;
  std::uint32_t extra_timeouts_ = 0;
  std::uint32_t extra_dropped_ = 0;
};

class FaultyCanBus final : public hal::CanBus {
 public:
  // base_id: the ICD's, to address the injected COMMAND frames.
  FaultyCanBus(hal::CanBus& inner, hal::Clock& clock, FaultState& state,
               std::uint32_t base_id) noexcept;

  hal::CanTxResult send(const hal::CanFrame& frame) noexcept override;
  bool receive(hal::CanFrame& out) noexcept override;
  hal::CanStatus status() const noexcept override;

 private:
  void queue_commands(const Fault& f) noexcept;
  void push(const hal::CanFrame& f) noexcept;

  hal::CanBus& inner_;
  hal::Clock& clock_;
  FaultState& state_;
  std::uint32_t base_id_;
  std::uint32_t queue_full_used_[FaultScript::kMaxFaults] = {};
  bool command_fired_[FaultScript::kMaxFaults] = {};
  bool in_bus_off_ = false;
  bool last_full_ = false;
  std::uint8_t fc_counter_ = 0;  // the simulated flight controller's alive counter
  static constexpr int kQueue = 64;
  hal::CanFrame rx_[kQueue];
  int rx_head_ = 0;
  int rx_count_ = 0;
};

class SlowWork final : public executive::CycleWork {
 public:
  SlowWork(executive::CycleWork& inner, hal::Clock& clock, FaultState& state) noexcept
      : inner_(inner), clock_(clock), state_(state) {}
  void detect_or_track(const executive::CycleInput& in) noexcept override;
  void estimate_pose(executive::Measurement& out) noexcept override { inner_.estimate_pose(out); }
  void reset() noexcept override { inner_.reset(); }

 private:
  executive::CycleWork& inner_;
  hal::Clock& clock_;
  FaultState& state_;
};

}  // namespace aarvis::sim
