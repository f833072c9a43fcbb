#pragma once
// The corrupt-input catalogue's alterations (docs/faults.md, "Corrupt-input
// catalogue"): each takes one frame (8-bit, rows packed) and the drogue's
// box from the truth, and changes the frame in place. Deterministic: the
// noise kinds draw from their own RNG seeded by (seed, frame), never from
// std::*_distribution, so a seed gives the same bytes on every host.
// Host tool code (tests/faults): std library and exceptions are fine.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace aarvis::corrupt {

enum class Kind : std::uint8_t {
  None,             // control: the frames are copied unchanged
  BoxNoise,         // random bytes over the drogue's box
  RasterShift,      // the raster rotated by `amount` bytes (a DMA offset)
  Scale,            // zoomed by `amount` % about the image centre
  Splice,           // the frame `amount` frames earlier (later if before 0) of the same run
  RowShift,         // the rows from the drogue's centre down moved right by `amount` px
  Flip,             // mirrored left-right
  Invert,           // 255 - v
  DuplicateDrogue,  // a copy of the drogue's box pasted `amount` diameters to its right
  HalfNoise,        // random bytes over the right half of the drogue's box
  WrongStride,      // rows read with a stride `amount` bytes too long
};

struct KindInfo {
  Kind kind;
  const char* name;
  double default_amount;  // the kind's parameter (meaning above); 0: none
  const char* what;       // one line for --help and the report
};

// Every kind, in catalogue order (a static table: no allocation).
const std::array<KindInfo, 11>& kinds();
// The kind named `name`; throws std::invalid_argument naming the choices.
const KindInfo& find_kind(const std::string& name);

struct Frame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> px;  // width * height, rows packed
};

// The drogue's box: centre (u, v) and side = apparent diameter, px
// (truth.csv u_px, v_px, diameter_px).
struct Box {
  double u = 0;
  double v = 0;
  double diameter = 0;
};

// Applies `kind` to `f` (frame number `frame` of the run). Splice is not
// handled here: it replaces the frame by another one (the caller reads it).
void apply(Kind kind, double amount, const Box& box, std::uint64_t seed, std::uint32_t frame,
           Frame& f);

}  // namespace aarvis::corrupt
