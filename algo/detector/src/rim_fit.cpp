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

// Outer edge of the rim along the ray at angle index a (of kRimRays): the
// radius in px, or a negative value when the ray is unusable.
float ray_edge(imaging::ConstImageU8 frame, float cx, float cy, float r0, int steps, int a,
               bool use_mask, imaging::ConstImageU8 probe_mask, float* profile) noexcept {
  constexpr float kStep = 0.5F;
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
  if (!usable) return -1.0F;
  // Step magnitude between samples one pixel apart, centred at i.
  float best = 0.0F;
  for (int i = 1; i < steps; ++i)
    best = std::fmax(best, std::fabs(profile[i + 1] - profile[i - 1]));
  if (best < 8.0F) return -1.0F;  // no edge on this ray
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
  if (edge < 2 || edge >= steps - 1) return -1.0F;
  const float gm = std::fabs(profile[edge] - profile[edge - 2]);
  const float g0 = std::fabs(profile[edge + 1] - profile[edge - 1]);
  const float gp = std::fabs(profile[edge + 2] - profile[edge]);
  const float den = gm - 2.0F * g0 + gp;
  const float off = den < 0.0F ? 0.5F * (gm - gp) / den : 0.0F;
  return r0 + kStep * (static_cast<float>(edge) + std::fmax(-1.0F, std::fmin(1.0F, off)));
}

bool ray_setup(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
               float min_factor, float max_factor, float* r0, int* steps) noexcept {
  if (frame.empty() || !(expected_radius > 1.0F) || !std::isfinite(cx) || !std::isfinite(cy) ||
      !(max_factor > min_factor) || min_factor <= 0.0F) {
    return false;
  }
  *r0 = min_factor * expected_radius;
  int n = static_cast<int>((max_factor - min_factor) * expected_radius / 0.5F);
  if (n > kMaxRimSteps) n = kMaxRimSteps;
  *steps = n;
  return n >= 4;
}

}  // namespace

RimFit fit_rim_radius(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
                      imaging::ConstImageU8 probe_mask, float min_factor,
                      float max_factor) noexcept {
  RimFit out;
  float r0 = 0.0F;
  int steps = 0;
  if (!ray_setup(frame, cx, cy, expected_radius, min_factor, max_factor, &r0, &steps)) return out;
  const bool use_mask =
      probe_mask.width() == frame.width() && probe_mask.height() == frame.height();
  float radii[kRimRays];
  int n = 0;
  float profile[kMaxRimSteps + 1];
  for (int a = 0; a < kRimRays; ++a) {
    const float r = ray_edge(frame, cx, cy, r0, steps, a, use_mask, probe_mask, profile);
    if (r > 0.0F) radii[n++] = r;
  }
  if (n < kRimRays / 3) return out;
  sort_small(radii, n);
  out.radius = n % 2 == 1 ? radii[n / 2] : 0.5F * (radii[n / 2 - 1] + radii[n / 2]);
  out.rays_used = n;
  out.ok = true;
  return out;
}

int rim_edge_points(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
                    imaging::ConstImageU8 probe_mask, ContourPoint* out, int capacity,
                    float max_deviation, float min_factor, float max_factor) noexcept {
  float r0 = 0.0F;
  int steps = 0;
  if (out == nullptr || capacity <= 0 ||
      !ray_setup(frame, cx, cy, expected_radius, min_factor, max_factor, &r0, &steps)) {
    return 0;
  }
  const bool use_mask =
      probe_mask.width() == frame.width() && probe_mask.height() == frame.height();
  float radii[kRimRays];
  float sorted[kRimRays];
  int n = 0;
  float profile[kMaxRimSteps + 1];
  for (int a = 0; a < kRimRays; ++a) {
    radii[a] = ray_edge(frame, cx, cy, r0, steps, a, use_mask, probe_mask, profile);
    if (radii[a] > 0.0F) sorted[n++] = radii[a];
  }
  if (n == 0) return 0;
  sort_small(sorted, n);
  const float median = n % 2 == 1 ? sorted[n / 2] : 0.5F * (sorted[n / 2 - 1] + sorted[n / 2]);
  int written = 0;
  for (int a = 0; a < kRimRays && written < capacity; ++a) {
    if (!(radii[a] > 0.0F) || std::fabs(radii[a] - median) > max_deviation * median) continue;
    const float ang = 6.2831853F * static_cast<float>(a) / static_cast<float>(kRimRays);
    out[written++] = ContourPoint{cx + radii[a] * std::cos(ang), cy + radii[a] * std::sin(ang)};
  }
  return written;
}

}  // namespace aarvis::detector
