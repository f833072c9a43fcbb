#pragma once
// aarvis-fw: options, init (config, calibration, mask, templates, board),
// the 60 Hz loop and the end-of-run summary. Init may allocate; run_loop()
// allocates nothing (tested with the allocation guard).
#include <cstdint>
#include <memory>

#include "aarvis/config/config.hpp"
#include "aarvis/executive/executive.hpp"
#include "aarvis/io/error_text.hpp"
#include "aarvis/pipeline/drogue_pipeline.hpp"

namespace aarvis::sim {
struct FaultTally;
}  // namespace aarvis::sim

namespace aarvis::app {

struct Options {
  const char* board = "host-sim";
  const char* scenario = nullptr;  // directory, or a scenario name for aarvis-sim
  const char* config = nullptr;    // default: bsp/<board>/config.toml of the source tree
  const char* can_log = "aarvis-fw.candump.log";
  const char* can_in = nullptr;  // COMMAND frames (candump -l format), file or FIFO
  const char* faults = nullptr;  // host-sim: fault script (docs/faults.md)
  bool lockstep = false;
  bool lockstep_counts_compute = true;  // false: pure virtual time (bit-reproducible tests)
  bool quiet = false;             // no live line
  bool realtime_priority = true;  // real-time clock: SCHED_FIFO + mlockall if permitted
  double duration_s = 0.0;        // 0: until the scenario ends
};

// Parses argv. Returns 0 to go on, 1 for a usage error (message in error),
// 2 if it printed --help/--version and the program should exit 0.
int parse_options(int argc, char** argv, Options& out, io::ErrorText& error) noexcept;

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
  Firmware();
  ~Firmware();
  Firmware(const Firmware&) = delete;
  Firmware& operator=(const Firmware&) = delete;
  Firmware(Firmware&&) = delete;
  Firmware& operator=(Firmware&&) = delete;

  // Everything before the loop; false with a message naming what is wrong.
  bool init(const Options& options, io::ErrorText& error) noexcept;
  // The loop, until the scenario ends, the duration is reached or stop().
  void run_loop() noexcept;
  void print_summary() const noexcept;
  const Summary& summary() const noexcept;
  const executive::Executive& executive() const noexcept;
  static void request_stop() noexcept;
  // Called after every cycle (tests: compare the CAN log with the pipeline's output).
  using Observer = void (*)(const executive::CycleRecord& record, void* context);
  void set_observer(Observer fn, void* context) noexcept;
  // The vision pipeline's report of the last cycle (aarvis-replay: MAE per
  // level, criterion fired, ROI); valid after init().
  const pipeline::PipelineReport& pipeline_report() const noexcept;
  // What the host-sim fault script injected so far; null without --faults.
  const sim::FaultTally* fault_tally() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// main(): parse, init, loop, summary. Returns the process exit code.
int run(int argc, char** argv) noexcept;

}  // namespace aarvis::app
