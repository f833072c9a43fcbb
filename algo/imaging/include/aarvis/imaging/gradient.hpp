#pragma once
// Image gradients.
//
// Central differences gx(x, y) = (I(x+1, y) - I(x-1, y)) / 2 (same for gy);
// one-sided differences I(x+1) - I(x) / I(x) - I(x-1) at the first and last
// column (row). Units: grey levels per pixel. Images of width (height) 1 get
// gx (gy) = 0.
#include "aarvis/imaging/image.hpp"

namespace aarvis::imaging {

// gx and gy must have the size of src. Returns false otherwise.
bool gradient_central(ConstImageF src, ImageF gx, ImageF gy) noexcept;

}  // namespace aarvis::imaging
