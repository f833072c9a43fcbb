#pragma once
// Ground truth of a scenario (truth.csv, docs/simulator.md): the one reader
// of the file, for the firmware's end-of-run RMSE, aarvis-replay's summary
// and the evaluation suite's gates.
//
// Columns are found by header name: the time ("t_s", "time_s", "t" or
// "time", seconds) and the drogue position in the probe frame (the first of
// x_probe/y_probe/z_probe, x_probe_m/..., probe_x/..., probe_x_m/...,
// px/py/pz, x/y/z found); an optional "frame" column (frame index); and the
// extra columns a caller names at load. Every row has the header's number of
// fields; every cell read is a finite decimal number in double's range (no
// hex, inf, nan, over- or underflow); a frame is a decimal integer
// 0 .. 4294967295 that appears once; the time never goes backwards. The
// first problem gives an error naming the file, the line and the column.
// Empty lines and lines starting with '#' are skipped.
// Host-only (reads the whole file at init).
#include <cstdint>
#include <initializer_list>
#include <memory>

#include "aarvis/io/error_text.hpp"

namespace aarvis::sim {

enum class TruthLoad : std::uint8_t {
  Ok,
  NoRows,  // a valid header, no data rows
  Error,   // cannot open, no such columns, a bad row
};

class TruthTable {
 public:
  TruthTable();
  ~TruthTable();
  TruthTable(const TruthTable&) = delete;
  TruthTable& operator=(const TruthTable&) = delete;
  TruthTable(TruthTable&&) = delete;
  TruthTable& operator=(TruthTable&&) = delete;

  // Reads `path`; `extra` names further columns to read (each optional: see
  // has_column). NoRows and Error leave an error message.
  TruthLoad read(const char* path, io::ErrorText& error,
                 std::initializer_list<const char*> extra = {});
  // read() == Ok.
  bool load(const char* path, io::ErrorText& error, std::initializer_list<const char*> extra = {});

  std::uint32_t rows() const noexcept;
  // Position of row k, metres, probe frame.
  bool row(std::uint32_t k, double xyz[3]) const noexcept;
  // Linear interpolation at scenario time t (s from the first row's time).
  bool at_time(double t_s, double xyz[3]) const noexcept;
  const char* columns() const noexcept;  // names of the time and position columns used

  // The "frame" column: whether the header has one, and the row of frame f
  // (each frame has one row: read() refuses a repeat).
  bool has_frames() const noexcept;
  bool find_frame(std::uint32_t frame, std::uint32_t& k) const noexcept;
  // An extra column named at load: whether the header has it, and its value
  // on row k (NaN when absent or k is out of range).
  bool has_column(const char* name) const noexcept;
  double value(std::uint32_t k, const char* name) const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace aarvis::sim
