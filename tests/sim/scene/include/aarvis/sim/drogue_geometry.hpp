#pragma once
// The drogue's appearance: a planar disc (the canopy seen along its axis)
// with radial layers, from the centre out:
//   throat    darkest core of the coupling
//   coupling  the dark coupling centre the detector segments (0.20 m)
//   collar    bright metal collar around the coupling
//   canopy    panels alternating in brightness, separated by dark struts,
//             with a seam ring (strong radial and circular edges)
//   rim       bright outer rim; its outside edge is the outer diameter
// Grey levels are for unit exposure, before vignetting and noise.
namespace aarvis::sim {

struct DrogueGeometry {
  double outer_diameter_m = 0.61;   // the "known diameter" of the pose stage
  double centre_diameter_m = 0.20;  // dark coupling centre
  double throat_diameter_m = 0.11;
  double collar_width_m = 0.018;
  double rim_width_m = 0.028;
  double seam_radius_m = 0.205;
  double seam_width_m = 0.008;
  int panels = 16;
  double strut_width_m = 0.014;

  float throat_grey = 10.0F;
  float coupling_grey = 32.0F;
  float collar_grey = 185.0F;
  float panel_light_grey = 158.0F;
  float panel_dark_grey = 112.0F;
  float strut_grey = 58.0F;
  float seam_grey = 84.0F;
  float rim_grey = 238.0F;

  double outer_radius() const noexcept { return 0.5 * outer_diameter_m; }
  double centre_radius() const noexcept { return 0.5 * centre_diameter_m; }
};

}  // namespace aarvis::sim
