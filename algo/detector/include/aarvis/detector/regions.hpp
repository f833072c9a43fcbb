#pragma once
// Dark-region segmentation with fixed-capacity tables, and the shape tests of
// the detector's verification (paper 4.3: area, fitted rectangle, location),
// extended with a circle fit of the free contour for occluded centres.
//
// Labelling: pixels with grey < threshold that are not probe pixels, inside a
// rectangle of the image, 8-connected. Two passes with a union-find table of
// kMaxLabels provisional labels; when the table is full, regions that would need a fresh label
// are left unlabelled and overflow() is set (a frame that fragmented is not
// trusted). Cost O(area pixels); find() is path-halving, bounded by the table.
//
// Contour: a region pixel with a 4-neighbour outside the region contributes
// the midpoint between the two pixels. If that neighbour is a probe pixel or
// lies outside the image the point bounds the occluder, not the region: it
// is counted as occluded and left out of fits and contours.
#include <cstdint>

#include "aarvis/detector/types.hpp"
#include "aarvis/imaging/image.hpp"

namespace aarvis::detector {

using LabelImage = imaging::ImageView<std::uint16_t>;

struct Region {
  std::int32_t area = 0;
  std::int32_t min_x = 0;
  std::int32_t min_y = 0;
  std::int32_t max_x = 0;  // inclusive
  std::int32_t max_y = 0;
  std::int64_t sum_x = 0;
  std::int64_t sum_y = 0;

  float centroid_x() const noexcept {
    return area > 0 ? static_cast<float>(static_cast<double>(sum_x) / area) : 0.0F;
  }
  float centroid_y() const noexcept {
    return area > 0 ? static_cast<float>(static_cast<double>(sum_y) / area) : 0.0F;
  }
  int box_width() const noexcept { return max_x - min_x + 1; }
  int box_height() const noexcept { return max_y - min_y + 1; }
};

struct Shape {
  float aspect = 0.0F;  // fitted (axis-aligned) rectangle: long / short side
  float fill = 0.0F;    // area / rectangle area
  int free_points = 0;
  int occluded_points = 0;
  // Circle fit (algebraic, Kasa) of the free contour points.
  bool fit_ok = false;
  float cx = 0.0F;
  float cy = 0.0F;
  float radius = 0.0F;
  float residual = 0.0F;     // RMS radial residual / radius
  float disc_fill = 0.0F;    // region pixels / non-probe pixels inside the fitted disc;
                             // computed only if occluded_points > 0 (else 0)
  std::int64_t scanned = 0;  // pixels visited
};

class RegionTable {
 public:
  // Labels dark regions of grey inside area (clipped to the image) into
  // labels (size of grey; only pixels inside area are written). mask: same
  // size as grey or empty. Returns the number of regions (labels 1..n).
  int label(imaging::ConstImageU8 grey, imaging::ConstImageU8 mask, const imaging::Rect& area,
            int threshold, LabelImage labels) noexcept;
  // The same by pixels (the first pass visits every pixel; label() visits
  // runs of dark pixels and falls back to this on overflow): the same labels,
  // regions and overflow for every input (Regions.RunLabellingEqualsPixelLabelling).
  int label_by_pixel(imaging::ConstImageU8 grey, imaging::ConstImageU8 mask,
                     const imaging::Rect& area, int threshold, LabelImage labels) noexcept;

  int count() const noexcept { return count_; }
  bool overflow() const noexcept { return overflow_; }
  const Region& region(int label) const noexcept { return regions_[label]; }
  const imaging::Rect& area() const noexcept { return area_; }

  // Shape of region `label` from the last label() call. Not const: it keeps
  // the free contour points of its first pass (up to kPointCache) for the
  // circle fit's residual instead of visiting the region twice.
  Shape shape(int label, LabelImage labels, imaging::ConstImageU8 mask) noexcept;

  // Free contour points of region `label`, scaled: p_out = scale * p + offset.
  // Writes at most capacity points, evenly subsampled; returns the count.
  int contour(int label, LabelImage labels, imaging::ConstImageU8 mask, float scale, float offset,
              ContourPoint* out, int capacity) const noexcept;

 private:
  std::uint16_t find(std::uint16_t a) noexcept;
  // Final labels and region statistics from provisional labels 1 .. next - 1.
  int resolve(LabelImage labels, int next) noexcept;

  // Runs of dark pixels of the row above and the current row (label()).
  struct Run {
    std::int32_t start = 0;  // area columns, inclusive
    std::int32_t end = 0;
    std::uint16_t label = 0;  // provisional
  };
  static constexpr int kMaxRowRuns = imaging::kMaxFrameWidth / 2;  // a row has <= (w + 1) / 2
  Run runs_[2][kMaxRowRuns] = {};
  std::uint8_t dark_[imaging::kMaxFrameWidth] = {};

  static constexpr int kPointCache = 4096;  // 32 KB: a 1000-pixel-wide region's contour
  float cache_x_[kPointCache] = {};
  float cache_y_[kPointCache] = {};
  std::uint16_t parent_[kMaxLabels] = {};
  std::uint16_t final_[kMaxLabels] = {};
  Region regions_[kMaxLabels] = {};
  int count_ = 0;
  bool overflow_ = false;
  imaging::Rect area_;
  int image_w_ = 0;
  int image_h_ = 0;
};

}  // namespace aarvis::detector
