#pragma once
// Ground truth of a scenario (truth.csv), for the firmware's end-of-run
// RMSE. Columns are found by header name: the time ("t_s", "time_s", "t" or
// "time", seconds) and the drogue position in the probe frame (the first of
// x_probe/y_probe/z_probe, probe_x/..., x_probe_m/..., px/py/pz, x/y/z found).
// Host-only (reads the whole file at init).
#include <cstdint>
#include <memory>

#include "aarvis/io/error_text.hpp"

namespace aarvis::sim {

class TruthTable {
 public:
  TruthTable();
  ~TruthTable();
  TruthTable(const TruthTable&) = delete;
  TruthTable& operator=(const TruthTable&) = delete;
  TruthTable(TruthTable&&) = delete;
  TruthTable& operator=(TruthTable&&) = delete;

  bool load(const char* path, io::ErrorText& error);
  std::uint32_t rows() const noexcept;
  // Position of row k (frame k), metres, probe frame.
  bool row(std::uint32_t k, double xyz[3]) const noexcept;
  // Linear interpolation at scenario time t (s from the first row's time).
  bool at_time(double t_s, double xyz[3]) const noexcept;
  const char* columns() const noexcept;  // names of the columns used

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aarvis::sim
