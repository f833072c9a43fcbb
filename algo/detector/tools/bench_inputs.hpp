#pragma once
// The inputs of bench_detector (640x480 drogue scenes and adversarial
// frames), shared with detector_dump so that both see the same frames.
#include "aarvis/imaging/image.hpp"
#include "synth.hpp"

namespace aarvis::detector::bench {

struct Input {
  const char* name;
  void (*make)(imaging::ImageU8);
};

inline void drogue(imaging::ImageU8 f, float d, float x, float y) {
  synth::sky(f, 165, 205);
  synth::Drogue dr;
  dr.cx = x;
  dr.cy = y;
  dr.diameter = d;
  synth::draw_drogue(f, dr);
  synth::noise(f, 3.0F, 7);
}

inline const Input kInputs[] = {
    {"drogue 40 px", [](imaging::ImageU8 f) { drogue(f, 40.0F, 300.0F, 200.0F); }},
    {"drogue 120 px", [](imaging::ImageU8 f) { drogue(f, 120.0F, 330.0F, 250.0F); }},
    {"drogue 300 px", [](imaging::ImageU8 f) { drogue(f, 300.0F, 320.0F, 240.0F); }},
    {"drogue 170 px, clutter",
     [](imaging::ImageU8 f) {
       synth::sky(f, 160, 200);
       synth::clutter(f, 99, 40);
       synth::Drogue dr;
       dr.cx = 250.0F;
       dr.cy = 260.0F;
       dr.diameter = 170.0F;
       synth::draw_drogue(f, dr);
     }},
    {"clutter, no drogue",
     [](imaging::ImageU8 f) {
       synth::sky(f, 160, 200);
       synth::clutter(f, 5, 60);
     }},
    {"uniform noise", [](imaging::ImageU8 f) { synth::random_pixels(f, 3); }},
    {"all black", [](imaging::ImageU8 f) { synth::fill(f, 0); }},
    {"all white", [](imaging::ImageU8 f) { synth::fill(f, 255); }},
    {"stripes 4 px", [](imaging::ImageU8 f) { synth::stripes(f, 4); }},
    {"stripes 12 px", [](imaging::ImageU8 f) { synth::stripes(f, 12); }},
    {"grid of dark discs",
     [](imaging::ImageU8 f) {
       synth::fill(f, 200);
       for (int y = 16; y < f.height(); y += 32) {
         for (int x = 16; x < f.width(); x += 32) {
           synth::draw_disc(f, static_cast<float>(x), static_cast<float>(y), 12.0F, 10);
         }
       }
     }},
    {"grid of dark rings",
     [](imaging::ImageU8 f) {
       synth::fill(f, 200);
       for (int y = 20; y < f.height(); y += 40) {
         for (int x = 20; x < f.width(); x += 40) {
           synth::draw_disc(f, static_cast<float>(x), static_cast<float>(y), 18.0F, 10);
           synth::draw_disc(f, static_cast<float>(x), static_cast<float>(y), 13.0F, 200);
         }
       }
     }},
    {"dark checkerboard",
     [](imaging::ImageU8 f) {
       for (int y = 0; y < f.height(); ++y) {
         for (int x = 0; x < f.width(); ++x) {
           f.at(x, y) = static_cast<std::uint8_t>(((x / 3 + y / 3) % 2) != 0 ? 20 : 200);
         }
       }
     }},
};

}  // namespace aarvis::detector::bench
