#pragma once
// The steps of a replay shared by replay.cpp (check, stage, play, summary)
// and report.cpp (overlays, plots, report.md). Internal to aarvis-replay.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "aarvis/config/config.hpp"
#include "out_dir.hpp"
#include "replay.hpp"

namespace aarvis::replay {

// What check_input found, and what stage() made of it.
struct Staged {
  std::string config_path;  // the configuration the firmware runs with
  config::Config cfg;       // ... read here for the frame size, rate, thresholds
  std::string scenario;     // the directory the firmware plays
  std::string asset_dir;  // where calib.yaml, probe_mask.pgm, templates/, truth.csv are looked for
  bool staged = false;    // played from OUT/scenario (raw input, a plain folder, or assets given)
  std::vector<std::string> frames;  // the user's frames in play order (folder input)
  std::string calib, mask, templates;  // the assets the staged scenario links to
  // Staged path -> the user's path, so that a firmware message names what
  // the user gave, not the link.
  std::vector<std::pair<std::string, std::string>> aliases;
};

using Overlays = std::vector<std::pair<std::string, std::string>>;  // file, caption

using Overlays = std::vector<std::pair<std::string, std::string>>;  // file, caption

std::string frame_name(std::uint32_t k);  // "000042.pgm"
bool is_file(const std::string& p);
// A width x height frame (io::read_pgm); InputError naming the file otherwise.
std::vector<std::uint8_t> read_frame(const std::string& path, int width, int height);
std::string fmt(const char* f, double v);  // one number, printf-style

// Overlays: every Nth frame and every state change (processed frames).
Overlays write_overlays(const Options& opt, const Staged& st, OutDir& out, Result& res,
                        std::vector<std::string>& notes);
// plot.dat, the gnuplot scripts and their pictures.
void write_plots(OutDir& out, const config::Config& cfg, Result& res,
                 std::vector<std::string>& notes);
// report.md at `path`, and the notes on stderr.
void write_report(const Options& opt, const Staged& st, const std::string& path, const Summary& s,
                  const Overlays& overlays, const std::vector<std::string>& notes);

}  // namespace aarvis::replay
