#pragma once
// The drogue's appearance: a planar disc (the canopy seen along its axis)
// with radial layers, from the centre out:
//   throat    darkest core of the coupling
//   coupling  the dark coupling centre the detector segments
//   collar    bright (metal) ring around the coupling; width 0: none
//   canopy    panels alternating in brightness, separated by dark struts
//             (ribs), optionally with a seam ring, shaded along the cone
//             and lit from above
//   rim band  painted band on the canopy's edge, optionally with marks;
//             width 0: none (the canopy's edge is the outer edge)
// The outer diameter is always the edge of the outermost layer. Grey levels
// are for unit exposure, before vignetting and noise.
//
// Named designs (drogue_designs()) vary these layers; `standard` is the
// drogue every scenario rendered before the designs existed, and renders
// the same bytes.
#include <cstddef>
#include <string>

#include "aarvis/sim/background.hpp"

namespace aarvis::sim {

struct DrogueGeometry {
  double outer_diameter_m = 0.61;   // the "known diameter" of the pose stage
  double centre_diameter_m = 0.20;  // dark coupling centre
  double throat_diameter_m = 0.11;  // <= centre_diameter_m
  double collar_width_m = 0.018;
  double rim_width_m = 0.028;
  double seam_radius_m = 0.205;
  double seam_width_m = 0.008;  // 0: no seam
  int panels = 16;              // = ribs (struts); even, so light and dark alternate
  double strut_width_m = 0.014;
  int rim_marks = 0;               // marks evenly spaced around the band
  double rim_mark_width_m = 0.05;  // arc length of one mark

  float throat_grey = 10.0F;
  float coupling_grey = 32.0F;
  float collar_grey = 185.0F;
  float panel_light_grey = 158.0F;
  float panel_dark_grey = 112.0F;
  float strut_grey = 58.0F;
  float seam_grey = 84.0F;
  float rim_grey = 238.0F;
  float rim_mark_grey = 40.0F;

  // Canopy shading: a panel's grey is multiplied by
  //   (cone_inner + cone_gain * f) * (1 - top_light * b / r)
  // with f = 0 at the canopy's inner edge, 1 at its outer edge (the cone is
  // darker toward the centre) and b / r the sine of the angle below the
  // drogue's x axis (lit from above). 1, 0, 0: flat.
  float cone_inner = 0.80F;
  float cone_gain = 0.36F;
  float top_light = 0.10F;

  double outer_radius() const noexcept { return 0.5 * outer_diameter_m; }
  double centre_radius() const noexcept { return 0.5 * centre_diameter_m; }
  double throat_radius() const noexcept { return 0.5 * throat_diameter_m; }
  double collar_outer_radius() const noexcept { return centre_radius() + collar_width_m; }
  double band_inner_radius() const noexcept { return outer_radius() - rim_width_m; }
  bool has_band() const noexcept { return rim_width_m > 0.0; }
};

// Throws std::invalid_argument naming the field if g is not a drogue the
// renderer and the drogue model describe correctly: layers out of order,
// a dark centre not dark (>= 40 grey: the detector segments it with
// dark_threshold 60 at unit exposure), an odd or out-of-range rib count, a
// grey level that would clip, marks that overlap.
void check_geometry(const DrogueGeometry& g);

struct DrogueDesign {
  const char* name;
  const char* description;
  DrogueGeometry geometry;
  SkyTone natural_sky;  // the sky it is rendered on unless --sky says otherwise
};

// The designs, a constant table (no allocation: the tests' leak checker
// and the host-sim board see none when a scenario first looks one up).
struct DrogueDesignTable {
  const DrogueDesign* first;
  std::size_t count;
  const DrogueDesign* begin() const noexcept { return first; }
  const DrogueDesign* end() const noexcept { return first + count; }
  std::size_t size() const noexcept { return count; }
};

// standard, banded, plain, dark-band (docs/simulator.md, "Drogue designs").
DrogueDesignTable drogue_designs() noexcept;
// The design called name; throws std::invalid_argument listing the names.
const DrogueDesign& find_design(const std::string& name);

}  // namespace aarvis::sim
