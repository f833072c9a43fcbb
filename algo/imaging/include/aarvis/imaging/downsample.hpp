#pragma once
// Downsampling by 2 (the pyramid step of the tracker and the detector).
//
// Low-pass filter: a 2x2 box (the mean of each 2x2 block), then decimation:
//   dst(x, y) = (src(2x, 2y) + src(2x+1, 2y) + src(2x, 2y+1) + src(2x+1, 2y+1)) / 4.
// In pixel-corner coordinates (pixel i covers [i, i+1)) a destination pixel
// covers exactly the source area [2x, 2x+2), so coordinates scale by exactly
// 1/2 between levels (no half-pixel shift), and k box steps compose into one
// 2^k x 2^k block mean (downsample_block), which is what lets a pyramid level
// be built straight from the frame over a region of interest.
// An odd last row or column of src is dropped: dst is (src.w / 2, src.h / 2).
#include "aarvis/imaging/image.hpp"

namespace aarvis::imaging {

// 8-bit: the block mean rounded to nearest ((sum + 2) / 4). Returns false (and
// writes nothing) unless dst is exactly (src.w / 2, src.h / 2) and non-empty.
bool downsample_by_2(ConstImageU8 src, ImageU8 dst) noexcept;

// Float: the exact block mean. Same size rule.
bool downsample_by_2(ConstImageF src, ImageF dst) noexcept;

// Float with a wider low-pass: separable taps [1 3 3 1] / 8 over source
// pixels 2x-1 .. 2x+2 (the 2x2 box convolved with [1 2 1] / 4), symmetric
// about the same point as the box, so coordinates still halve exactly. Edge
// pixels are replicated (clamped) outside src. Less aliasing than the box:
// the tracker uses it between pyramid levels to widen the coarse levels'
// basin of convergence. Same size rule.
bool downsample_by_2_smooth(ConstImageF src, ImageF dst) noexcept;

// 2^log2_factor x 2^log2_factor block mean of an 8-bit image into float, equal
// (up to float rounding) to log2_factor repeated downsample_by_2 steps in
// float. log2_factor = 0 converts to float. dst must be exactly
// (src.w >> log2_factor, src.h >> log2_factor), non-empty; 0 <= log2_factor <= 7.
bool downsample_block(ConstImageU8 src, int log2_factor, ImageF dst) noexcept;

// Mask downsampling by 2 with a max filter: dst is nonzero (255) if any pixel
// of the 2x2 block is nonzero. Conservative for exclusion masks (the probe).
bool downsample_max_by_2(ConstImageU8 src, ImageU8 dst) noexcept;

}  // namespace aarvis::imaging
