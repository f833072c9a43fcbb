#pragma once
// What the flight application needs of a board (bsp/<board>/): the board
// opens its devices from the configuration, hands them over as a hal::Board,
// and owns everything the board alone knows (a scenario and its truth on
// host-sim, the Linux drivers' counters on arm64-mc). The application calls
// these in this order: check_options, prepare, [config + assets], open, hal,
// decorate, plan_run, describe, describe_tail, ready; then start_anchor, and
// after_cycle/finished every cycle; after_loop, fill_summary; print_summary,
// outputs_complete.
#include <cstdint>

#include "aarvis/app/options.hpp"
#include "aarvis/config/config.hpp"
#include "aarvis/executive/cycle_work.hpp"
#include "aarvis/executive/executive.hpp"
#include "aarvis/hal/board.hpp"
#include "aarvis/io/error_text.hpp"
#include "aarvis/recorder/recorder.hpp"

namespace aarvis::app {

struct Summary;

// What the application has loaded, for the board's init lines.
struct InitFacts {
  const config::Config& config;
  const char* config_path;
  int templates;
};

class BoardPort {
 public:
  virtual ~BoardPort() = default;
  BoardPort(const BoardPort&) = delete;
  BoardPort& operator=(const BoardPort&) = delete;
  BoardPort(BoardPort&&) = delete;
  BoardPort& operator=(BoardPort&&) = delete;

  // "host-sim", "arm64-mc": the name bsp/<name>/ and the config's board.name use.
  virtual const char* name() const noexcept = 0;
  // Options this board refuses or needs. Returns 0, or 1 for a usage error
  // (the process exits 2, as for a parse error) with the message in error.
  virtual int check_options(const Options& options, io::ErrorText& error) const noexcept = 0;
  // Before the configuration is read (host-sim: find or render the scenario).
  virtual bool prepare(const Options& options, io::ErrorText& error) noexcept = 0;
  // The directory ${scenario} stands for in the configuration, or null.
  virtual const char* scenario_dir() const noexcept { return nullptr; }
  // Devices, clock and real-time set-up, from the loaded configuration.
  virtual bool open(const Options& options, const config::Config& config,
                    io::ErrorText& error) noexcept = 0;
  // After open(), once: the devices the topology wires into the executive
  // (the application keeps the copy).
  virtual hal::Board hal() noexcept = 0;
  // The work the executive runs: the pipeline, or a board's decorator of it.
  virtual executive::CycleWork& decorate(executive::CycleWork& pipeline) noexcept {
    return pipeline;
  }
  // How long the loop runs: at most max_cycles cycles, and (if > 0) until
  // run_ns of board time has passed since the start.
  virtual void plan_run(const Options& options, const config::Config& config,
                        std::int64_t& max_cycles, std::int64_t& run_ns) const noexcept = 0;
  // Init lines: describe() before the vision line, describe_tail() after it.
  virtual void describe(const Options& options, const InitFacts& facts) const noexcept = 0;
  virtual void describe_tail(const Options& /*options*/,
                             const InitFacts& /*facts*/) const noexcept {}
  // The flight recorder is on (init, before ready()): the board may report
  // its dropped records (arm64-mc: the STATUS= line). It outlives the loop.
  virtual void recorder_ready(const recorder::Recorder& /*recorder*/) noexcept {}
  // Init succeeded: the board may tell its supervisor (arm64-mc: sd_notify
  // READY=1, so a Type=notify service is up only once camera and CAN are).
  virtual void ready() noexcept {}
  // The anchor of the executive's deadline grid (false: now).
  virtual bool start_anchor(const config::Config& /*config*/,
                            std::int64_t& /*anchor_ns*/) const noexcept {
    return false;
  }
  virtual void after_cycle(const executive::CycleRecord& /*record*/) noexcept {}
  // True when the board has nothing more to play (host-sim: scenario over).
  virtual bool finished(const executive::CycleRecord& /*record*/) const noexcept { return false; }
  virtual void after_loop() noexcept {}
  // The board's share of the summary (RMSE against a truth, if it has one).
  virtual void fill_summary(Summary& /*summary*/) const noexcept {}
  virtual void print_summary(const Options& options) const noexcept = 0;
  // After the loop: false, with the reason, if something the board wrote is
  // incomplete (host-sim: CAN log lines lost to a full disk). aarvis-fw then
  // exits 1 after its summary: a run whose record is lost is not a success.
  virtual bool outputs_complete(io::ErrorText& /*error*/) const noexcept { return true; }

 protected:
  BoardPort() = default;
};

}  // namespace aarvis::app
