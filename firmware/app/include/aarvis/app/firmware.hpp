#pragma once
// aarvis-fw on one board: init (config, calibration, mask, templates, the
// board's devices, the topology), the 60 Hz loop and the end-of-run summary.
// Init may allocate; run_loop() allocates nothing (tested with the
// allocation guard). Each Firmware owns its components (pipeline, CAN link,
// executive): two instances share none. The stop request (request_stop(),
// SIGINT/SIGTERM) is a process-wide flag.
#include <cstdint>
#include <memory>

#include "aarvis/app/board_port.hpp"
#include "aarvis/app/options.hpp"
#include "aarvis/executive/executive.hpp"
#include "aarvis/icd/messages.hpp"
#include "aarvis/io/error_text.hpp"
#include "aarvis/pipeline/drogue_pipeline.hpp"
#include "aarvis/recorder/recorder.hpp"

namespace aarvis::app {

struct Summary {
  std::uint32_t cycles = 0;
  std::uint32_t frames = 0;
  std::uint32_t measurements = 0;
  std::uint32_t detections = 0;
  std::uint32_t track_losses = 0;
  std::uint32_t lost_cycles = 0;
  std::uint32_t coasting_cycles = 0;
  std::uint32_t truth_samples = 0;
  double rmse_filtered_m[3] = {};
  double rmse_raw_m[3] = {};
  std::uint32_t raw_samples = 0;
};

class Firmware {
 public:
  // The board must outlive the firmware.
  explicit Firmware(BoardPort& board);
  ~Firmware();
  Firmware(const Firmware&) = delete;
  Firmware& operator=(const Firmware&) = delete;
  Firmware(Firmware&&) = delete;
  Firmware& operator=(Firmware&&) = delete;

  // Everything before the loop; false with a message naming what is wrong.
  bool init(const Options& options, io::ErrorText& error) noexcept;
  // The loop, until the board has nothing more to play, the duration is
  // reached or request_stop().
  void run_loop() noexcept;
  void print_summary() const noexcept;
  const Summary& summary() const noexcept;
  const executive::Executive& executive() const noexcept;
  static void request_stop() noexcept;
  // Whether a stop was requested (a signal or request_stop()): aarvis-replay
  // tells an interrupted run from a complete one.
  static bool stop_requested() noexcept;
  // Called after every cycle (tests: compare the CAN log with the pipeline's output).
  using Observer = void (*)(const executive::CycleRecord& record, void* context);
  void set_observer(Observer fn, void* context) noexcept;
  // The vision pipeline's report of the last cycle (aarvis-replay: MAE per
  // level, criterion fired, ROI); valid after init().
  const pipeline::PipelineReport& pipeline_report() const noexcept;
  // The FNV-1a 64 hash of the configuration file (valid after init()): the
  // recording's header holds it, aarvis-replay compares it.
  std::uint64_t config_hash() const noexcept;
  // The flight recorder ([recorder]; active() only when enabled).
  const recorder::Recorder& recorder() const noexcept;
  // The COMMAND frames the link validated (accepted, and each rejection
  // reason: no_recorder is a record-start with [recorder] enabled = false).
  const icd::CommandCounters& command_counters() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "aarvis-fw VERSION COMMIT": the build a recording names.
const char* build_id() noexcept;

// A board's main(): parse, init, loop, summary. Returns the process exit code.
int run(int argc, char** argv, BoardPort& board) noexcept;

}  // namespace aarvis::app
