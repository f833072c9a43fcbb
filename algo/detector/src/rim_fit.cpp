#include "aarvis/detector/rim_fit.hpp"

#include <cmath>

#include "aarvis/imaging/sampling.hpp"

namespace aarvis::detector {
namespace {

// Insertion sort of at most kRimRays values (bounded, no heap).
void sort_small(float* v, int n) noexcept {
  for (int i = 1; i < n; ++i) {
    const float x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > x) {
      v[j + 1] = v[j];
      --j;
    }
    v[j + 1] = x;
  }
}

}  // namespace

RimFit fit_rim_radius(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
                      imaging::ConstImageU8 probe_mask, float min_factor,
                      float max_factor) noexcept {
  RimFit out;
  if (frame.empty() || !(expected_radius > 1.0F) || !std::isfinite(cx) || !std::isfinite(cy) ||
      !(max_factor > min_factor) || min_factor <= 0.0F) {
    return out;
  }
  const bool use_mask =
      probe_mask.width() == frame.width() && probe_mask.height() == frame.height();
  constexpr float kStep = 0.5F;
  const float r0 = min_factor * expected_radius;
  int steps = static_cast<int>((max_factor - min_factor) * expected_radius / kStep);
  if (steps > kMaxRimSteps) steps = kMaxRimSteps;
  if (steps < 4) return out;

  float radii[kRimRays];
  int n = 0;
  float profile[kMaxRimSteps + 1];
  for (int a = 0; a < kRimRays; ++a) {
    const float ang = 6.2831853F * static_cast<float>(a) / static_cast<float>(kRimRays);
    const float ux = std::cos(ang);
    const float uy = std::sin(ang);
    bool usable = true;
    for (int i = 0; i <= steps && usable; ++i) {
      const float r = r0 + kStep * static_cast<float>(i);
      const float x = cx + r * ux;
      const float y = cy + r * uy;
      usable = imaging::sample_bilinear(frame, x, y, &profile[i]);
      if (usable && use_mask) {
        const int xi = static_cast<int>(std::lround(x));
        const int yi = static_cast<int>(std::lround(y));
        usable = probe_mask.contains(xi, yi) && probe_mask.at(xi, yi) == 0;
      }
    }
    if (!usable) continue;
    // Step magnitude between samples one pixel apart, centred at i.
    float best = 0.0F;
    for (int i = 1; i < steps; ++i)
      best = std::fmax(best, std::fabs(profile[i + 1] - profile[i - 1]));
    if (best < 8.0F) continue;  // no edge on this ray
    int edge = -1;
    for (int i = steps - 1; i >= 1; --i) {
      if (std::fabs(profile[i + 1] - profile[i - 1]) >= 0.3F * best) {
        // Walk to the local maximum of this step.
        edge = i;
        while (edge > 1 && std::fabs(profile[edge] - profile[edge - 2]) >
                               std::fabs(profile[edge + 1] - profile[edge - 1])) {
          --edge;
        }
        break;
      }
    }
    if (edge < 2 || edge >= steps - 1) continue;
    const float gm = std::fabs(profile[edge] - profile[edge - 2]);
    const float g0 = std::fabs(profile[edge + 1] - profile[edge - 1]);
    const float gp = std::fabs(profile[edge + 2] - profile[edge]);
    const float den = gm - 2.0F * g0 + gp;
    const float off = den < 0.0F ? 0.5F * (gm - gp) / den : 0.0F;
    radii[n++] = r0 + kStep * (static_cast<float>(edge) + std::fmax(-1.0F, std::fmin(1.0F, off)));
  }
  if (n < kRimRays / 3) return out;
  sort_small(radii, n);
  out.radius = n % 2 == 1 ? radii[n / 2] : 0.5F * (radii[n / 2 - 1] + radii[n / 2]);
  out.rays_used = n;
  out.ok = true;
  return out;
}

}  // namespace aarvis::detector
