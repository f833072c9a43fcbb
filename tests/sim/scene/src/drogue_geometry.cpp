#include "aarvis/sim/drogue_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace aarvis::sim {
namespace {

[[noreturn]] void refuse(const char* field, double value, const char* why) {
  char buf[256];
  (void)std::snprintf(buf, sizeof buf, "drogue geometry: %s = %g: %s", field, value, why);
  throw std::invalid_argument(buf);
}

// Issue 17's drogue: a bright painted band with six dark marks on a darker
// canopy; a bright metal coupling ring around the small dark throat, which
// is the dark centre. Flown under a bright sky.
constexpr DrogueGeometry banded() {
  DrogueGeometry g;
  g.outer_diameter_m = 0.66;
  g.centre_diameter_m = 0.104;
  g.throat_diameter_m = 0.104;
  g.collar_width_m = 0.038;
  g.rim_width_m = 0.030;
  g.seam_width_m = 0.0;
  g.panels = 18;
  g.strut_width_m = 0.012;
  g.rim_marks = 6;
  g.rim_mark_width_m = 0.05;
  g.throat_grey = 14.0F;
  g.coupling_grey = 14.0F;
  g.collar_grey = 215.0F;
  g.panel_light_grey = 118.0F;
  g.panel_dark_grey = 96.0F;
  g.strut_grey = 60.0F;
  g.rim_grey = 232.0F;
  g.rim_mark_grey = 45.0F;
  return g;
}

// No band: the canopy's own edge is the outer edge; a large dark centre
// straight on the canopy; flat shading.
constexpr DrogueGeometry plain() {
  DrogueGeometry g;
  g.outer_diameter_m = 0.60;
  g.centre_diameter_m = 0.21;
  g.throat_diameter_m = 0.10;
  g.collar_width_m = 0.0;
  g.rim_width_m = 0.0;
  g.seam_width_m = 0.0;
  g.panels = 8;
  g.strut_width_m = 0.014;
  g.throat_grey = 10.0F;
  g.coupling_grey = 30.0F;
  g.panel_light_grey = 150.0F;
  g.panel_dark_grey = 128.0F;
  g.strut_grey = 88.0F;
  g.cone_inner = 1.0F;
  g.cone_gain = 0.0F;
  g.top_light = 0.0F;
  return g;
}

// A dark band with bright marks around a light, strongly shaded canopy of
// 24 ribs; a small dark centre without a collar.
constexpr DrogueGeometry dark_band() {
  DrogueGeometry g;
  g.outer_diameter_m = 0.64;
  g.centre_diameter_m = 0.085;
  g.throat_diameter_m = 0.085;
  g.collar_width_m = 0.0;
  g.rim_width_m = 0.040;
  g.seam_width_m = 0.0;
  g.panels = 24;
  g.strut_width_m = 0.008;
  g.rim_marks = 6;
  g.rim_mark_width_m = 0.06;
  g.throat_grey = 24.0F;
  g.coupling_grey = 24.0F;
  g.panel_light_grey = 205.0F;
  g.panel_dark_grey = 185.0F;
  g.strut_grey = 100.0F;
  g.rim_grey = 48.0F;
  g.rim_mark_grey = 225.0F;
  g.cone_inner = 0.55F;
  g.cone_gain = 0.55F;
  g.top_light = 0.12F;
  return g;
}

constexpr DrogueDesign kDesigns[] = {
    {"standard",
     "0.61 m, 16 ribs, bright rim band, dark centre 0.20 m inside a metal collar (every "
     "scenario before the designs)",
     DrogueGeometry{}, SkyTone::Normal},
    {"banded",
     "0.66 m, 18 ribs, bright 3 cm band with 6 dark marks, dark canopy, metal ring around a "
     "0.104 m throat (issue 17)",
     banded(), SkyTone::Bright},
    {"plain", "0.60 m, 8 ribs, no band, dark centre 0.21 m (ratio 0.35), flat shading", plain(),
     SkyTone::Normal},
    {"dark-band",
     "0.64 m, 24 ribs, dark 4 cm band with 6 bright marks, light strongly shaded canopy, dark "
     "centre 0.085 m (ratio 0.13)",
     dark_band(), SkyTone::Normal},
};

}  // namespace

void check_geometry(const DrogueGeometry& g) {
  const double r4 = g.outer_radius();
  if (!(r4 > 0.0) || r4 > 5.0)
    refuse("outer_diameter_m", g.outer_diameter_m, "must be in (0, 10] m");
  if (!(g.throat_diameter_m > 0.0) || g.throat_diameter_m > g.centre_diameter_m) {
    refuse("throat_diameter_m", g.throat_diameter_m, "must be in (0, centre_diameter_m]");
  }
  if (!(g.collar_width_m >= 0.0)) refuse("collar_width_m", g.collar_width_m, "must be >= 0");
  if (!(g.rim_width_m >= 0.0)) refuse("rim_width_m", g.rim_width_m, "must be >= 0");
  if (!(g.collar_outer_radius() < g.band_inner_radius())) {
    refuse("centre_diameter_m", g.centre_diameter_m,
           "the centre, collar and rim band leave no canopy inside the outer diameter");
  }
  if (g.panels < 4 || g.panels > 64 || g.panels % 2 != 0) {
    refuse("panels", g.panels, "must be even (light and dark panels alternate), 4..64");
  }
  if (!(g.strut_width_m >= 0.0)) refuse("strut_width_m", g.strut_width_m, "must be >= 0");
  if (!(g.seam_width_m >= 0.0)) refuse("seam_width_m", g.seam_width_m, "must be >= 0");
  if (g.seam_width_m > 0.0 && !(g.seam_radius_m - 0.5 * g.seam_width_m > g.collar_outer_radius() &&
                                g.seam_radius_m + 0.5 * g.seam_width_m < g.band_inner_radius())) {
    refuse("seam_radius_m", g.seam_radius_m, "the seam must lie inside the canopy");
  }
  if (g.rim_marks < 0 || g.rim_marks > 64) refuse("rim_marks", g.rim_marks, "must be 0..64");
  if (g.rim_marks > 0 && !g.has_band()) refuse("rim_marks", g.rim_marks, "marks need a rim band");
  if (g.rim_marks > 0 && !(g.rim_mark_width_m > 0.0 &&
                           g.rim_marks * g.rim_mark_width_m < 2.0 * M_PI * g.band_inner_radius())) {
    refuse("rim_mark_width_m", g.rim_mark_width_m, "marks must not overlap (> 0, fit the band)");
  }
  const struct {
    const char* field;
    float v;
  } greys[] = {{"throat_grey", g.throat_grey},
               {"coupling_grey", g.coupling_grey},
               {"collar_grey", g.collar_grey},
               {"panel_light_grey", g.panel_light_grey},
               {"panel_dark_grey", g.panel_dark_grey},
               {"strut_grey", g.strut_grey},
               {"seam_grey", g.seam_grey},
               {"rim_grey", g.rim_grey},
               {"rim_mark_grey", g.rim_mark_grey}};
  for (const auto& grey : greys) {
    if (!(grey.v >= 0.0F && grey.v <= 255.0F)) refuse(grey.field, grey.v, "must be in [0, 255]");
  }
  if (!(g.throat_grey < 40.0F))
    refuse("throat_grey", g.throat_grey, "the dark centre must be < 40");
  if (!(g.coupling_grey < 40.0F)) {
    refuse("coupling_grey", g.coupling_grey, "the dark centre must be < 40");
  }
  // Clipping would break the angle-averaged profile of the drogue model.
  const float lo = g.cone_inner + std::min(0.0F, g.cone_gain);
  const float hi = (g.cone_inner + std::max(0.0F, g.cone_gain)) * (1.0F + std::fabs(g.top_light));
  if (!(lo > 0.0F) || !(std::fabs(g.top_light) < 1.0F)) {
    refuse("cone_inner", g.cone_inner, "the canopy shading must stay positive");
  }
  if (std::max(g.panel_light_grey, g.panel_dark_grey) * hi > 255.0F) {
    refuse("panel_light_grey", g.panel_light_grey, "the shaded canopy would clip at 255");
  }
}

DrogueDesignTable drogue_designs() noexcept {
  return {kDesigns, sizeof kDesigns / sizeof kDesigns[0]};
}

const DrogueDesign& find_design(const std::string& name) {
  std::string names;
  for (const DrogueDesign& d : drogue_designs()) {
    if (name == d.name) return d;
    names += names.empty() ? "" : ", ";
    names += d.name;
  }
  throw std::invalid_argument("unknown design '" + name + "' (" + names + ")");
}

}  // namespace aarvis::sim
