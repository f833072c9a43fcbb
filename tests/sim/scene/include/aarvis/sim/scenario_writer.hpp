#pragma once
// Writes a scenario directory:
//   frames/000000.pgm ...  the camera frames (P5)
//   truth.csv              ground truth, one row per frame
//   approach.csv           the receiver's flight (approach scenarios only)
//   probe_mask.pgm         nonzero where the probe covers the image
//   calib.yaml             camera intrinsics, OpenCV FileStorage format
//   drogue_model.toml      the design's concentric edges (drogue_edges.hpp)
//   templates/tNN.pgm      K reference crops for the detector, + index.csv
//   scenario.txt           what the directory holds (written last: the
//                          mark of a complete aarvis-sim output)
//
// The directory is new, empty, or an earlier aarvis-sim output: then exactly
// the files that run wrote (scenario.txt's frame count, templates/index.csv's
// files, the fixed names) are removed first, so the folder describes one run.
// Anything else in frames/ or templates/ (the firmware would play or load
// it), or a non-empty folder without aarvis-sim's scenario.txt, is refused
// before anything is written; other files at the top level are kept.
#include <functional>
#include <string>

#include "aarvis/sim/scenario.hpp"

namespace aarvis::sim {

struct WriteSummary {
  std::string directory;
  int frames = 0;
  int templates = 0;
  double render_seconds = 0.0;  // wall-clock time spent rendering (not writing)
  int replaced_files = 0;       // files of an earlier aarvis-sim run removed first
};

// Throws std::runtime_error (naming the path) if write_scenario would refuse
// directory (above); writes and removes nothing. For a check before the
// scenario is built.
void check_output_directory(const std::string& directory);

// progress(done, total) is called after each frame. Throws
// std::runtime_error naming the path on any I/O failure and on a folder it
// may not write into (above).
WriteSummary write_scenario(Scenario& scenario, const std::string& directory,
                            const std::function<void(int, int)>& progress = {});

}  // namespace aarvis::sim
