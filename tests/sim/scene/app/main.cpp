// aarvis-sim: writes a refuelling scenario directory (frames, truth, probe
// mask, calibration, drogue model, detector templates). See docs/simulator.md.
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "aarvis/imaging/image.hpp"
#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"

namespace {

void usage(std::FILE* f) {
  (void)std::fprintf(
      f,
      "usage: aarvis-sim <scenario> --out DIR [--seed N] [--rate 60|30] [--duration S]\n"
      "                  [--size WxH] [--background sky|tanker|hangar|flat] [--ideal]\n"
      "                  [--noise K] [--exposure K] [--design NAME] [--sky normal|bright|dark]\n"
      "                  [--k1 K]\n"
      "       aarvis-sim --list\n"
      "  --out DIR   a new or empty folder, or one aarvis-sim wrote before (its files are\n"
      "              replaced; anything else there is refused, never deleted)\n"
      "  --seed N    0 .. 18446744073709551615 (default 1)\n"
      "  --rate R    frames per second, 60 (default: the board camera's rate) or 30\n"
      "  --duration S  (0, 3600] s (default: the scenario's own length)\n"
      "  --size WxH  64x48 .. 1280x1024 (default 640x480)\n"
      "  --ideal     no camera effects (noise, blur, vignetting, exposure changes)\n"
      "  --noise K   sensor noise times K (0..10, default 1)\n"
      "  --exposure K  every exposure gain times K (0..4, default 1)\n"
      "  --design NAME the drogue (--list shows them; default standard)\n"
      "  --sky T     background tone: normal, bright or dark (default: the design's own)\n"
      "  --k1 K      lens radial distortion, -0.4 .. 0.1 (default -0.05)\n");
}

void list() {
  std::printf("scenarios:\n");
  for (const aarvis::sim::ScenarioInfo& s : aarvis::sim::scenario_list()) {
    std::printf("  %-10s %s\n", s.name.c_str(), s.description.c_str());
  }
  std::printf(
      "designs (--design; outer and dark-centre diameters for pose.drogue_diameter_m and\n"
      "pose.centre_diameter_m):\n");
  for (const aarvis::sim::DrogueDesign& d : aarvis::sim::drogue_designs()) {
    std::printf("  %-10s %.3f m / %.3f m, sky %s: %s\n", d.name, d.geometry.outer_diameter_m,
                d.geometry.centre_diameter_m, aarvis::sim::to_string(d.natural_sky), d.description);
  }
}

// "WxH" with decimal integers (range-checked by the caller).
bool parse_size(const std::string& v, int& w, int& h) {
  const std::size_t x = v.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= v.size()) return false;
  const std::string ws = v.substr(0, x);
  const std::string hs = v.substr(x + 1);
  const auto digits = [](const std::string& s) {
    return s.size() <= 5 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(ws) || !digits(hs)) return false;
  w = std::stoi(ws);
  h = std::stoi(hs);
  return true;
}

// A finite decimal number in [lo, hi] ((lo, hi] when lo_open), or an
// invalid_argument naming the option, the value and the range.
double parse_number(const std::string& opt, const std::string& v, double lo, double hi,
                    bool lo_open, const char* unit) {
  char range[96];
  (void)std::snprintf(range, sizeof range, "%c%g, %g]%s%s", lo_open ? '(' : '[', lo, hi,
                      unit[0] != '\0' ? " " : "", unit);
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() ||
      v.find_first_not_of("0123456789+-.eE") != std::string::npos) {
    throw std::invalid_argument(opt + ": not a decimal number: '" + v + "' (range " + range + ")");
  }
  if (errno == ERANGE || !std::isfinite(d) || d < lo || d > hi || (lo_open && d <= lo)) {
    throw std::invalid_argument(opt + ": '" + v + "' is out of range " + range);
  }
  return d;
}

// A decimal integer 0 .. 2^64 - 1.
std::uint64_t parse_seed(const std::string& v) {
  const char* range = "0 .. 18446744073709551615";
  if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos) {
    throw std::invalid_argument("--seed: not a non-negative integer: '" + v + "' (range " +
                                range + ")");
  }
  errno = 0;
  const unsigned long long s = std::strtoull(v.c_str(), nullptr, 10);
  if (errno == ERANGE) {
    throw std::invalid_argument("--seed: '" + v + "' is out of range " + range);
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace aarvis::sim;
  try {
    std::string name;
    std::string out;
    Options opt;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
        return argv[++i];
      };
      if (a == "--list") {
        list();
        return 0;
      }
      if (a == "-h" || a == "--help") {
        usage(stdout);
        return 0;
      }
      if (a == "--out") {
        out = value();
      } else if (a == "--seed") {
        opt.seed = parse_seed(value());
      } else if (a == "--rate") {
        const std::string v = value();
        bool ok = true;
        try {
          opt.rate_hz = parse_number(a, v, 30.0, 60.0, false, "Hz");
        } catch (const std::invalid_argument&) {
          ok = false;
        }
        if (!ok || (opt.rate_hz != 30.0 && opt.rate_hz != 60.0)) {
          throw std::invalid_argument("--rate: '" + v + "': must be 60 or 30 (frames per second)");
        }
      } else if (a == "--duration") {
        // Scenario::make's bound: a scenario lasts at most an hour.
        opt.duration_s = parse_number(a, value(), 0.0, 3600.0, true, "s");
      } else if (a == "--size") {
        const std::string v = value();
        if (!parse_size(v, opt.width, opt.height) || opt.width < 64 || opt.height < 48 ||
            opt.width > aarvis::imaging::kMaxFrameWidth ||
            opt.height > aarvis::imaging::kMaxFrameHeight) {
          throw std::invalid_argument("--size: '" + v + "': expected WxH from 64x48 to " +
                                      std::to_string(aarvis::imaging::kMaxFrameWidth) + "x" +
                                      std::to_string(aarvis::imaging::kMaxFrameHeight));
        }
      } else if (a == "--background") {
        opt.background = parse_background(value());
      } else if (a == "--ideal") {
        opt.camera_effects = false;
      } else if (a == "--noise") {
        opt.noise_scale = parse_number(a, value(), 0.0, 10.0, false, "");
      } else if (a == "--exposure") {
        opt.exposure_scale = parse_number(a, value(), 0.0, 4.0, true, "");
      } else if (a == "--design") {
        opt.design = value();
        try {
          (void)find_design(opt.design);
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument("--design: " + std::string(e.what()));
        }
      } else if (a == "--sky") {
        const std::string v = value();
        try {
          opt.sky = parse_sky(v);
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument("--sky: " + std::string(e.what()));
        }
      } else if (a == "--k1") {
        opt.k1 = parse_number(a, value(), -0.4, 0.1, false, "");
      } else if (!a.empty() && a[0] == '-') {
        throw std::invalid_argument("unknown option " + a);
      } else if (name.empty()) {
        name = a;
      } else {
        std::string msg = "more than one scenario given ('";
        msg += name;
        msg += "', '";
        msg += a;
        msg += "')";
        throw std::invalid_argument(msg);
      }
    }
    if (name.empty()) throw std::invalid_argument("no scenario given (--list shows them)");
    if (out.empty()) throw std::invalid_argument("--out DIR is required");

    // Before the scenario is built (seconds for an approach): a folder it
    // may not write into is refused at once.
    check_output_directory(out);
    std::unique_ptr<Scenario> sc = Scenario::make(name, opt);
    std::printf("aarvis-sim: %s: %s\n", sc->name().c_str(), sc->description().c_str());
    std::printf("aarvis-sim: %d frames at %.0f Hz (%.1f s), %dx%d, background %s (%s), seed %llu\n",
                sc->frame_count(), sc->rate_hz(), sc->frame_count() / sc->rate_hz(), sc->width(),
                sc->height(), to_string(sc->background()), to_string(sc->sky()),
                static_cast<unsigned long long>(opt.seed));
    const DrogueGeometry& g = sc->renderer().setup().drogue;
    std::printf("aarvis-sim: drogue %s: %.3f m, dark centre %.3f m; lens k1 %g\n",
                sc->design().name, g.outer_diameter_m, g.centre_diameter_m, sc->intrinsics().k1);
    int last_pct = -1;
    const WriteSummary s = write_scenario(*sc, out, [&](int done, int total) {
      const int pct = done * 100 / total;
      if (pct / 10 != last_pct / 10 || done == total) {
        (void)std::fprintf(stderr, "\raarvis-sim: rendering %d/%d (%d%%)", done, total, pct);
        if (done == total) (void)std::fprintf(stderr, "\n");
        last_pct = pct;
      }
    });
    if (s.replaced_files > 0) {
      std::printf("aarvis-sim: replaced the %d files of the earlier aarvis-sim run in %s/\n",
                  s.replaced_files, s.directory.c_str());
    }
    std::printf("aarvis-sim: wrote %s/\n", s.directory.c_str());
    std::printf("  frames/000000.pgm .. %06d.pgm  %d frames (render %.1f frames/s)\n", s.frames - 1,
                s.frames, s.render_seconds > 0 ? s.frames / s.render_seconds : 0.0);
    std::printf("  truth.csv                      ground truth per frame\n");
    if (sc->approach() != nullptr) {
      std::printf("  approach.csv                   receiver flight (contact at %.1f s)\n",
                  sc->approach()->contact_time_s);
    }
    std::printf("  probe_mask.pgm                 probe pixels (nonzero)\n");
    std::printf("  calib.yaml                     camera intrinsics (OpenCV format)\n");
    std::printf("  drogue_model.toml              the drogue's concentric edges\n");
    std::printf("  templates/t00..t%02d.pgm        %d detector templates (+ index.csv)\n",
                s.templates - 1, s.templates);
    std::printf("  scenario.txt                   description\n");
    return 0;
  } catch (const std::invalid_argument& e) {
    (void)std::fprintf(stderr, "aarvis-sim: %s\n", e.what());
    usage(stderr);
    return 2;
  } catch (const std::exception& e) {
    (void)std::fprintf(stderr, "aarvis-sim: error: %s\n", e.what());
    return 1;
  }
}
