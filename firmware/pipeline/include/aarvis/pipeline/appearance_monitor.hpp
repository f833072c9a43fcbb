#pragma once
// Appearance monitor: does the tracked region still look like the template?
//
// Why: the tracker's criteria do not see a region that merely stopped being
// the drogue. Random bytes over the drogue's box left the MAE at ~31 grey
// levels (thrA = 50) and the position was published 72 cm off; a frame
// spliced from another time, rows shifted or a scaled frame did the same.
// The MAE is absolute and rewards a flat region; a zero-mean normalised
// correlation (ZNCC) against the template's own pattern is near 0 for noise
// and for anything that is not the drogue, near 1 for the drogue under any
// gain and offset.
//
// How: when the template is taken (init, refresh) the ROI square is cut into
// kCells x kCells cells and each cell's mean grey level is kept (kSub x kSub
// bilinear samples per cell: the figure does not alias with the drogue's
// size). Each tracked frame samples the same cells of the tracked ROI and
// returns the ZNCC over the cells visible in both (inside the image, off the
// probe). Fewer than kMinCells such cells: no score (not monitored).
// Bounded: kCells^2 x kSub^2 samples per call, no heap.
#include "aarvis/imaging/image.hpp"
#include "aarvis/tracker/tracker.hpp"

namespace aarvis::pipeline {

class AppearanceMonitor {
 public:
  static constexpr int kCells = 20;
  static constexpr int kSub = 3;
  static constexpr int kMinCells = 80;

  // probe_mask frame-sized (nonzero = probe) or empty.
  void capture(imaging::ConstImageU8 frame, const tracker::RoiF& roi,
               imaging::ConstImageU8 probe_mask) noexcept;
  // ZNCC in [-1, 1] in *zncc and true, or false when there is no reference
  // or too few cells to compare.
  bool score(imaging::ConstImageU8 frame, const tracker::RoiF& roi,
             imaging::ConstImageU8 probe_mask, float* zncc) const noexcept;
  void clear() noexcept { have_ = false; }
  bool has_reference() const noexcept { return have_; }

 private:
  // Mean of cell (i, j) of roi, false if any sample is outside the image or on the probe.
  static bool cell_mean(imaging::ConstImageU8 frame, const tracker::RoiF& roi,
                        imaging::ConstImageU8 probe_mask, int i, int j, float* mean) noexcept;

  bool have_ = false;
  float ref_[kCells * kCells] = {};
  bool ref_ok_[kCells * kCells] = {};
};

}  // namespace aarvis::pipeline
