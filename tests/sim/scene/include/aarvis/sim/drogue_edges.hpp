#pragma once
// The drogue's radial structure as the drogue model states it: the
// concentric edges of a DrogueGeometry, computed from the geometry (exact,
// not measured from images).
//
// mean_grey(g, r) is the grey level at radius r (m) averaged over the angle,
// face-on, at unit exposure, without anti-aliasing: the panels' light/dark
// alternation, the cone shading, the struts' and the marks' share of the
// circle at r. The top lighting averages out exactly (an even number of
// panels: the light sectors' starts are equally spaced around the circle).
// An edge is a layer boundary where this average steps by at least
// kMinEdgeStepGrey; its polarity compares the grey just outside with just
// inside. The outer edge (outer_diameter_m) is not one of them: its polarity
// depends on the sky behind the drogue.
#include <string>
#include <vector>

#include "aarvis/config/drogue_model_file.hpp"
#include "aarvis/sim/drogue_geometry.hpp"

namespace aarvis::sim {

constexpr double kMinEdgeStepGrey = 15.0;

double mean_grey(const DrogueGeometry& g, double r_m);

struct DrogueEdge {
  double radius_m = 0.0;
  double step_grey = 0.0;  // mean_grey just outside - just inside
  bool brighter_outward() const noexcept { return step_grey > 0.0; }
};

// The inner concentric edges, radius descending.
std::vector<DrogueEdge> drogue_edges(const DrogueGeometry& g);

// The drogue model file's content for g (docs/drogue-model.md), written
// with the firmware's own writer (aarvis::config::write_drogue_model) as
// drogue_model.toml of a scenario directory. Throws std::invalid_argument
// if g has more edges than the file holds or source does not fit.
config::DrogueModelFile drogue_model_file(const DrogueGeometry& g, const std::string& source);

}  // namespace aarvis::sim
