#pragma once
// drogue_model.toml for a scenario directory (docs/drogue-model.md):
//
//   # aarvis drogue model (docs/drogue-model.md)
//   [drogue_model]
//   outer_diameter_m = 0.66
//   centre_diameter_m = 0.104
//   edge_radius_m = [0.3000, 0.0900, 0.0520]
//   edge_polarity = ["brighter-outward", "darker-outward", "brighter-outward"]
//   source = "aarvis-sim design banded"
//
// Local writer until the shared aarvis::drogue_model::write_model_file
// (firmware/drogue_model) is on main; then this goes and the scenario writer
// calls that one.
#include <string>

#include "aarvis/sim/drogue_geometry.hpp"

namespace aarvis::sim {

std::string drogue_model_text(const DrogueGeometry& g, const std::string& source);
// Throws std::runtime_error naming the path if it cannot be written.
void write_drogue_model(const std::string& path, const DrogueGeometry& g,
                        const std::string& source);

}  // namespace aarvis::sim
