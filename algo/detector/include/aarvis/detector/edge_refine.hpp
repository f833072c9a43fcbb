#pragma once
// Sub-pixel refinement of the dark centre's contour, for the ellipse pose.
//
// Why: extract_dark_centre_contour() gives the pixel boundary of the region
// darker than the segmentation threshold. That threshold (60) sits near the
// dark side of the centre -> collar step (32 -> 185), so the boundary lies
// ~0.3 px inside the true edge, and its points are quantised to half pixels.
// The centre is only ~14 px in radius at 7.6 m: 0.3 px is a 2 % range error.
//
// How: each point is moved along the ray from the centre estimate (cx, cy)
// through it to where the bilinear intensity profile crosses the mid level
// (lo + hi) / 2 of the profile's darkest and brightest samples within
// +-kRefineHalfWidth px: the 50 % point of a blurred step, which a
// symmetric blur leaves in place. A point is dropped when its profile leaves
// the image, touches the probe mask, has less contrast than min_contrast, or
// has no dark-to-bright crossing. Bounded: kRefineSamples samples per point.
#include "aarvis/detector/types.hpp"
#include "aarvis/imaging/image.hpp"

namespace aarvis::detector {

inline constexpr float kRefineHalfWidth = 2.5F;  // px either side of the point
inline constexpr float kRefineStep = 0.25F;      // px between samples
inline constexpr int kRefineSamples = 21;        // 2 * 2.5 / 0.25 + 1

// Refines pts[0..n) in place and compacts the kept points to the front;
// returns how many were kept. Coordinates are pixel-centre (pixel i centred
// at i); probe_mask is frame-sized (nonzero = probe) or empty.
int refine_contour_subpixel(imaging::ConstImageU8 frame, float cx, float cy, ContourPoint* pts,
                            int n, imaging::ConstImageU8 probe_mask,
                            float min_contrast = 24.0F) noexcept;

// Share (0..1) of `bins` equal angular sectors around (cx, cy) that hold at
// least one point: how much of the closed contour the points cover. bins is
// clamped to 1..72.
float angular_coverage(const ContourPoint* pts, int n, float cx, float cy, int bins = 36) noexcept;

}  // namespace aarvis::detector
