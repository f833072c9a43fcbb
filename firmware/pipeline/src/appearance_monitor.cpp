#include "aarvis/pipeline/appearance_monitor.hpp"

#include <cmath>

#include "aarvis/imaging/sampling.hpp"

namespace aarvis::pipeline {

bool AppearanceMonitor::cell_mean(imaging::ConstImageU8 frame, const tracker::RoiF& roi,
                                  imaging::ConstImageU8 probe_mask, int i, int j,
                                  float* mean) noexcept {
  const bool use_mask =
      probe_mask.width() == frame.width() && probe_mask.height() == frame.height();
  const float cw = roi.width / static_cast<float>(kCells);
  const float ch = roi.height / static_cast<float>(kCells);
  float sum = 0.0F;
  for (int b = 0; b < kSub; ++b) {
    for (int a = 0; a < kSub; ++a) {
      // Corner convention ROI -> pixel-centre sample coordinates (- 0.5).
      const float x = roi.x + cw * (static_cast<float>(i) +
                                    (static_cast<float>(a) + 0.5F) / static_cast<float>(kSub)) -
                      0.5F;
      const float y = roi.y + ch * (static_cast<float>(j) +
                                    (static_cast<float>(b) + 0.5F) / static_cast<float>(kSub)) -
                      0.5F;
      float v = 0.0F;
      if (!imaging::sample_bilinear(frame, x, y, &v)) return false;
      if (use_mask) {
        std::uint8_t m = 0;
        if (imaging::sample_nearest(probe_mask, x, y, &m) && m != 0) return false;
      }
      sum += v;
    }
  }
  *mean = sum / static_cast<float>(kSub * kSub);
  return true;
}

void AppearanceMonitor::capture(imaging::ConstImageU8 frame, const tracker::RoiF& roi,
                                imaging::ConstImageU8 probe_mask) noexcept {
  have_ = false;
  if (frame.empty() || !(roi.width > 1.0F) || !(roi.height > 1.0F)) return;
  int usable = 0;
  for (int j = 0; j < kCells; ++j) {
    for (int i = 0; i < kCells; ++i) {
      const int k = j * kCells + i;
      ref_ok_[k] = cell_mean(frame, roi, probe_mask, i, j, &ref_[k]);
      if (ref_ok_[k]) ++usable;
    }
  }
  have_ = usable >= kMinCells;
}

bool AppearanceMonitor::score(imaging::ConstImageU8 frame, const tracker::RoiF& roi,
                              imaging::ConstImageU8 probe_mask, float* zncc) const noexcept {
  if (!have_ || frame.empty() || !(roi.width > 1.0F) || !(roi.height > 1.0F)) return false;
  double sa = 0.0;
  double sb = 0.0;
  double saa = 0.0;
  double sbb = 0.0;
  double sab = 0.0;
  int n = 0;
  for (int j = 0; j < kCells; ++j) {
    for (int i = 0; i < kCells; ++i) {
      const int k = j * kCells + i;
      float b = 0.0F;
      if (!ref_ok_[k] || !cell_mean(frame, roi, probe_mask, i, j, &b)) continue;
      const double a = static_cast<double>(ref_[k]);
      const double bd = static_cast<double>(b);
      sa += a;
      sb += bd;
      saa += a * a;
      sbb += bd * bd;
      sab += a * bd;
      ++n;
    }
  }
  if (n < kMinCells) return false;
  const double dn = static_cast<double>(n);
  const double va = saa - sa * sa / dn;
  const double vb = sbb - sb * sb / dn;
  const double cov = sab - sa * sb / dn;
  // A flat region (variance ~0 on either side) does not look like a drogue.
  constexpr double kMinVariance = 1.0;  // grey levels^2 per cell
  if (!(va > kMinVariance * dn) || !(vb > kMinVariance * dn)) {
    *zncc = 0.0F;
    return true;
  }
  *zncc = static_cast<float>(cov / std::sqrt(va * vb));
  return true;
}

}  // namespace aarvis::pipeline
