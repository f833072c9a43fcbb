#pragma once
// Drogue rim radius around a verified dark centre.
//
// Why: the paper's pose scales with the ROI side, taken as the drogue's
// diameter D. A template-matching ROI has the size of the nearest template
// (up to ~10 % off between bank scales) and a fallback ROI the centre
// diameter times a ratio; either error turns straight into range error
// (x in the probe frame). Measuring the rim's outer edge gives the ROI the
// drogue's real apparent size before the tracker takes over.
//
// How: along kRimRays rays from the centre, the intensity profile is sampled
// (bilinear, 0.5 px steps) over [min_factor, max_factor] x expected_radius;
// the outermost step whose magnitude is at least 0.3 of the ray's strongest is
// taken as the rim's outer edge, refined to sub-pixel by a parabola through
// the step magnitudes. Rays leaving the image or crossing the probe mask are
// skipped. The radius is the median of the rays' radii; fewer than
// kRimRays / 3 usable rays give no answer. Bounded: kRimRays x kMaxSteps
// samples.
#include "aarvis/detector/types.hpp"
#include "aarvis/imaging/image.hpp"

namespace aarvis::detector {

inline constexpr int kRimRays = 48;
inline constexpr int kMaxRimSteps = 1024;

struct RimFit {
  bool ok = false;
  float radius = 0.0F;  // px, full resolution
  int rays_used = 0;
};

// centre in pixel-centre coordinates (pixel i centred at i); probe_mask
// frame-sized (nonzero = probe) or empty.
RimFit fit_rim_radius(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
                      imaging::ConstImageU8 probe_mask, float min_factor = 0.8F,
                      float max_factor = 1.25F) noexcept;

// The rim's outer edge points themselves (for the ellipse pose on the rim):
// one point per usable ray (at most kRimRays), those whose radius is more
// than max_deviation x the rays' median away from it left out (a background
// edge, a strut). Returns the count written (at most capacity).
int rim_edge_points(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
                    imaging::ConstImageU8 probe_mask, ContourPoint* out, int capacity,
                    float max_deviation = 0.1F, float min_factor = 0.8F,
                    float max_factor = 1.25F) noexcept;

}  // namespace aarvis::detector
