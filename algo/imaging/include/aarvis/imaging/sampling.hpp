#pragma once
// Bilinear sampling that reports whether the sample lies inside the image.
//
// Coordinates are in pixel-centre convention: (0, 0) is the centre of the
// top-left pixel. A sample is inside when 0 <= x <= w-1 and 0 <= y <= h-1,
// i.e. all four neighbours used by the interpolation exist (at the last row
// or column the weight of the missing neighbour is zero). Outside (or for a
// NaN coordinate) the function returns false and writes 0 to *value.
#include "aarvis/imaging/image.hpp"

namespace aarvis::imaging {

bool sample_bilinear(ConstImageF img, float x, float y, float* value) noexcept;
bool sample_bilinear(ConstImageU8 img, float x, float y, float* value) noexcept;

// Nearest pixel (round half up) of an 8-bit image; false when outside
// [-0.5, w-0.5) x [-0.5, h-0.5). Used for masks.
bool sample_nearest(ConstImageU8 img, float x, float y, std::uint8_t* value) noexcept;

}  // namespace aarvis::imaging
