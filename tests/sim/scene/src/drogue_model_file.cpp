#include "aarvis/sim/drogue_model_file.hpp"

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "aarvis/sim/drogue_edges.hpp"

namespace aarvis::sim {

std::string drogue_model_text(const DrogueGeometry& g, const std::string& source) {
  const std::vector<DrogueEdge> edges = drogue_edges(g);
  std::string radii;
  std::string polarity;
  std::string steps;
  char buf[64];
  for (const DrogueEdge& e : edges) {
    const char* sep = radii.empty() ? "" : ", ";
    (void)std::snprintf(buf, sizeof buf, "%s%.4f", sep, e.radius_m);
    radii += buf;
    polarity += sep;
    polarity += e.brighter_outward() ? "\"brighter-outward\"" : "\"darker-outward\"";
    (void)std::snprintf(buf, sizeof buf, "%s%+.0f", sep, e.step_grey);
    steps += buf;
  }
  std::string t = "# aarvis drogue model (docs/drogue-model.md)\n";
  t += "# written by aarvis-sim from the design's geometry (exact, not measured); angle-averaged\n";
  t += "# steps at unit exposure, outside - inside, grey levels: [" + steps + "]\n";
  t += "[drogue_model]\n";
  (void)std::snprintf(buf, sizeof buf, "outer_diameter_m = %.4f\n", g.outer_diameter_m);
  t += buf;
  (void)std::snprintf(buf, sizeof buf, "centre_diameter_m = %.4f\n", g.centre_diameter_m);
  t += buf;
  t += "edge_radius_m = [" + radii + "]\n";
  t += "edge_polarity = [" + polarity + "]\n";
  t += "source = \"" + source + "\"\n";
  return t;
}

void write_drogue_model(const std::string& path, const DrogueGeometry& g,
                        const std::string& source) {
  const std::string text = drogue_model_text(g, source);
  std::ofstream f(path, std::ios::binary);
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!f) throw std::runtime_error(path + ": cannot write the drogue model");
}

}  // namespace aarvis::sim
