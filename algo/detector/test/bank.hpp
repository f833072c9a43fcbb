#pragma once
// Template banks rendered from the synthetic drogue (test/benchmark helper).
#include <cmath>
#include <cstdint>

#include "aarvis/detector/detector.hpp"
#include "synth.hpp"

namespace aarvis::detector::synth {

inline imaging::FixedImage<std::uint8_t, kMaxTemplateSide, kMaxTemplateSide>& template_scratch() {
  static imaging::FixedImage<std::uint8_t, kMaxTemplateSide, kMaxTemplateSide> img;
  return img;
}

// Renders a drogue of diameter d on a sky-grey square of side ~d (even) and
// returns the square (the drogue's ROI).
inline imaging::ConstImageU8 render_template(float d, float rotation = 0.0F, int background = 185) {
  auto& img = template_scratch();
  int side = static_cast<int>(std::lround(d / 2.0F)) * 2;
  if (side > kMaxTemplateSide) side = kMaxTemplateSide;
  (void)img.resize(side, side);
  fill(img.view(), background);
  Drogue dr;
  dr.diameter = d;
  dr.cx = 0.5F * static_cast<float>(side - 1);
  dr.cy = dr.cx;
  dr.rotation = rotation;
  draw_drogue(img.view(), dr);
  return img.view();
}

// Diameter i of K spaced geometrically over [d_min, d_max].
inline float bank_diameter(int i, int k, float d_min, float d_max) {
  const float t = k > 1 ? static_cast<float>(i) / static_cast<float>(k - 1) : 0.0F;
  return d_min * std::pow(d_max / d_min, t);
}

// K templates with diameters spaced geometrically over [d_min, d_max] and
// varying panel rotation; returns how many the detector accepted.
inline int add_bank(Detector& det, int k, float d_min, float d_max) {
  int ok = 0;
  for (int i = 0; i < k; ++i) {
    const float d = bank_diameter(i, k, d_min, d_max);
    ok += det.add_template(render_template(d, 0.2F * static_cast<float>(i))) ? 1 : 0;
  }
  return ok;
}

}  // namespace aarvis::detector::synth
