#pragma once
// The catalogue's verdict on one replay: reads aarvis-replay's frames.csv by
// column name and counts, over the corrupted frames and over the whole run,
// the hazardously misleading frames (output valid and |raw - truth| above the
// alert limit) and, when the CSV has protection levels (pl_x_m, pl_y_m,
// pl_z_m), the misleading ones (valid and the error above the PL on an axis;
// a valid frame without a PL counts as misleading: it gives no bound).
// Columns: frame; raw_valid (or valid); probe_x_m..probe_z_m (the raw
// position, probe frame); true_x_m..true_z_m (replay --truth).
// check_output_csv judges DROGUE_POS the same way (filt_* columns).
// A malformed file is a std::runtime_error naming file:line and column.
#include <cstdint>
#include <string>
#include <vector>

namespace aarvis::corrupt {

// Frames first..last (inclusive): one window of corrupted frames.
struct Window {
  std::uint32_t first = 0;
  std::uint32_t last = 0;
};
bool in_windows(const std::vector<Window>& windows, std::uint32_t frame);

struct Counts {
  std::uint32_t frames = 0;      // rows
  std::uint32_t valid = 0;       // rows with a valid output
  std::uint32_t hmi = 0;         // valid, error > alert limit
  std::uint32_t misleading = 0;  // valid, error > PL on an axis (PL columns only)
  double max_error_m = 0;        // largest |raw - truth| over the valid rows
  std::uint32_t max_error_frame = 0;
};

struct CheckResult {
  Counts corrupted;  // rows of the corrupted frames (in a window)
  Counts run;        // every row
  bool have_pl = false;
  std::vector<std::uint32_t> hmi_frames;         // the run's HMI frames, in order
  std::vector<std::uint32_t> misleading_frames;  // the run's misleading frames, in order
};

CheckResult check_frames_csv(const std::string& path, const std::vector<Window>& windows,
                             double alert_limit_m);

// The same for the published output (DROGUE_POS, what the FC steers on):
// filt_valid, filt_x_m..filt_z_m against the truth at its instant
// (true_send_x_m..z), filt_pl_x_m..z as its PL.
CheckResult check_output_csv(const std::string& path, const std::vector<Window>& windows,
                             double alert_limit_m);

}  // namespace aarvis::corrupt
