#include "aarvis/detector/edge_refine.hpp"

#include <cmath>

#include "aarvis/imaging/sampling.hpp"

namespace aarvis::detector {

int refine_contour_subpixel(imaging::ConstImageU8 frame, float cx, float cy, ContourPoint* pts,
                            int n, imaging::ConstImageU8 probe_mask, float min_contrast) noexcept {
  if (frame.empty() || pts == nullptr || n <= 0 || !std::isfinite(cx) || !std::isfinite(cy)) {
    return 0;
  }
  const bool use_mask =
      probe_mask.width() == frame.width() && probe_mask.height() == frame.height();
  constexpr int kMid = kRefineSamples / 2;
  int kept = 0;
  float prof[kRefineSamples];
  for (int i = 0; i < n; ++i) {
    const float px = pts[i].x;
    const float py = pts[i].y;
    const float dx = px - cx;
    const float dy = py - cy;
    const float len = std::sqrt(dx * dx + dy * dy);
    if (!(len >= 1.0F)) continue;
    const float ux = dx / len;
    const float uy = dy / len;
    bool usable = true;
    float lo = 255.0F;
    float hi = 0.0F;
    for (int k = 0; k < kRefineSamples && usable; ++k) {
      const float t = kRefineStep * static_cast<float>(k - kMid);
      const float x = px + t * ux;
      const float y = py + t * uy;
      usable = imaging::sample_bilinear(frame, x, y, &prof[k]);
      if (usable && use_mask) {
        std::uint8_t m = 0;
        usable = imaging::sample_nearest(probe_mask, x, y, &m) && m == 0;
      }
      if (usable) {
        lo = std::fmin(lo, prof[k]);
        hi = std::fmax(hi, prof[k]);
      }
    }
    if (!usable || !(hi - lo >= min_contrast)) continue;
    const float mid = 0.5F * (lo + hi);
    // The dark -> bright crossing nearest the original point.
    int k = kMid;
    bool found = false;
    if (prof[kMid] < mid) {
      for (; k + 1 < kRefineSamples; ++k) {
        if (prof[k + 1] >= mid) {
          found = true;
          break;
        }
      }
    } else {
      for (; k - 1 >= 0; --k) {
        if (prof[k - 1] < mid) {
          --k;
          found = true;
          break;
        }
      }
    }
    if (!found) continue;
    const float den = prof[k + 1] - prof[k];
    const float frac = den > 0.0F ? (mid - prof[k]) / den : 0.5F;
    const float t = kRefineStep * (static_cast<float>(k - kMid) + frac);
    pts[kept] = ContourPoint{px + t * ux, py + t * uy};
    ++kept;
  }
  return kept;
}

float angular_coverage(const ContourPoint* pts, int n, float cx, float cy, int bins) noexcept {
  constexpr int kMaxBins = 72;
  if (pts == nullptr || n <= 0) return 0.0F;
  if (bins < 1) bins = 1;
  if (bins > kMaxBins) bins = kMaxBins;
  bool hit[kMaxBins] = {};
  for (int i = 0; i < n; ++i) {
    const float a = std::atan2(pts[i].y - cy, pts[i].x - cx);  // -pi..pi
    if (!std::isfinite(a)) continue;
    int b = static_cast<int>((a + 3.14159265F) / 6.2831853F * static_cast<float>(bins));
    if (b < 0) b = 0;
    if (b >= bins) b = bins - 1;
    hit[b] = true;
  }
  int c = 0;
  for (int b = 0; b < bins; ++b) c += hit[b] ? 1 : 0;
  return static_cast<float>(c) / static_cast<float>(bins);
}

}  // namespace aarvis::detector
