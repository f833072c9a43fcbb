#pragma once
// Integrity of a replay against truth (docs/integrity.md): the counts a
// certification reviewer asks for and the Stanford plot's data. Host only.
//
// IntegrityCounts (replay.hpp) holds the result. Regions of a measured
// frame with truth, per axis and over the axes (the worst axis):
//   - nominal:     valid, |error| <= PL
//   - misleading:  valid, |error| > PL
//   - hazardous:   valid, |error| > alert limit (hazardously misleading)
//   - unavailable: not valid, PL > alert limit
// Frames a check refused (a fault bit) have no PL: counted apart, with how
// many of them were in fact off by more than the alert limit (what the
// checks caught).
#include <cstdint>
#include <string>
#include <vector>

#include "replay.hpp"

namespace aarvis::replay {

IntegrityCounts count_integrity(const std::vector<FrameRow>& rows, double alert_limit_m);

// The same regions for the published output (DROGUE_POS: the filtered
// estimate at its send instant, its PL and Valid flag) against the truth at
// that instant, over every cycle with an estimate (tracking or coasting);
// availability: in-view frames whose DROGUE_POS is valid. This is what the
// flight controller steers on.
IntegrityCounts count_output_integrity(const std::vector<FrameRow>& rows, double alert_limit_m);
std::string format_output_integrity(const IntegrityCounts& c);
std::string output_integrity_markdown(const IntegrityCounts& c);

// "integrity: valid N, misleading N, hazardously misleading N, ..." (one line).
std::string format_integrity(const IntegrityCounts& c);

// Markdown section for report.md.
std::string integrity_markdown(const IntegrityCounts& c);

// Writes out/stanford.dat (pl and |error| per axis per measured frame with
// truth and a PL) and out/stanford.gp (gnuplot: stanford.png), or for the
// output out/stanford_output.{dat,gp} (DROGUE_POS per cycle with a PL and
// truth at its instant: stanford_output.png); returns the script's path for
// the caller to run.
enum class StanfordOf { Measurements, Output };
std::string write_stanford(const std::vector<FrameRow>& rows, const IntegrityCounts& c,
                           const std::string& out_dir, StanfordOf of);

}  // namespace aarvis::replay
