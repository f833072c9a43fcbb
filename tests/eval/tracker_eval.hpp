#pragma once
// In-process tracker runs on simulator frames for the evaluation's tests 1 (masks)
// and 3 (switching criteria): the HMPMR-ICIA tracker of algo/tracker with
// the board's thresholds, initialised from the truth's ROI (an oracle
// detector, so what is measured is the tracker alone).
#include <optional>
#include <string>
#include <vector>

#include "aarvis/sim/scenario.hpp"
#include "aarvis/tracker/tracker.hpp"

namespace aarvis::eval {

// The tracker configuration bsp/host-sim/config.toml gives the firmware
// (read with aarvis::config, mapped as the firmware maps it).
tracker::TrackerConfig board_tracker_config(const std::string& source_dir);

// ROI of the drogue's bounding square from the truth (corner convention).
tracker::RoiF truth_roi(const sim::TruthRow& t);

struct MaskRun {
  std::string scenario;  // name, "+background" when not the scenario's own
  bool masks = true;
  int frames = 0;
  int tracked = 0;             // frames with a kept track
  int losses_in_view = 0;      // track lost while >= 20 % visible and the centre in the image
  int drifts = 0;              // kept track whose centre is off the truth by > 1/4 diameter
  int first_failure = -1;      // frame of the first loss-in-view or drift
  double max_centre_err_px = 0.0;  // over kept, non-drifted frames
  double max_occlusion_tracked = 0.0;
  int failures() const noexcept { return losses_in_view + drifts; }
};

// Tracks `name` (60 Hz, default seed) with or without masks M and P. After
// a failure or an excused loss the tracker is re-initialised from the truth
// at the next frame where the drogue's centre is in view and half visible.
MaskRun run_masks(const std::string& source_dir, const std::string& name, bool masks,
                  std::optional<sim::BackgroundKind> background = std::nullopt);

std::string format_mask_run(const MaskRun& r);

}  // namespace aarvis::eval
