#pragma once
// The drogue model file (docs/drogue-model.md): the drogue's concentric
// edges in metres, as aarvis-drogue-model measures them from a template
// bank (or aarvis-sim writes them for a simulated design), for the board
// configuration to name (paths.drogue_model). TOML, the board files'
// strict subset:
//
//   [drogue_model]
//   outer_diameter_m = 0.66          # the edge pose.drogue_diameter_m means
//   centre_diameter_m = 0.104        # the dark centre (pose.centre_diameter_m)
//   edge_radius_m = [0.300, 0.082, 0.052]   # inner edges, rim inward
//   edge_polarity = ["brighter-outward", "darker-outward", "brighter-outward"]
//   source = "aarvis-drogue-model bank/ (10 templates)"
//
// Strict like the board file: every key present, no other, ranges checked,
// the first problem names the file, the line and the key. Plain data.
#include <cstdint>

#include "aarvis/config/config.hpp"
#include "aarvis/io/error_text.hpp"

namespace aarvis::config {

inline constexpr int kMaxModelFileEdges = 8;
inline constexpr int kModelSourceCapacity = 160;

// Grey level just outside an edge against just inside.
enum class EdgeStep : std::int8_t { DarkerOutward = -1, BrighterOutward = 1 };
const char* to_string(EdgeStep s) noexcept;

struct DrogueModelFile {
  double outer_diameter_m = 0.0;
  double centre_diameter_m = 0.0;
  int edge_count = 0;
  double edge_radius_m[kMaxModelFileEdges] = {};
  EdgeStep edge_polarity[kMaxModelFileEdges] = {};
  char source[kModelSourceCapacity] = {};
};

// Reads and checks `path` (text: the caller's buffer, 64 KiB).
bool load_drogue_model(const char* path, ConfigText& text, DrogueModelFile& out,
                       io::ErrorText& error) noexcept;

// Writes `m` to `path` (ground tools, aarvis-sim): false with the reason;
// a model load_drogue_model would refuse is not written.
bool write_drogue_model(const char* path, const DrogueModelFile& m, io::ErrorText& error) noexcept;

// The checks load_drogue_model makes on the values (for writers).
bool check_drogue_model(const char* name, const DrogueModelFile& m, io::ErrorText& error) noexcept;

}  // namespace aarvis::config
