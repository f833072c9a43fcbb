// aarvis-sim: writes a refuelling scenario directory (frames, truth, probe
// mask, calibration, detector templates). See docs/simulator.md.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

#include "aarvis/sim/scenario.hpp"
#include "aarvis/sim/scenario_writer.hpp"

namespace {

void usage(std::FILE* f) {
  (void)std::fprintf(
      f,
      "usage: aarvis-sim <scenario> --out DIR [--seed N] [--rate 30|60] [--duration S]\n"
      "                  [--size WxH] [--background sky|tanker|hangar|flat] [--ideal]\n"
      "                  [--noise K] [--exposure K]\n"
      "       aarvis-sim --list\n"
      "  --ideal     no camera effects (noise, blur, vignetting, exposure changes)\n"
      "  --noise K   sensor noise times K (0..10, default 1)\n"
      "  --exposure K  every exposure gain times K (0..4, default 1)\n");
}

void list() {
  for (const aarvis::sim::ScenarioInfo& s : aarvis::sim::scenario_list()) {
    std::printf("%-10s %s\n", s.name.c_str(), s.description.c_str());
  }
}

// "WxH" with positive decimal integers.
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

double parse_number(const std::string& opt, const std::string& v) {
  std::size_t used = 0;
  double d = 0.0;
  try {
    d = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size() || v.empty())
    throw std::invalid_argument(opt + ": not a number: '" + v + "'");
  return d;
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
        const std::string v = value();
        if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos) {
          throw std::invalid_argument("--seed: not a non-negative integer: '" + v + "'");
        }
        opt.seed = std::stoull(v);
      } else if (a == "--rate") {
        opt.rate_hz = parse_number(a, value());
        if (opt.rate_hz != 30.0 && opt.rate_hz != 60.0) {
          throw std::invalid_argument("--rate: must be 30 or 60");
        }
      } else if (a == "--duration") {
        opt.duration_s = parse_number(a, value());
        if (!(opt.duration_s > 0.0)) throw std::invalid_argument("--duration: must be > 0");
      } else if (a == "--size") {
        const std::string v = value();
        if (!parse_size(v, opt.width, opt.height)) {
          throw std::invalid_argument("--size: expected WxH, got '" + v + "'");
        }
      } else if (a == "--background") {
        opt.background = parse_background(value());
      } else if (a == "--ideal") {
        opt.camera_effects = false;
      } else if (a == "--noise") {
        opt.noise_scale = parse_number(a, value());
      } else if (a == "--exposure") {
        opt.exposure_scale = parse_number(a, value());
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

    std::unique_ptr<Scenario> sc = Scenario::make(name, opt);
    std::printf("aarvis-sim: %s: %s\n", sc->name().c_str(), sc->description().c_str());
    std::printf("aarvis-sim: %d frames at %.0f Hz (%.1f s), %dx%d, background %s, seed %llu\n",
                sc->frame_count(), sc->rate_hz(), sc->frame_count() / sc->rate_hz(), sc->width(),
                sc->height(), to_string(sc->background()),
                static_cast<unsigned long long>(opt.seed));
    int last_pct = -1;
    const WriteSummary s = write_scenario(*sc, out, [&](int done, int total) {
      const int pct = done * 100 / total;
      if (pct / 10 != last_pct / 10 || done == total) {
        (void)std::fprintf(stderr, "\raarvis-sim: rendering %d/%d (%d%%)", done, total, pct);
        if (done == total) (void)std::fprintf(stderr, "\n");
        last_pct = pct;
      }
    });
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
