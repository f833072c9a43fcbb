#include "aarvis/sim/drogue_edges.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <stdexcept>

namespace aarvis::sim {
namespace {

// Share of the circle of radius r covered by n features of arc width w each
// (struts, marks): what the renderer draws where the arc distance to a
// feature's centre line is under w / 2.
double arc_share(int n, double w, double r) {
  if (n <= 0 || w <= 0.0) return 0.0;
  return std::min(1.0, n * w / (2.0 * M_PI * r));
}

}  // namespace

double mean_grey(const DrogueGeometry& g, double r) {
  if (r < g.throat_radius()) return g.throat_grey;
  if (r < g.centre_radius()) return g.coupling_grey;
  if (r < g.collar_outer_radius()) return g.collar_grey;
  const double r2 = g.collar_outer_radius();
  const double r3 = g.band_inner_radius();
  if (r < r3 || !g.has_band()) {
    if (g.seam_width_m > 0.0 && std::fabs(r - g.seam_radius_m) < 0.5 * g.seam_width_m) {
      return g.seam_grey;
    }
    const double shade = g.cone_inner + g.cone_gain * (r - r2) / (r3 - r2);
    const double panel = 0.5 * (g.panel_light_grey + g.panel_dark_grey) * shade;
    const double s = arc_share(g.panels, g.strut_width_m, r);
    return (1.0 - s) * panel + s * g.strut_grey;
  }
  const double m = arc_share(g.rim_marks, g.rim_mark_width_m, r);
  return (1.0 - m) * g.rim_grey + m * g.rim_mark_grey;
}

std::vector<DrogueEdge> drogue_edges(const DrogueGeometry& g) {
  std::vector<double> radii = {g.throat_radius(), g.centre_radius(), g.collar_outer_radius()};
  if (g.seam_width_m > 0.0) {
    radii.push_back(g.seam_radius_m - 0.5 * g.seam_width_m);
    radii.push_back(g.seam_radius_m + 0.5 * g.seam_width_m);
  }
  if (g.has_band()) radii.push_back(g.band_inner_radius());
  std::sort(radii.begin(), radii.end(), std::greater<>());
  radii.erase(std::unique(radii.begin(), radii.end()), radii.end());
  std::vector<DrogueEdge> edges;
  constexpr double kEps = 1e-9;  // m: either side of the boundary
  for (const double r : radii) {
    if (r <= kEps || r >= g.outer_radius()) continue;
    const double step = mean_grey(g, r + kEps) - mean_grey(g, r - kEps);
    if (std::fabs(step) >= kMinEdgeStepGrey) edges.push_back({r, step});
  }
  return edges;
}

config::DrogueModelFile drogue_model_file(const DrogueGeometry& g, const std::string& source) {
  const std::vector<DrogueEdge> edges = drogue_edges(g);
  config::DrogueModelFile m;
  if (edges.size() > static_cast<std::size_t>(config::kMaxModelFileEdges)) {
    throw std::invalid_argument("drogue model: " + std::to_string(edges.size()) +
                                " edges, the file holds at most " +
                                std::to_string(config::kMaxModelFileEdges));
  }
  if (source.size() >= sizeof m.source) {
    throw std::invalid_argument("drogue model: source text too long: " + source);
  }
  m.outer_diameter_m = g.outer_diameter_m;
  m.centre_diameter_m = g.centre_diameter_m;
  m.edge_count = static_cast<int>(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i) {
    m.edge_radius_m[i] = edges[i].radius_m;
    m.edge_polarity[i] = edges[i].brighter_outward() ? config::EdgeStep::BrighterOutward
                                                     : config::EdgeStep::DarkerOutward;
  }
  std::memcpy(m.source, source.c_str(), source.size() + 1);
  return m;
}

}  // namespace aarvis::sim
