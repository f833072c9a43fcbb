#include "eval_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "aarvis/sim/truth_table.hpp"
#include "aarvis/sim/scenario_writer.hpp"

namespace aarvis::eval {

namespace fs = std::filesystem;

std::string fmt(const char* f, double v) {
  char b[64];
  (void)std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string scratch_root(const std::string& fallback) {
  const char* e = std::getenv("AARVIS_EVAL_SCRATCH");
  std::string root = (e != nullptr && *e != '\0') ? std::string(e) : fallback;
  fs::create_directories(root);
  return root;
}

namespace {

std::string options_key(const std::string& name, const sim::Options& o) {
  std::ostringstream k;
  k << name << " seed=" << o.seed << " rate=" << o.rate_hz << " duration=" << o.duration_s
    << " size=" << o.width << "x" << o.height
    << " background=" << (o.background ? static_cast<int>(*o.background) : -1)
    << " effects=" << (o.camera_effects ? 1 : 0) << " noise=" << o.noise_scale
    << " exposure=" << o.exposure_scale << " design=" << o.design
    << " sky=" << (o.sky ? static_cast<int>(*o.sky) : -1) << " k1=" << o.k1;
  return k.str();
}

}  // namespace

std::string stage_scenario(const std::string& root, const std::string& name,
                           const sim::Options& options) {
  std::string dirname = name + "-s" + std::to_string(options.seed);
  const std::string options_k = options_key(name, options);
  // Distinct options get distinct directories (hash of the options' key).
  dirname += "-" + std::to_string(std::hash<std::string>{}(options_k) % 100000);
  std::string dir = root + "/" + dirname;
  const std::string stamp = dir + "/eval_complete.txt";
  auto scenario = sim::Scenario::make(name, options);
  // The stamp also fingerprints the trajectory, so a directory staged before
  // the scenario's definition changed (same name and options) is rewritten.
  double fingerprint = 0.0;
  for (const sim::RelativePose& p : scenario->trajectory().samples) {
    fingerprint += p.drogue_cam.x() + 2.0 * p.drogue_cam.y() + 3.0 * p.drogue_cam.z();
  }
  const std::string key = options_k + " trajectory=" + fmt("%.9g", fingerprint) + "/" +
                          std::to_string(scenario->trajectory().samples.size());
  {
    std::ifstream in(stamp);
    std::string have;
    if (in && std::getline(in, have) && have == key) return dir;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  (void)sim::write_scenario(*scenario, dir);
  std::ofstream(stamp) << key << "\n";
  return dir;
}

std::string board_config(const std::string& root, const std::string& source_dir,
                         const std::string& estimator, const std::string& design) {
  const sim::DrogueGeometry& g = sim::find_design(design).geometry;
  const std::string src = source_dir + "/bsp/host-sim/config.toml";
  std::ifstream in(src);
  if (!in) throw std::runtime_error(src + ": cannot open");
  std::ostringstream out;
  std::string line;
  bool replaced = false;
  while (std::getline(in, line)) {
    if (line.rfind("estimator", 0) == 0) {
      out << "estimator = \"" << estimator << "\"\n";
      replaced = true;
    } else if (line.rfind("drogue_diameter_m", 0) == 0) {
      out << "drogue_diameter_m = " << fmt("%.4f", g.outer_diameter_m) << "\n";
    } else if (line.rfind("centre_diameter_m", 0) == 0) {
      out << "centre_diameter_m = " << fmt("%.4f", g.centre_diameter_m) << "\n";
    } else {
      out << line << "\n";
    }
  }
  if (!replaced) throw std::runtime_error(src + ": no pose.estimator line");
  fs::create_directories(root);
  std::string path = root + "/config-" + estimator + "-" + design + ".toml";
  std::ofstream(path) << out.str();
  return path;
}

std::vector<VisTruth> load_vis_truth(const std::string& truth_csv) {
  const char* const cols[] = {"frac_inside", "frac_occluded", "centre_visible", "u_px",
                              "v_px",        "diameter_px",   "pitch_deg"};
  sim::TruthTable truth;
  io::ErrorText err;
  const sim::TruthLoad st = truth.read(
      truth_csv.c_str(), err, {cols[0], cols[1], cols[2], cols[3], cols[4], cols[5], cols[6]});
  if (st == sim::TruthLoad::Error) throw std::runtime_error(err.c_str());
  for (const char* n : cols) {
    if (!truth.has_column(n)) throw std::runtime_error(truth_csv + ": no column " + n);
  }
  std::vector<VisTruth> v;
  for (std::uint32_t k = 0; k < truth.rows(); ++k) {
    VisTruth t;
    t.frac_inside = truth.value(k, "frac_inside");
    t.frac_occluded = truth.value(k, "frac_occluded");
    t.centre_visible = truth.value(k, "centre_visible") != 0.0;
    t.u_px = truth.value(k, "u_px");
    t.v_px = truth.value(k, "v_px");
    t.diameter_px = truth.value(k, "diameter_px");
    t.pitch_deg = truth.value(k, "pitch_deg");
    v.push_back(t);
  }
  return v;
}

void compute_gates(EvalRun& run, const GateLimits& lim) {
  const std::size_t n = run.rows.size();
  run.frames = static_cast<int>(n);
  const double vis_lost_ok = 1.0 - lim.occluded_lost_ok;  // lost allowed below 20 % visible
  int recoverable_run = 0;    // consecutive frames with the centre in view and >= half visible
  int spell_len = 0;          // frames of the current lost spell
  bool spell_excused = true;  // the spell began before the first fix or passed an excused frame
  bool prev_valid = false;
  run.lost_unexcused = 0;
  run.max_recovery_frames = 0;
  run.wrong_valid = 0;
  run.max_error_m = 0;
  run.max_occlusion_valid = 0;
  run.max_occlusion = 0;
  run.recoveries = 0;
  run.track_losses = 0;
  run.misleading = 0;
  run.in_view = 0;
  run.available = 0;
  run.over_alert = 0;
  std::vector<double> pl_x;
  double ratio_sum = 0.0;
  int ratio_n = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const replay::FrameRow& r = run.rows[i];
    if (r.raw_valid && r.truth_valid && r.truth_m[0] > 0.1) {
      ratio_sum += r.raw_m[0] / r.truth_m[0];
      ++ratio_n;
    }
    const std::size_t f = r.frame;
    const VisTruth t = f < run.truth.size() ? run.truth[f] : VisTruth{};
    const double vis = t.visible();
    // "Out of view": the coupling centre is outside the image.
    const bool centre_out =
        t.u_px < -0.5 || t.v_px < -0.5 || t.u_px > run.width - 0.5 || t.v_px > run.height - 0.5;
    const bool excused_now = vis < vis_lost_ok || centre_out;
    if (!centre_out) run.max_occlusion = std::max(run.max_occlusion, 1.0 - vis);
    const bool recoverable = t.centre_visible && vis >= lim.recover_visible;
    recoverable_run = recoverable ? recoverable_run + 1 : 0;
    if (r.ran == "track" && !r.roi_valid) ++run.track_losses;
    if (recoverable && !centre_out) {
      ++run.in_view;
      if (r.raw_valid) ++run.available;
    }
    if (r.raw_valid) {
      double e2 = 0;
      bool over_pl = false;
      for (int a = 0; a < 3; ++a) {
        const double e = r.raw_m[a] - r.truth_m[a];
        e2 += e * e;
        over_pl = over_pl || std::fabs(e) > r.pl_m[a];
      }
      if (over_pl) ++run.misleading;
      pl_x.push_back(r.pl_m[0]);
      const double e = std::sqrt(e2);
      run.max_error_m = std::max(run.max_error_m, e);
      if (e > lim.wrong_valid_m) {
        ++run.wrong_valid;
      } else {
        run.max_occlusion_valid = std::max(run.max_occlusion_valid, 1.0 - vis);
      }
    }
    if (r.lost_flag == 0 && !r.raw_valid) ++run.over_alert;
    if (r.lost_flag == 0) {
      if (!prev_valid && i > 0) ++run.recoveries;
      spell_len = 0;
      spell_excused = false;
      prev_valid = true;
      continue;
    }
    // Lost frame.
    if (prev_valid) {
      spell_len = 0;
      spell_excused = false;
    }
    prev_valid = false;
    ++spell_len;
    if (excused_now) spell_excused = true;
    // Frames this spell has gone on while the drogue was recoverable.
    const int waiting = std::min(recoverable_run, spell_len);
    if (waiting > run.max_recovery_frames) {
      run.max_recovery_frames = waiting;
      run.worst_recovery_frame = static_cast<int>(f);
    }
    const bool in_window = spell_excused && recoverable_run <= lim.recovery_frames;
    if (!excused_now && !in_window) {
      if (run.first_unexcused < 0) run.first_unexcused = static_cast<int>(f);
      ++run.lost_unexcused;
    }
  }
  run.range_bias_samples = ratio_n;
  run.range_bias = ratio_n > 0 ? ratio_sum / ratio_n - 1.0 : 0.0;
  if (!pl_x.empty()) {
    std::sort(pl_x.begin(), pl_x.end());
    run.pl_x_median_m = pl_x[pl_x.size() / 2];
    run.pl_x_p99_m = pl_x[std::min(pl_x.size() - 1, pl_x.size() * 99 / 100)];
  }
}

EvalRun evaluate(const std::string& root, const std::string& source_dir, const std::string& name,
                 const sim::Options& options, const std::string& estimator) {
  EvalRun run;
  run.scenario = name;
  run.estimator = estimator;
  run.seed = options.seed;
  run.width = options.width;
  run.height = options.height;
  run.design = options.design;
  const std::string dir = stage_scenario(root, name, options);
  replay::Options o;
  o.input = dir;
  o.config = board_config(root, source_dir, estimator, options.design);
  o.out_dir = dir + "-replay-" + estimator;
  // This evaluation's own output folder: aarvis-replay refuses one it holds
  // no manifest for (one written before the manifest existed).
  std::error_code ec;
  fs::remove_all(o.out_dir, ec);
  o.pictures = false;
  o.progress = false;
  replay::Result res = replay::run(o);
  run.summary = res.summary;
  run.rows = std::move(res.rows);
  run.truth = load_vis_truth(dir + "/truth.csv");
  compute_gates(run);
  return run;
}

std::string format_run(const EvalRun& r) {
  const replay::Summary& s = r.summary;
  char b[1024];
  (void)std::snprintf(
      b, sizeof b,
      "RUN|%s|%s|%llu|rmse_cm=%.2f,%.2f,%.2f|frames=%d|valid=%u|lost=%u|lost_in_view=%u|"
      "lost_unexcused=%d|first_unexcused=%d|track_losses=%d|max_recovery_frames=%d|"
      "recoveries=%d|wrong_valid=%d|max_err_cm=%.1f|max_occl_valid=%.2f|max_occl=%.2f|"
      "misleading=%d|in_view=%d|available=%d|availability=%.4f|over_alert=%d|"
      "pl_x_cm=%.1f,%.1f|design=%s|range_bias_pct=%.3f|out_valid=%u|out_misleading=%u|"
      "out_hazardous=%u|out_availability=%.4f",
      r.scenario.c_str(), r.estimator.c_str(), static_cast<unsigned long long>(r.seed),
      100 * s.rmse_m[0], 100 * s.rmse_m[1], 100 * s.rmse_m[2], r.frames, s.valid, s.lost,
      s.lost_in_view, r.lost_unexcused, r.first_unexcused, r.track_losses, r.max_recovery_frames,
      r.recoveries, r.wrong_valid, 100 * r.max_error_m, r.max_occlusion_valid, r.max_occlusion,
      r.misleading, r.in_view, r.available, r.availability(), r.over_alert,
      100 * r.pl_x_median_m, 100 * r.pl_x_p99_m, r.design.c_str(), 100 * r.range_bias,
      s.output.valid, s.output.misleading, s.output.hazardous, s.output.availability());
  return b;
}

bool known_failing(const std::string& id) {
  std::string list = AARVIS_EVAL_KNOWN_FAILING;  // ','-separated ids
  std::string cur;
  list.push_back(',');
  for (const char c : list) {
    if (c == ',') {
      if (cur == id) return true;
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  return false;
}

bool gate(const std::string& id, bool pass, const std::string& measured, const std::string& limit) {
#ifdef AARVIS_EVAL_STRICT
  constexpr bool kStrictBuild = true;
#else
  constexpr bool kStrictBuild = false;
#endif
  // Strict: the build option, or AARVIS_EVAL_STRICT=1 in the environment.
  const char* env = std::getenv("AARVIS_EVAL_STRICT");
  const bool strict = kStrictBuild || (env != nullptr && *env != '\0' && *env != '0');
  const bool known = known_failing(id) && !strict;
  const char* verdict = pass ? "PASS" : known ? "KNOWN-FAIL" : "FAIL";
  std::printf("GATE|%s|%s|%s|%s\n", id.c_str(), measured.c_str(), limit.c_str(), verdict);
  (void)std::fflush(stdout);
  return pass || known;
}

}  // namespace aarvis::eval
