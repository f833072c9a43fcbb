// aarvis-template model: the drogue model measured from a template bank
// (docs/drogue-model.md), printed, drawn and written as a model file.
#include "model_command.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "aarvis/config/config.hpp"
#include "aarvis/config/drogue_model_file.hpp"
#include "aarvis/detector/drogue_model.hpp"
#include "aarvis/io/template_bank.hpp"
#include "aarvis/png/png_writer.hpp"

namespace {

using aarvis::detector::EdgePolarity;

// A finite decimal number in [lo, hi], or false.
bool parse_metres(const char* s, double lo, double hi, double& v) {
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s, &end);
  return end != s && *end == '\0' && errno == 0 && std::isfinite(v) && v >= lo && v <= hi;
}

const char* sign(EdgePolarity p) { return p == EdgePolarity::BrighterOutward ? "+" : "-"; }

// The largest template with the model's circles: cyan the outer edge, green
// brighter-outward, yellow darker-outward edges.
void draw(const aarvis::io::TemplateBank& bank, int index, float outer_px,
          const aarvis::detector::DrogueModel& m, const std::string& path) {
  const aarvis::imaging::ConstImageU8 img = bank.image(index);
  std::string packed(static_cast<std::size_t>(img.width() * img.height()), '\0');
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      packed[static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width()) +
             static_cast<std::size_t>(x)] = static_cast<char>(img.at(x, y));
    }
  }
  aarvis::replay::Overlay o(reinterpret_cast<const std::uint8_t*>(packed.data()), img.width(),
                            img.height());
  const double cx = 0.5 * (img.width() - 1);
  const double cy = 0.5 * (img.height() - 1);
  const auto circle = [&](double r, aarvis::replay::Colour c) {
    const int n = std::max(64, static_cast<int>(8.0 * r));
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * M_PI * k / n;
      const int x = static_cast<int>(std::lround(cx + r * std::cos(a)));
      const int y = static_cast<int>(std::lround(cy + r * std::sin(a)));
      if (x >= 0 && y >= 0 && x < img.width() && y < img.height()) o.set(x, y, c);
    }
  };
  circle(outer_px, aarvis::replay::Colour::Cyan);
  for (int i = 0; i < m.inner_count; ++i) {
    circle(m.inner[i].fraction * outer_px, m.inner[i].polarity == EdgePolarity::BrighterOutward
                                               ? aarvis::replay::Colour::Green
                                               : aarvis::replay::Colour::Yellow);
  }
  o.write_png(path);
}

}  // namespace

int model_command(int argc, char** argv) {
  // aarvis-template model DIR DIAMETER_M CENTRE_M [OUT.toml [OUT.png]]
  if (argc < 5 || argc > 7) return -1;
  double diameter = 0.0;
  double centre = 0.0;
  if (!parse_metres(argv[3], 0.1, 5.0, diameter)) {
    (void)std::fprintf(stderr, "aarvis-template: model: DIAMETER_M '%s' must be a number in "
                               "[0.1, 5] m (the drogue's outer diameter)\n", argv[3]);
    return 2;
  }
  if (!parse_metres(argv[4], 1e-3, diameter, centre) || !(centre < diameter)) {
    (void)std::fprintf(stderr, "aarvis-template: model: CENTRE_M '%s' must be a number in "
                               "(0, DIAMETER_M) m (the dark centre's diameter)\n", argv[4]);
    return 2;
  }
  auto bank = std::make_unique<aarvis::io::TemplateBank>();
  aarvis::io::ErrorText err;
  if (aarvis::io::load_template_bank(argv[2], *bank, err) != aarvis::io::BankStatus::Ok) {
    (void)std::fprintf(stderr, "aarvis-template: %s\n", err.c_str());
    return 1;
  }
  auto builder = std::make_unique<aarvis::detector::ModelBuilder>();
  int largest = 0;
  for (int i = 0; i < bank->count(); ++i) {
    (void)builder->add_template(bank->image(i));
    if (bank->image(i).width() > bank->image(largest).width()) largest = i;
    const aarvis::detector::TemplateEdges& e = builder->edges_of(i);
    std::printf("%-24s %3dx%-3d ", bank->name(i), bank->image(i).width(),
                bank->image(i).height());
    if (!e.usable) {
      std::printf("too small to measure (radius < %d px)\n",
                  aarvis::detector::kMinModelTemplateRadius);
      continue;
    }
    std::printf("outer edge r = %.1f px; edges:", static_cast<double>(e.outer_px));
    for (int k = 0; k < e.count; ++k) {
      std::printf(" %.3f%s", static_cast<double>(e.edges[k].fraction), sign(e.edges[k].polarity));
    }
    std::printf("\n");
  }
  const aarvis::detector::DrogueModel m = builder->build();
  std::printf("model: %d inner edge(s) seen on at least half of %d usable templates:\n",
              m.inner_count, builder->usable_templates());
  aarvis::config::DrogueModelFile f;
  f.outer_diameter_m = diameter;
  f.centre_diameter_m = centre;
  f.edge_count = m.inner_count;
  bool centre_seen = false;
  for (int i = 0; i < m.inner_count; ++i) {
    f.edge_radius_m[i] = static_cast<double>(m.inner[i].fraction) * 0.5 * diameter;
    f.edge_polarity[i] = m.inner[i].polarity == EdgePolarity::BrighterOutward
                             ? aarvis::config::EdgeStep::BrighterOutward
                             : aarvis::config::EdgeStep::DarkerOutward;
    const bool is_centre = std::fabs(f.edge_radius_m[i] / (0.5 * centre) - 1.0) < 0.05 &&
                           m.inner[i].polarity == EdgePolarity::BrighterOutward;
    centre_seen = centre_seen || is_centre;
    std::printf("  r = %.4f m (%.3f of the outer radius), %s%s\n", f.edge_radius_m[i],
                static_cast<double>(m.inner[i].fraction),
                aarvis::config::to_string(f.edge_polarity[i]),
                is_centre ? "  <- the dark centre's edge" : "");
  }
  (void)std::snprintf(f.source, sizeof f.source, "aarvis-template model (%d of %d templates)",
                      builder->usable_templates(), bank->count());
  if (!centre_seen) {
    std::printf("note: no brighter-outward edge at the dark centre's radius %.4f m: check "
                "CENTRE_M, or the centre is not the darkest disc of the drogue\n",
                0.5 * centre);
  }
  if (builder->usable_templates() < 2) {
    (void)std::fprintf(stderr, "aarvis-template: model: %d template(s) with a radius of %d px or "
                               "more: at least 2 are needed\n",
                       builder->usable_templates(), aarvis::detector::kMinModelTemplateRadius);
    return 1;
  }
  if (argc >= 6) {
    if (!aarvis::config::write_drogue_model(argv[5], f, err)) {
      (void)std::fprintf(stderr, "aarvis-template: %s\n", err.c_str());
      return 1;
    }
    std::printf("wrote %s\n", argv[5]);
  }
  if (argc == 7) {
    const aarvis::detector::TemplateEdges& e = builder->edges_of(largest);
    try {
      const float half_side = 0.5F * static_cast<float>(bank->image(largest).width());
      draw(*bank, largest, e.usable ? e.outer_px : half_side, m, argv[6]);
    } catch (const std::exception& ex) {
      (void)std::fprintf(stderr, "aarvis-template: %s: %s\n", argv[6], ex.what());
      return 1;
    }
    std::printf("wrote %s (%s: cyan the outer edge, green brighter-outward, yellow "
                "darker-outward)\n", argv[6], bank->name(largest));
  }
  return 0;
}
