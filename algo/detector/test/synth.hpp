#pragma once
// Synthetic drogue scenes for the detector's tests and benchmark (host code).
// A drogue: dark centre (coupling) of diameter D / ratio, a canopy of
// alternating panels with dark struts, a bright rim at the outer edge; all
// anti-aliased (4 x 4 supersampling) over whatever the image holds.
#include <cstdint>

#include "aarvis/imaging/image.hpp"

namespace aarvis::detector::synth {

struct Drogue {
  float cx = 0.0F;  // centre (pixel-centre coordinates)
  float cy = 0.0F;
  float diameter = 100.0F;
  float ratio = 2.5F;  // drogue diameter / centre diameter
  float gain = 1.0F;   // brightness: v' = gain * v + offset
  float offset = 0.0F;
  float rotation = 0.0F;  // panel rotation (rad)
  int panels = 8;
  float centre_dx = 0.0F;  // dark centre offset from the drogue centre (px)
  float centre_dy = 0.0F;
  bool square_centre = false;  // a square "centre" (shape-test negative)
  bool rim = true;
};

// Vertical sky gradient from top to bottom value.
void sky(imaging::ImageU8 img, int top, int bottom);
void fill(imaging::ImageU8 img, int value);
void draw_drogue(imaging::ImageU8 img, const Drogue& d);
void draw_disc(imaging::ImageU8 img, float cx, float cy, float r, int value);
// Rectangles, bars and a few lines of random grey levels (deterministic).
void clutter(imaging::ImageU8 img, std::uint32_t seed, int count);
// Gaussian-ish noise (sum of uniforms) of the given sigma.
void noise(imaging::ImageU8 img, float sigma, std::uint32_t seed);
// Full-range uniform noise.
void random_pixels(imaging::ImageU8 img, std::uint32_t seed);
// Vertical stripes of period `period`, black/white.
void stripes(imaging::ImageU8 img, int period);
// The probe: a grey bar from the bottom edge up to (tip_x, tip_y), half width
// growing from tip_half_width at the tip to base_half_width at the bottom.
// Drawn into img (value) and mask (255).
void probe(imaging::ImageU8 img, imaging::ImageU8 mask, float tip_x, float tip_y,
           float tip_half_width, float base_half_width, int value);

// Number of pixels of the disc (cx, cy, r) not covered by the mask.
double visible_fraction(imaging::ConstImageU8 mask, float cx, float cy, float r);

}  // namespace aarvis::detector::synth
