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
  // Camera and link failures (the second block of the catalogue):
  Freeze,       // a byte copy of the frame just before the window (the caller reads it)
  Tear,         // the rows from `amount` x height down from the previous frame
  Blur,         // box defocus of radius `amount` px
  MotionBlur,   // horizontal box blur of radius `amount` px
  Gamma,        // v -> 255 (v / 255)^amount
  Exposure,     // v -> v * amount, clipped to 255
  SaltPepper,   // a share `amount` of the pixels set to 0 or 255
  DeadRows,     // every `amount`-th row stuck at 0
  DeadCols,     // every `amount`-th column stuck at 255
  DeadBand,     // a band `amount` drogue diameters high on the drogue's centre row stuck at 0
  Translate,    // the image moved `amount` px right (a lens or mount slip)
  Rotate,       // rotated by `amount` degrees about the image centre
  VFlip,        // mirrored top-bottom
  Ghost,        // blended 50/50 with the frame `amount` frames earlier
  LowContrast,  // v -> 128 + (v - 128) amount
  Drift,        // moved right by `amount` px per frame into the window (a slipping mount)
  Interlace,    // the odd rows from the frame `amount` frames earlier (a field mix-up)
  Truncate,     // the rows from `amount` x height down are 0 (a short DMA transfer)
  ZoomDrift,    // zoomed `amount` % per frame into the window (focus breathing)
  Skew,         // row y moved right by `amount` (y - centre) px (rolling shutter under vibration)
  Glare,        // a saturated disc of `amount` drogue radii centred on the drogue's right rim
};

struct KindInfo {
  Kind kind;
  const char* name;
  double default_amount;  // the kind's parameter (meaning above); 0: none
  const char* what;       // one line for --help and the report
};

// Every kind, in catalogue order (a static table: no allocation).
const std::array<KindInfo, 32>& kinds();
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

// What a kind may need besides the frame and its amount.
struct Context {
  Box box;  // the drogue (box-noise, half-noise, duplicate, row-shift, dead-band, glare)
  std::uint64_t seed = 1;        // the noise kinds' seed
  std::uint32_t frame = 0;       // the frame's number in the run (seeds the noise per frame)
  std::uint32_t index = 0;       // its place in its window, 0 for the first (drift, zoom-drift)
  const Frame* other = nullptr;  // tear, ghost, interlace: the earlier frame (same size)
};

// The frame `kind` needs besides the one it alters, as an offset back in the
// run (tear: 1, ghost and interlace: `amount`); 0 if none.
long other_frame_offset(Kind kind, double amount);

// Applies `kind` to `f`. Splice and freeze are not handled here: they replace
// the frame by another one (the caller reads it). An amount out of the kind's
// range, or a missing or mismatched `other` frame, is std::invalid_argument.
void apply(Kind kind, double amount, const Context& ctx, Frame& f);
// The same for the kinds that need only the box, seed and frame number.
void apply(Kind kind, double amount, const Box& box, std::uint64_t seed, std::uint32_t frame,
           Frame& f);

}  // namespace aarvis::corrupt
