#pragma once
// Synthetic drogue-like images for the tracker tests and benchmark: a
// textured disc (dark centre, rings, spokes) over a textured background.
// The drogue is a smooth function of (x - centre) / radius, so a frame
// rendered at (centre + d, radius * s) is exactly the template warped by
// scale s and translation d: the ground truth of the tests.
#include <cstdint>

#include "aarvis/imaging/image.hpp"

namespace aarvis::tracker::test {

struct Scene {
  double cx = 80;  // drogue centre, frame pixels (pixel-corner convention)
  double cy = 60;
  double radius = 25;      // outer radius, pixels
  double bg_phase = 0;     // background texture phase (changes the background)
  double bg_contrast = 1;  // background texture amplitude factor
  double gain = 1;         // illumination: out = gain * value + offset + ramp_x * x
  double offset = 0;
  double ramp_x = 0;
  double noise = 0;  // uniform noise amplitude, grey levels
  std::uint32_t seed = 1;
  bool flat = false;  // whole frame one grey value (pathological input)
  double flat_value = 128;
};

// Renders the scene into img (any size).
void render(const Scene& s, imaging::ImageU8 img);

// The scene's drogue ROI (bounding box of the disc).
struct Box {
  float x, y, w, h;
};
Box drogue_box(const Scene& s);

}  // namespace aarvis::tracker::test
