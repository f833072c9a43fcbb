#pragma once
// Writes a scenario directory:
//   frames/000000.pgm ...  the camera frames (P5)
//   truth.csv              ground truth, one row per frame
//   approach.csv           the receiver's flight (approach scenarios only)
//   probe_mask.pgm         nonzero where the probe covers the image
//   calib.yaml             camera intrinsics, OpenCV FileStorage format
//   templates/tNN.pgm      K reference crops for the detector, + index.csv
//   scenario.txt           what the directory holds
#include <functional>
#include <string>

#include "aarvis/sim/scenario.hpp"

namespace aarvis::sim {

struct WriteSummary {
  std::string directory;
  int frames = 0;
  int templates = 0;
  double render_seconds = 0.0;  // wall-clock time spent rendering (not writing)
};

// progress(done, total) is called after each frame. Throws
// std::runtime_error naming the path on any I/O failure.
WriteSummary write_scenario(Scenario& scenario, const std::string& directory,
                            const std::function<void(int, int)>& progress = {});

}  // namespace aarvis::sim
