#pragma once
// Evaluation suite support: stage a simulator scenario as a
// directory, play it through the flight firmware with the replay core
// (aarvis_replay_core: the same per-frame rows and summary as aarvis-replay),
// and compute the gates from those rows and the simulator's truth.
//
// Host only (tests/, standard library allowed).
#include <cstdint>
#include <string>
#include <vector>

#include "aarvis/sim/scenario.hpp"
#include "replay.hpp"

namespace aarvis::eval {

// Per-frame visibility truth (columns of truth.csv, docs/simulator.md).
struct VisTruth {
  double frac_inside = 0.0;    // share of the drogue inside the image
  double frac_occluded = 0.0;  // share of its in-image pixels under the probe
  bool centre_visible = false;
  double u_px = 0.0, v_px = 0.0, diameter_px = 0.0;
  double pitch_deg = 0.0;
  // Share of the drogue that is seen: inside the image and not under the
  // probe (the paper's "% pixels of T used", sec. 5.1.2).
  double visible() const noexcept { return frac_inside * (1.0 - frac_occluded); }
};

// Thresholds of the gates, as docs/evaluation.md states them. "Lost" is the
// paper's L (the drogue not found or not kept); a frame found but not valid
// (an integrity check fired, or its protection level passed the alert
// limit) is not lost: it counts against availability.
struct GateLimits {
  double occluded_lost_ok = 0.80;   // lost allowed while more than 80 % occluded
  double recover_visible = 0.50;    // recovery clock starts when at least half visible
  int recovery_frames = 10;         // ... and must end within 10 frames
  double wrong_valid_m = 0.25;      // no valid frame with an error above 25 cm
};

// Everything a scenario run gives the gates.
struct EvalRun {
  std::string scenario;
  std::string estimator;  // homography | ellipse
  std::string design = "standard";  // the simulator's drogue design (sim::drogue_designs())
  std::uint64_t seed = 1;
  int width = 640;  // image size (the centre-out-of-view test)
  int height = 480;
  replay::Summary summary;         // the replay core's summary (RMSE, valid, lost, spells)
  std::vector<replay::FrameRow> rows;
  std::vector<VisTruth> truth;     // by frame index
  // Gates computed here from rows + truth:
  int frames = 0;
  int lost_unexcused = 0;      // lost while in view, < 80 % occluded, not in a recovery window
  int first_unexcused = -1;    // frame of the first one
  int max_recovery_frames = 0; // worst frames without output after the drogue was recoverable
  int worst_recovery_frame = -1;
  int recoveries = 0;          // times the drogue became recoverable after a lost spell
  int wrong_valid = 0;         // valid frames with |error| > 25 cm (hazardously misleading)
  int misleading = 0;          // valid frames with |error| > PL on an axis
  int in_view = 0;             // frames with the centre in view and at least half visible
  int available = 0;           // ... of them valid
  int over_alert = 0;          // frames found but not valid: a check fired or PL > alert limit
  double pl_x_median_m = 0.0;  // PL of valid frames, x (range)
  double pl_x_p99_m = 0.0;
  double availability() const noexcept {
    return in_view > 0 ? static_cast<double>(available) / in_view : 0.0;
  }
  double max_error_m = 0.0;
  // Range bias (issue 17): mean(x_est / x_true) - 1 over the valid frames.
  double range_bias = 0.0;
  int range_bias_samples = 0;
  double max_occlusion_valid = 0.0;  // largest 1 - visible() on a valid frame with a good fix
  double max_occlusion = 0.0;        // largest 1 - visible() with the centre in the image
  int track_losses = 0;
};

// Scratch root for scenario directories: $AARVIS_EVAL_SCRATCH, else the
// compiled-in default (the test's binary dir).
std::string scratch_root(const std::string& fallback);

// Writes scenario `name` (60 Hz, the camera's rate) under root unless a
// complete copy with the same options is there. Returns the directory.
std::string stage_scenario(const std::string& root, const std::string& name,
                           const sim::Options& options);

// A copy of bsp/host-sim/config.toml with pose.estimator replaced and the
// drogue's diameters set to the design's (what an engineer edits for a new
// drogue, issue 17), written under root; returns its path.
std::string board_config(const std::string& root, const std::string& source_dir,
                         const std::string& estimator, const std::string& design = "standard");

// Reads the visibility columns of truth.csv (by header name).
std::vector<VisTruth> load_vis_truth(const std::string& truth_csv);

// Computes the gates from replay rows and truth (fills the gate fields).
void compute_gates(EvalRun& run, const GateLimits& lim = GateLimits{});

// Stage + replay (no pictures) + gates.
EvalRun evaluate(const std::string& root, const std::string& source_dir, const std::string& name,
                 const sim::Options& options, const std::string& estimator);

// One line for the logs and the results page:
// "RUN scenario=... est=... seed=... rmse_cm=x,y,z valid=... lost=... ..."
std::string format_run(const EvalRun& r);

// Gate report: prints "GATE|<id>|<measured>|<limit>|PASS|FAIL|KNOWN" and
// returns whether the test must fail: a gate on the known-failing list
// (AARVIS_EVAL_KNOWN_FAILING in tests/eval/CMakeLists.txt, compiled in) does not fail the test unless
// AARVIS_EVAL_STRICT is set.
bool gate(const std::string& id, bool pass, const std::string& measured, const std::string& limit);
bool known_failing(const std::string& id);

std::string fmt(const char* f, double v);

}  // namespace aarvis::eval
