#pragma once
// Small types shared by the detector's headers.
#include <cstdint>

namespace aarvis::detector {

inline constexpr int kMaxTemplates = 16;      // bank capacity (K = 10 by default)
inline constexpr int kMaxTemplateSide = 512;  // full-resolution template side
inline constexpr int kPyramidLevels = 5;      // E0 (half resolution) .. E4
inline constexpr int kMaxCandidatesPerTemplate = 4;
inline constexpr int kMaxRefineRadius = 3;
inline constexpr int kMaxLabels = 4096;  // provisional labels per segmentation

// Boundary point of the dark centre (pixel coordinates, pixel centres at
// integers: pixel (x, y) covers [x - 0.5, x + 0.5) x [y - 0.5, y + 0.5)).
struct ContourPoint {
  float x;
  float y;
};

}  // namespace aarvis::detector
