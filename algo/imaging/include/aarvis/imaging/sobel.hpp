#pragma once
// Sobel edge images (the detector's template-matching input, paper 4.3).
//
//   gx = [-1 0 1; -2 0 2; -1 0 1] * I,   gy = [-1 -2 -1; 0 0 0; 1 2 1] * I
//   E(x, y) = min(255, (|gx| + |gy| + 2) / 4)
//
// The L1 magnitude scaled by 1/4 keeps a unit step of 64 grey levels at 128
// and saturates only above a step of ~128 on both axes. Borders replicate the
// edge pixel (clamped coordinates), so a uniform image gives E = 0 everywhere,
// including the first and last rows and columns. Cost: one pass, O(w h).
#include "aarvis/imaging/image.hpp"

namespace aarvis::imaging {

// dst must have the size of src (width <= kMaxFrameWidth). Returns false (and
// writes nothing) otherwise or if src is empty.
bool sobel_magnitude(ConstImageU8 src, ImageU8 dst) noexcept;

}  // namespace aarvis::imaging
