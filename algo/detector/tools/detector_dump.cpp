// detector_dump: every field of Detector::detect()'s result, floats as hex
// (%a), on the inputs of bench_detector and on a fixed set of generated
// scenes (drogues of 16..460 px anywhere in the frame, cut by the border or
// the probe, dim and bright, noisy, in clutter, two at once, square centres,
// none), at 640x480, 320x240 and 1280x960. Not a test: a change of the
// detector that must not change its results is checked by running this tool
// before and after and comparing the "det" lines (det2: a second
// configuration and bank, other branches of the search) (`cmp`); the "work" lines are
// the work counters, which such a change may lower.
// Usage: detector_dump [SCENES]   (generated scenes, default 400)
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "aarvis/detector/detector.hpp"
#include "bank.hpp"
#include "bench_inputs.hpp"
#include "synth.hpp"

namespace synth = aarvis::detector::synth;
namespace bench = aarvis::detector::bench;
using aarvis::detector::Detection;
using aarvis::detector::Detector;
using aarvis::detector::DetectorConfig;
using aarvis::imaging::ImageU8;

namespace {

aarvis::imaging::FixedImage<std::uint8_t, 1280, 960> g_frame;
aarvis::imaging::FixedImage<std::uint8_t, 1280, 960> g_mask;
Detector g_det{DetectorConfig{}};
// The other branches of the search: more candidates, a wider refinement, the
// r = 2 blur, a smaller coarse side (so coarser levels), on every 4th scene.
DetectorConfig other_config() {
  DetectorConfig c;
  c.candidates_per_template = 4;
  c.refine_radius = 2;
  c.edge_blur = 2;
  c.coarse_min_side = 4;
  c.final_max_side = 40;
  return c;
}
Detector g_det2{other_config()};

struct Rng {  // deterministic, the same on every machine
  std::uint32_t s;
  std::uint32_t next() {
    s = s * 1664525U + 1013904223U;
    return s >> 8;
  }
  float uniform() { return static_cast<float>(next() & 0xFFFFFF) / 16777216.0F; }
  float range(float lo, float hi) { return lo + (hi - lo) * uniform(); }
  int pick(int n) { return static_cast<int>(next() % static_cast<std::uint32_t>(n)); }
};

void print(const char* tag, const char* name, const Detector& det, const Detection& d) {
  std::printf(
      "%s %s: found %d method %s roi %d %d %d %d centre %a %a %a occl %d rim %a best %a t%d", tag,
      name, d.found ? 1 : 0, to_string(d.method), d.roi.x, d.roi.y, d.roi.width, d.roi.height,
      static_cast<double>(d.centre_x), static_cast<double>(d.centre_y),
      static_cast<double>(d.centre_radius), d.centre_occluded ? 1 : 0,
      static_cast<double>(d.rim_coverage), static_cast<double>(d.best_score), d.best_template);
  for (int k = 0; k < d.template_count; ++k) {
    std::printf(" %a", static_cast<double>(d.template_scores[k]));
  }
  std::printf(" tm %s fb %s\n", to_string(d.tm_reason), to_string(d.fallback_reason));
  const aarvis::detector::WorkStats& w = det.last_work();
  std::printf("work %s %s: macs %lld positions %lld seg %lld scan %lld regions %d\n", tag, name,
              static_cast<long long>(w.ncc_macs), static_cast<long long>(w.ncc_positions),
              static_cast<long long>(w.segmented_pixels),
              static_cast<long long>(w.region_scan_pixels), w.regions);
}

// One generated scene: its frame size, the image, and a probe mask or none.
void scene(int i, int* width, int* height, bool* masked) {
  Rng g{static_cast<std::uint32_t>(i) * 2654435761U + 12345U};
  const int size = i % 10 == 7 ? 2 : (i % 10 == 3 ? 0 : 1);  // 320x240, 640x480, 1280x960
  *width = size == 0 ? 320 : (size == 1 ? 640 : 1280);
  *height = size == 0 ? 240 : (size == 1 ? 480 : 960);
  (void)g_frame.resize(*width, *height);
  const ImageU8 f = g_frame.view();
  const int kind = g.pick(10);
  const int top = 120 + g.pick(110);
  synth::sky(f, top, top + g.pick(60) - 20);
  if (kind == 1 || kind == 2) synth::clutter(f, g.next(), 10 + g.pick(80));
  if (kind == 3) synth::stripes(f, 2 + g.pick(30));
  if (kind == 4) synth::random_pixels(f, g.next());
  const int drogues = kind == 5 ? 0 : (kind == 6 ? 2 : 1);
  const float scale = static_cast<float>(*width) / 640.0F;
  for (int k = 0; k < drogues; ++k) {
    synth::Drogue dr;
    dr.diameter = g.range(16.0F, 460.0F) * (size == 2 ? g.range(0.5F, 1.0F) : 1.0F);
    dr.cx = g.range(-0.1F, 1.1F) * static_cast<float>(*width);
    dr.cy = g.range(-0.1F, 1.1F) * static_cast<float>(*height);
    if (g.pick(3) != 0) {  // mostly inside the frame
      dr.cx = g.range(0.2F, 0.8F) * static_cast<float>(*width);
      dr.cy = g.range(0.2F, 0.8F) * static_cast<float>(*height);
    }
    dr.gain = g.range(0.55F, 1.45F);
    dr.rotation = g.range(0.0F, 1.0F);
    dr.panels = 6 + g.pick(5);
    dr.square_centre = g.pick(12) == 0;
    dr.rim = g.pick(8) != 0;
    dr.centre_dx = g.pick(6) == 0 ? g.range(-6.0F, 6.0F) * scale : 0.0F;
    synth::draw_drogue(f, dr);
  }
  if (kind == 7) {
    for (int k = 0; k < 30; ++k) {
      synth::draw_disc(f, g.range(0.0F, static_cast<float>(*width)),
                       g.range(0.0F, static_cast<float>(*height)), g.range(3.0F, 40.0F),
                       g.pick(60));
    }
  }
  const float sigma = g.pick(3) == 0 ? 0.0F : g.range(1.0F, 12.0F);
  if (sigma > 0.0F) synth::noise(f, sigma, g.next());
  *masked = g.pick(4) == 0;
  if (*masked) {
    (void)g_mask.resize(*width, *height);
    synth::fill(g_mask.view(), 0);
    synth::probe(f, g_mask.view(), g.range(0.2F, 0.8F) * static_cast<float>(*width),
                 g.range(0.3F, 0.9F) * static_cast<float>(*height), 4.0F * scale,
                 g.range(20.0F, 60.0F) * scale, 40 + g.pick(120));
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int scenes = argc > 1 ? static_cast<int>(std::strtol(argv[1], nullptr, 10)) : 400;
  const int k = synth::add_bank(g_det, 10, 30.0F, 400.0F);
  (void)synth::add_bank(g_det2, 12, 24.0F, 480.0F);
  std::printf("detector_dump: K = %d templates (30..400 px), %d generated scenes\n", k, scenes);
  (void)g_frame.resize(640, 480);
  for (const bench::Input& in : bench::kInputs) {
    in.make(g_frame.view());
    print("det", in.name, g_det, g_det.detect(g_frame.view()));
  }
  char name[32];
  for (int i = 0; i < scenes; ++i) {
    int w = 0;
    int h = 0;
    bool masked = false;
    scene(i, &w, &h, &masked);
    (void)g_det.set_probe_mask(masked ? g_mask.view() : aarvis::imaging::ConstImageU8{});
    (void)std::snprintf(name, sizeof name, "scene %d %dx%d%s", i, w, h, masked ? " probe" : "");
    print("det", name, g_det, g_det.detect(g_frame.view()));
    if (i % 4 == 0) {
      (void)g_det2.set_probe_mask(masked ? g_mask.view() : aarvis::imaging::ConstImageU8{});
      print("det2", name, g_det2, g_det2.detect(g_frame.view()));
    }
  }
  return 0;
}
