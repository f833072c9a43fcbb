#pragma once
// PLACEHOLDER vision work, until the real pipeline (firmware/pipeline:
// detector + HMPMR-ICIA tracker + pose) plugs into the CycleWork interface.
// It is NOT the paper's method: it thresholds the frame on a 2-pixel grid,
// takes the centroid and the equivalent diameter of the dark pixels outside
// the probe mask, and turns them into a camera-frame position with a pinhole
// model (x right, y down, z along the optical axis) and a known blob
// diameter. It exists so the executive, the board and the CAN link can be
// exercised end to end. Bounded: one pass over at most kMaxFrameWidth x
// kMaxFrameHeight / 4 pixels.
#include <cstdint>

#include "aarvis/executive/cycle_work.hpp"
#include "aarvis/imaging/image.hpp"

namespace aarvis::executive {

struct PlaceholderPipelineConfig {
  double fx = 600.0, fy = 600.0, cx = 320.0, cy = 240.0;  // pinhole, px
  double blob_diameter_m = 0.3;                           // physical diameter of the dark blob
  int dark_threshold = 40;                                // grey level: pixels below it are "dark"
  int min_pixels = 12;                                    // blob smaller than this: not found
};

class PlaceholderPipeline final : public CycleWork {
 public:
  // `probe_mask` may be empty; non-zero mask pixels are ignored (probe).
  PlaceholderPipeline(const PlaceholderPipelineConfig& config,
                      imaging::ConstImageU8 probe_mask) noexcept
      : config_(config), mask_(probe_mask) {}

  void detect_or_track(const CycleInput& in) noexcept override;
  void estimate_pose(Measurement& out) noexcept override;
  void reset() noexcept override { found_ = false; }

 private:
  PlaceholderPipelineConfig config_;
  imaging::ConstImageU8 mask_;
  bool found_ = false;
  bool have_frame_ = false;
  double u_ = 0.0, v_ = 0.0, diameter_px_ = 0.0;
  std::int64_t exposure_ns_ = 0;
  std::uint32_t sequence_ = 0;
};

}  // namespace aarvis::executive
