#pragma once
// Whole-image operations shared by the tracker and the detector.
#include "aarvis/imaging/image.hpp"

namespace aarvis::imaging {

// Copies min(src, dst) sized region from src's origin into dst's origin.
// Returns the number of pixels copied.
int copy_pixels(ConstImageU8 src, ImageU8 dst) noexcept;

}  // namespace aarvis::imaging
