// sim_design_pictures: the pictures of docs/simulator.md, "Drogue designs".
// For each design, aarvis-sim's own template crop at 2.4 m (the last of the
// bank: the square the detector gets), ideal camera, sky background in the
// design's natural tone, written as DIR/design-NAME.png with the ground
// tools' PNG writer (firmware/gse/png: 252 grey levels, so a grey level may
// move by one).
//   sim_design_pictures DIR
#include <cstdio>
#include <exception>
#include <string>

#include "aarvis/png/png_writer.hpp"
#include "aarvis/sim/scenario.hpp"

int main(int argc, char** argv) {
  using namespace aarvis::sim;
  if (argc != 2) {
    (void)std::fprintf(stderr, "usage: sim_design_pictures DIR\n");
    return 2;
  }
  try {
    for (const DrogueDesign& d : drogue_designs()) {
      Options o;
      o.design = d.name;
      o.camera_effects = false;
      o.background = BackgroundKind::Sky;
      o.duration_s = 0.05;
      auto sc = Scenario::make("x-400", o);
      const TemplateCrop crop = sc->make_templates(10).back();
      const std::string path = std::string(argv[1]) + "/design-" + d.name + ".png";
      aarvis::replay::Overlay(crop.pixels.data(), crop.width, crop.height).write_png(path);
      std::printf("%s  %dx%d, %.2f m at %.1f m\n", path.c_str(), crop.width, crop.height,
                  d.geometry.outer_diameter_m, crop.range_m);
    }
  } catch (const std::exception& e) {
    (void)std::fprintf(stderr, "sim_design_pictures: %s\n", e.what());
    return 1;
  }
  return 0;
}
