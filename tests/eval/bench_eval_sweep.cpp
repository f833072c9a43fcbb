// bench_eval_sweep: the robustness sweep (a benchmark, not a gate).
//
// Plays the light and moderate approaches through the flight firmware (replay
// core, homography pose, board configuration) across seeds, backgrounds,
// sensor-noise levels and exposure scales, and prints the distribution of
// RMSE per axis, losses and recovery times, and how often each approach gate
// (docs/evaluation.md) holds. Output: one RUN line per run, then markdown tables.
//
//   bench_eval_sweep [--seeds N] [--variation-seeds M] [--only light|moderate]
//                    [--designs all|none|NAME,NAME] [--scratch DIR] [--keep]
//
// --designs (default all): the simulator's other drogue designs (issue 17)
// are swept over the same N seeds, each on its natural sky with the board
// file's diameters set to the design's; the sky and lens variations run
// on standard and banded.
//
// Scenario directories are written under --scratch (default /dev/shm if it
// exists, else the current directory) and removed after each run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "eval_support.hpp"

using namespace aarvis;

namespace {

struct Variation {
  std::string label;
  sim::Options options;
};

struct Case {
  std::string approach;
  std::string variation;
  eval::EvalRun run;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

struct PaperFigures {
  double cm[3];
};

PaperFigures paper(const std::string& approach) {
  return approach == "light" ? PaperFigures{{5.5, 1.3, 1.6}} : PaperFigures{{8.6, 5.7, 6.1}};
}

void print_tables(const std::vector<Case>& cases) {
  // Group by approach + variation.
  std::map<std::string, std::vector<const Case*>> groups;
  std::vector<std::string> order;
  for (const Case& c : cases) {
    const std::string key = c.approach + "|" + c.variation;
    if (groups.find(key) == groups.end()) order.push_back(key);
    groups[key].push_back(&c);
  }
  std::printf("\n### RMSE per axis (cm): median / p90 / max\n\n");
  std::printf("| approach | variation | runs | x | y | z | paper (x / y / z) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const std::string& key : order) {
    const std::vector<const Case*>& g = groups[key];
    std::vector<double> ax[3];
    for (const Case* c : g) {
      for (int a = 0; a < 3; ++a) ax[a].push_back(100.0 * c->run.summary.rmse_m[a]);
    }
    const PaperFigures p = paper(g.front()->approach);
    std::printf("| %s | %s | %zu |", g.front()->approach.c_str(), g.front()->variation.c_str(),
                g.size());
    for (const auto& a : ax) {
      std::printf(" %.2f / %.2f / %.2f |", quantile(a, 0.5), quantile(a, 0.9),
                  quantile(a, 1.0));
    }
    std::printf(" %.1f / %.1f / %.1f |\n", p.cm[0], p.cm[1], p.cm[2]);
  }
  std::printf("\n### Losses and recovery: median / p90 / max\n\n");
  std::printf(
      "| approach | variation | track losses | frames lost in view (unexcused) | "
      "worst recovery (frames) | max error while valid (cm) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const std::string& key : order) {
    const std::vector<const Case*>& g = groups[key];
    std::vector<double> tl, lu, rec, err;
    for (const Case* c : g) {
      tl.push_back(c->run.track_losses);
      lu.push_back(c->run.lost_unexcused);
      rec.push_back(c->run.max_recovery_frames);
      err.push_back(100.0 * c->run.max_error_m);
    }
    auto trio = [](const std::vector<double>& v, const char* f) {
      char b[96];
      char fmt3[64];
      (void)std::snprintf(fmt3, sizeof fmt3, "%s / %s / %s", f, f, f);
      (void)std::snprintf(b, sizeof b, fmt3, quantile(v, 0.5), quantile(v, 0.9),
                          quantile(v, 1.0));
      return std::string(b);
    };
    std::printf("| %s | %s | %s | %s | %s | %s |\n", g.front()->approach.c_str(),
                g.front()->variation.c_str(), trio(tl, "%.0f").c_str(), trio(lu, "%.0f").c_str(),
                trio(rec, "%.0f").c_str(), trio(err, "%.1f").c_str());
  }
  std::printf("\n### How often each approach gate holds (runs passing / runs)\n\n");
  std::printf(
      "| approach | variation | RMSE x | RMSE y | RMSE z | lost only out of view | "
      "recovery <= 10 frames | no wrong valid | range bias <= 0.5 %% | all |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& key : order) {
    const std::vector<const Case*>& g = groups[key];
    const PaperFigures p = paper(g.front()->approach);
    int n[8] = {};
    for (const Case* c : g) {
      bool all = true;
      for (int a = 0; a < 3; ++a) {
        const bool ok = 100.0 * c->run.summary.rmse_m[a] <= p.cm[a];
        n[a] += ok ? 1 : 0;
        all = all && ok;
      }
      const bool lost = c->run.lost_unexcused == 0;
      const bool rec = c->run.max_recovery_frames <= 10;
      const bool wrong = c->run.wrong_valid == 0;
      const bool bias = std::fabs(c->run.range_bias) <= 0.005 && c->run.range_bias_samples > 0;
      n[3] += lost ? 1 : 0;
      n[4] += rec ? 1 : 0;
      n[5] += wrong ? 1 : 0;
      n[6] += bias ? 1 : 0;
      n[7] += (all && lost && rec && wrong && bias) ? 1 : 0;
    }
    std::printf("| %s | %s |", g.front()->approach.c_str(), g.front()->variation.c_str());
    for (const int k : n) std::printf(" %d / %zu |", k, g.size());
    std::printf("\n");
  }
  // Integrity (docs/integrity.md): the issue asks 0 hazardously misleading
  // frames in every run, availability >= 98 % (light) / 95 % (moderate); the
  // output (DROGUE_POS, what the FC steers on) first, the raw measurements
  // (DROGUE_RAW) after.
  std::printf("\n### Integrity (per run: sum over the runs / worst run; availability "
              "median / min)\n\n");
  std::printf(
      "| approach | variation | runs | DROGUE_POS hazardously misleading (> 25 cm, valid) | "
      "DROGUE_POS misleading (> PL, valid) | DROGUE_POS availability %% | raw hazardously "
      "misleading | raw misleading | raw availability %% | raw found but not valid | raw PL x "
      "median cm (median run) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& key : order) {
    const std::vector<const Case*>& g = groups[key];
    int hmi = 0;
    int hmi_max = 0;
    int mis = 0;
    int mis_max = 0;
    int over = 0;
    std::vector<double> avail;
    std::vector<double> plx;
    unsigned out_hmi = 0;
    unsigned out_hmi_max = 0;
    unsigned out_mis = 0;
    unsigned out_mis_max = 0;
    std::vector<double> out_avail;
    for (const Case* c : g) {
      const replay::IntegrityCounts& o = c->run.summary.output;
      out_hmi += o.hazardous;
      out_hmi_max = std::max(out_hmi_max, o.hazardous);
      out_mis += o.misleading;
      out_mis_max = std::max(out_mis_max, o.misleading);
      out_avail.push_back(100.0 * o.availability());
      hmi += c->run.wrong_valid;
      hmi_max = std::max(hmi_max, c->run.wrong_valid);
      mis += c->run.misleading;
      mis_max = std::max(mis_max, c->run.misleading);
      over += c->run.over_alert;
      avail.push_back(100.0 * c->run.availability());
      plx.push_back(100.0 * c->run.pl_x_median_m);
    }
    std::printf(
        "| %s | %s | %zu | %u / %u | %u / %u | %.1f / %.1f | %d / %d | %d / %d | %.1f / %.1f "
        "| %d | %.1f |\n",
        g.front()->approach.c_str(), g.front()->variation.c_str(), g.size(), out_hmi, out_hmi_max,
        out_mis, out_mis_max, quantile(out_avail, 0.5), quantile(out_avail, 0.0), hmi, hmi_max,
        mis, mis_max, quantile(avail, 0.5), quantile(avail, 0.0), over, quantile(plx, 0.5));
  }
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 20;
  int variation_seeds = 2;
  std::string only;
  std::string designs = "all";
  std::string scratch = std::filesystem::exists("/dev/shm") ? "/dev/shm" : ".";
  bool keep = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_eval_sweep: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seeds") {
      seeds = std::atoi(value().c_str());
    } else if (a == "--variation-seeds") {
      variation_seeds = std::atoi(value().c_str());
    } else if (a == "--only") {
      only = value();
    } else if (a == "--designs") {
      designs = value();
    } else if (a == "--scratch") {
      scratch = value();
    } else if (a == "--keep") {
      keep = true;
    } else {
      std::fprintf(stderr,
                   "usage: bench_eval_sweep [--seeds N] [--variation-seeds M] "
                   "[--only light|moderate] [--designs all|none|NAME,NAME] [--scratch DIR] "
                   "[--keep]\n");
      return 2;
    }
  }
  const std::string root =
      scratch + "/aarvis-eval-sweep-" + std::to_string(static_cast<long>(::getpid()));
  std::filesystem::create_directories(root);

  std::vector<Variation> vars;
  for (int s = 1; s <= seeds; ++s) {
    Variation v{"seeds (tanker, noise 1, exposure 1)", {}};
    v.options.seed = static_cast<std::uint64_t>(s);
    vars.push_back(v);
  }
  for (int s = 1; s <= variation_seeds; ++s) {
    const auto seed = static_cast<std::uint64_t>(100 + s);
    for (const auto& [label, bg] :
         {std::pair<const char*, sim::BackgroundKind>{"background sky", sim::BackgroundKind::Sky},
          {"background hangar", sim::BackgroundKind::Hangar},
          {"background flat", sim::BackgroundKind::Flat}}) {
      Variation v{label, {}};
      v.options.seed = seed;
      v.options.background = bg;
      vars.push_back(v);
    }
    for (const double k : {0.5, 2.0, 3.0}) {
      Variation v{"noise x" + eval::fmt("%g", k), {}};
      v.options.seed = seed;
      v.options.noise_scale = k;
      vars.push_back(v);
    }
    for (const double k : {0.7, 1.3}) {
      Variation v{"exposure x" + eval::fmt("%g", k), {}};
      v.options.seed = seed;
      v.options.exposure_scale = k;
      vars.push_back(v);
    }
  }
  // Designs other than standard: their seeds, then sky and lens variations.
  std::vector<std::string> other;
  if (designs == "all") {
    for (const sim::DrogueDesign& d : sim::drogue_designs()) {
      if (std::string(d.name) != "standard") other.push_back(d.name);  // by text, not pointer
    }
  } else if (designs != "none") {
    std::string cur;
    for (const char ch : designs + ",") {
      if (ch != ',') {
        cur.push_back(ch);
        continue;
      }
      try {
        (void)sim::find_design(cur);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_eval_sweep: --designs: %s\n", e.what());
        return 2;
      }
      other.push_back(cur);
      cur.clear();
    }
  }
  for (const std::string& d : other) {
    for (int s = 1; s <= seeds; ++s) {
      Variation v{"design " + d + " (seeds)", {}};
      v.options.seed = static_cast<std::uint64_t>(s);
      v.options.design = d;
      vars.push_back(v);
    }
  }
  for (int s = 1; s <= variation_seeds; ++s) {
    const auto seed = static_cast<std::uint64_t>(100 + s);
    for (const std::string d : {"standard", "banded"}) {
      if (d != "standard" && std::find(other.begin(), other.end(), d) == other.end()) continue;
      for (const auto& [label, sky] :
           {std::pair<const char*, sim::SkyTone>{"sky bright", sim::SkyTone::Bright},
            {"sky dark", sim::SkyTone::Dark}}) {
        Variation v{d + ", " + label, {}};
        v.options.seed = seed;
        v.options.design = d;
        v.options.sky = sky;
        vars.push_back(v);
      }
      for (const double k1 : {0.0, -0.3}) {
        Variation v{d + ", lens k1 " + eval::fmt("%g", k1), {}};
        v.options.seed = seed;
        v.options.design = d;
        v.options.k1 = k1;
        vars.push_back(v);
      }
    }
  }
  std::vector<std::string> approaches;
  if (only.empty() || only == "light") approaches.emplace_back("light");
  if (only.empty() || only == "moderate") approaches.emplace_back("moderate");

  std::vector<Case> cases;
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::string& ap : approaches) {
    for (Variation v : vars) {
      v.options.rate_hz = 60.0;
      Case c{ap, v.label, {}};
      try {
        c.run = eval::evaluate(root, AARVIS_SOURCE_DIR, ap, v.options, "homography");
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_eval_sweep: %s seed %llu: %s\n", ap.c_str(),
                     static_cast<unsigned long long>(v.options.seed), e.what());
        return 1;
      }
      std::printf("%s|%s\n", eval::format_run(c.run).c_str(), v.label.c_str());
      (void)std::fflush(stdout);
      if (!keep) {
        std::error_code ec;
        for (const auto& e : std::filesystem::directory_iterator(root, ec)) {
          if (e.is_directory()) std::filesystem::remove_all(e.path(), ec);
        }
      }
      c.run.rows.clear();  // keep the figures, not the per-frame rows
      c.run.truth.clear();
      cases.push_back(std::move(c));
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  print_tables(cases);
  std::printf("\n%zu runs in %.0f s wall.\n", cases.size(), wall);
  if (!keep) {
    std::error_code ec;
    std::filesystem::remove_all(root, ec);
  }
  return 0;
}
