#include "aarvis/executive/placeholder_pipeline.hpp"

#include <cmath>

namespace aarvis::executive {

void PlaceholderPipeline::detect_or_track(const CycleInput& in) noexcept {
  have_frame_ = in.frame != nullptr && in.condition == FrameCondition::Fresh;
  if (!have_frame_) return;
  const hal::Frame& f = *in.frame;
  exposure_ns_ = f.exposure_ns;
  sequence_ = f.sequence;
  const int w = f.width < imaging::kMaxFrameWidth ? f.width : imaging::kMaxFrameWidth;
  const int h = f.height < imaging::kMaxFrameHeight ? f.height : imaging::kMaxFrameHeight;
  const bool use_mask = !mask_.empty() && mask_.width() == w && mask_.height() == h;
  std::int64_t n = 0;
  std::int64_t su = 0;
  std::int64_t sv = 0;
  for (int y = 0; y < h; y += 2) {
    const std::uint8_t* row = f.luma + static_cast<std::ptrdiff_t>(y) * f.stride_bytes;
    const std::uint8_t* mrow = use_mask ? mask_.row(y) : nullptr;
    for (int x = 0; x < w; x += 2) {
      if (mrow != nullptr && mrow[x] != 0) continue;
      if (static_cast<int>(row[static_cast<std::ptrdiff_t>(x) * f.pixel_step]) <
          config_.dark_threshold) {
        ++n;
        su += x;
        sv += y;
      }
    }
  }
  found_ = n >= config_.min_pixels;
  if (!found_) return;
  const double dn = static_cast<double>(n);
  u_ = static_cast<double>(su) / dn;
  v_ = static_cast<double>(sv) / dn;
  diameter_px_ = 2.0 * std::sqrt(4.0 * dn / 3.14159265358979323846);
}

void PlaceholderPipeline::estimate_pose(Measurement& out) noexcept {
  out = Measurement{};
  out.state = found_ ? VisionState::Tracking : VisionState::Detecting;
  if (!have_frame_ || !found_ || !(diameter_px_ > 0.0)) return;
  const double z = config_.fx * config_.blob_diameter_m / diameter_px_;
  out.position_m << (u_ - config_.cx) * z / config_.fx, (v_ - config_.cy) * z / config_.fy, z;
  const double sxy = z / config_.fx;  // one pixel at range z
  out.sigma_m << sxy, sxy, z / diameter_px_;
  out.exposure_ns = exposure_ns_;
  out.frame_sequence = sequence_;
  out.valid = true;
}

}  // namespace aarvis::executive
