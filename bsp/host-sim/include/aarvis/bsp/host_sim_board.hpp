#pragma once
// The host-sim board: the simulator is just another board. Its parts are
// hal/sim's (a camera that plays an aarvis-sim scenario directory, a CAN bus
// that writes a candump -l log and reads COMMAND frames from a file or FIFO,
// a lock-step clock) or hal/linux's PosixClock and real-time set-up in real
// time; with --faults, the fault decorators of tests/sim/faults wrap the
// camera, the bus and the pipeline's work. The board also owns what only a
// simulator has: the scenario's truth, for the RMSE of the summary.
#include <cstdint>
#include <optional>

#include "aarvis/app/board_port.hpp"
#include "aarvis/app/firmware.hpp"
#include "aarvis/hal/linux/posix_clock.hpp"
#include "aarvis/hal/sim/candump_can.hpp"
#include "aarvis/hal/sim/counting_health.hpp"
#include "aarvis/hal/sim/lockstep_clock.hpp"
#include "aarvis/hal/sim/scenario_camera.hpp"
#include "aarvis/sim/faults.hpp"
#include "aarvis/sim/truth_table.hpp"

namespace aarvis::bsp {

class HostSimBoard final : public app::BoardPort {
 public:
  HostSimBoard() = default;

  const char* name() const noexcept override { return "host-sim"; }
  int check_options(const app::Options& options, io::ErrorText& error) const noexcept override;
  bool prepare(const app::Options& options, io::ErrorText& error) noexcept override;
  const char* scenario_dir() const noexcept override { return scenario_dir_; }
  bool open(const app::Options& options, const config::Config& config,
            io::ErrorText& error) noexcept override;
  hal::Board hal() noexcept override;
  executive::CycleWork& decorate(executive::CycleWork& pipeline) noexcept override;
  void plan_run(const app::Options& options, const config::Config& config, std::int64_t& max_cycles,
                std::int64_t& run_ns) const noexcept override;
  void describe(const app::Options& options, const app::InitFacts& facts) const noexcept override;
  void describe_tail(const app::Options& options,
                     const app::InitFacts& facts) const noexcept override;
  bool start_anchor(const config::Config& config, std::int64_t& anchor_ns) const noexcept override;
  void after_cycle(const executive::CycleRecord& record) noexcept override;
  bool finished(const executive::CycleRecord& record) const noexcept override;
  void after_loop() noexcept override;
  void fill_summary(app::Summary& summary) const noexcept override;
  void print_summary(const app::Options& options) const noexcept override;
  // False if the CAN log lost lines (or its sync/close failed), with the count.
  bool outputs_complete(io::ErrorText& error) const noexcept override;

  // The CAN log's line counts (null before open()): exact after the loop.
  // aarvis-replay reports them too.
  const hal::sim::CanLogCounters* can_log_counters() const noexcept;

  // What the fault script injected so far; null without --faults.
  const sim::FaultTally* fault_tally() const noexcept;

 private:
  bool resolve_scenario(const char* scenario, io::ErrorText& error) noexcept;
  bool check_scenario_rate(const config::Config& config, io::ErrorText& error) const noexcept;

  char scenario_dir_[config::kPathCapacity] = {};
  const char* rt_text_ = "normal scheduling";
  std::optional<hal::lnx::PosixClock> rt_clock_;
  std::optional<hal::sim::LockStepClock> ls_clock_;
  hal::Clock* clock_ = nullptr;
  std::optional<hal::sim::ScenarioCamera> sim_camera_;
  std::optional<hal::sim::CandumpCanBus> sim_can_;
  hal::sim::CanLogCounters can_log_{};  // after_loop(): the log's final counts
  std::optional<hal::sim::CountingHealth> health_;
  std::optional<sim::FaultState> fault_state_;  // --faults: the decorators below
  std::optional<sim::FaultyCamera> faulty_camera_;
  std::optional<sim::FaultyCanBus> faulty_can_;
  std::optional<sim::SlowWork> slow_work_;
  hal::Camera* camera_ = nullptr;
  hal::CanBus* bus_ = nullptr;
  sim::FaultScript script_;
  int fault_count_ = 0;
  const char* faults_path_ = nullptr;
  sim::TruthTable truth_;
  bool have_truth_ = false;
  double sq_f_[3] = {};
  double sq_r_[3] = {};
  std::uint32_t truth_samples_ = 0;
  std::uint32_t raw_samples_ = 0;
};

// The host-sim board and the firmware on it, as one object (the end-to-end
// tests, aarvis-replay). Init-time storage: make it with std::make_unique.
struct HostSimFirmware {
  HostSimBoard board;
  app::Firmware firmware{board};
};

}  // namespace aarvis::bsp
