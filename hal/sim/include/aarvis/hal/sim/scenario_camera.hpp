#pragma once
// The host-sim board's camera: plays a scenario directory written by
// aarvis-sim (frames/000000.pgm, 000001.pgm, ...).
//
// Timing: frame k is exposed at t0 + k / frame_rate (t0 = the clock at
// start()) and becomes available readout_ns later. acquire_latest hands out
// the newest available frame; frames it skips over are counted as
// stale_skipped, never queued. If nothing newer is available it waits (through
// the board clock, so lock-step time jumps) at most timeout_ns for the next.
//
// Buffers: a loader thread (the "DMA engine" of this board) reads frames
// ahead with aarvis::io::read_pgm into a ring of 32 buffers allocated at open();
// the caller's thread does no file I/O and no allocation.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aarvis/hal/camera.hpp"
#include "aarvis/hal/clock.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::hal::sim {

struct ScenarioCameraConfig {
  const char* scenario_dir = nullptr;
  double frame_rate_hz = 60.0;
  std::int64_t readout_ns = 4'000'000;
  int width = 640;  // expected frame size (WrongFormat otherwise)
  int height = 480;
  // true (lock-step): acquire waits for the loader thread, so every run is
  // identical; false (real time): a frame still being read when asked for is
  // a Timeout after timeout_ns.
  bool wait_for_loader = true;
};

// Faults a test can inject (tests/sim/faults decorates any camera with more).
struct CameraFaults {
  std::uint32_t timeout_from_frame = 0;  // frames [from, from + count) never arrive
  std::uint32_t timeout_count = 0;
};

// The scenario's frames, checked at init (the camera's open() and
// aarvis-replay use this one check): DIR/frames/000000.pgm, 000001.pgm, ...
// numbered from 000000 without a gap, each a regular file holding a valid
// width x height PGM (io::read_pgm_header: header and size, not the
// pixels). False with a message naming the first missing or unreadable
// frame; on success `paths` holds the frames in order.
bool check_scenario_frames(const std::string& scenario_dir, int width, int height,
                           std::vector<std::string>& paths, io::ErrorText& error);

class ScenarioCamera final : public hal::Camera {
 public:
  explicit ScenarioCamera(hal::Clock& clock) noexcept;
  ~ScenarioCamera() override;
  ScenarioCamera(const ScenarioCamera&) = delete;
  ScenarioCamera& operator=(const ScenarioCamera&) = delete;
  ScenarioCamera(ScenarioCamera&&) = delete;
  ScenarioCamera& operator=(ScenarioCamera&&) = delete;

  // Init: checks every frame (check_scenario_frames), reads the first one,
  // starts the loader.
  bool open(const ScenarioCameraConfig& config, io::ErrorText& error);

  hal::CameraStatus start() noexcept override;
  void stop() noexcept override;
  hal::CameraStatus acquire_latest(hal::Frame& out, std::int64_t timeout_ns) noexcept override;
  void release(const hal::Frame& frame) noexcept override;
  hal::CameraCounters counters() const noexcept override;

  void set_faults(const CameraFaults& f) noexcept;
  std::uint32_t frame_count() const noexcept;
  // True once the last frame of the scenario has been handed out or passed.
  bool finished() const noexcept;
  // Exposure time of frame k on the board clock (after start()).
  std::int64_t exposure_ns(std::uint32_t k) const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aarvis::hal::sim
