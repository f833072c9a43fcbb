// Detector sweeps at 640 x 480 with the K = 10 bank (30..400 px): detection
// rate over drogue scale, position (including near the border), brightness
// and noise, and false detections on drogue-free clutter. Label `scenario`
// (host-release only). Prints the tables recorded in docs/results/detector.md.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "aarvis/detector/detector.hpp"
#include "bank.hpp"
#include "synth.hpp"

using aarvis::detector::Detection;
using aarvis::detector::Detector;
using aarvis::detector::DetectorConfig;
using aarvis::detector::Method;
using aarvis::imaging::FixedImage;
namespace synth = aarvis::detector::synth;

namespace {
constexpr int kW = 640;
constexpr int kH = 480;
FixedImage<std::uint8_t, kW, kH> g_frame;
Detector g_det{DetectorConfig{}};

void ensure_bank() {
  if (g_det.template_count() == 0) CHECK_EQUAL(10, synth::add_bank(g_det, 10, 30.0F, 400.0F));
}

struct Outcome {
  bool ok;
  Method method;
};

// Correct: found, ROI centre within max(3 px, 6 % of D) of the drogue centre
// and ROI side within 25 % of D.
Outcome run_case(const synth::Drogue& d, float noise_sigma, std::uint32_t seed) {
  CHECK(g_frame.resize(kW, kH));
  auto f = g_frame.view();
  synth::sky(f, 160, 205);
  synth::draw_drogue(f, d);
  if (noise_sigma > 0.0F) synth::noise(f, noise_sigma, seed);
  const Detection r = g_det.detect(f);
  if (std::getenv("AARVIS_DETECTOR_VERBOSE") != nullptr) {
    std::printf(
        "\n    D %.0f at (%.0f, %.0f) gain %.2f noise %.0f: %s score %.2f tpl %d tm %s fb %s roi "
        "%d %d %d",
        static_cast<double>(d.diameter), static_cast<double>(d.cx), static_cast<double>(d.cy),
        static_cast<double>(d.gain), static_cast<double>(noise_sigma), to_string(r.method),
        static_cast<double>(r.best_score), r.best_template, to_string(r.tm_reason),
        to_string(r.fallback_reason), r.roi.x, r.roi.y, r.roi.width);
  }
  if (!r.found) return {false, Method::None};
  const float rcx = static_cast<float>(r.roi.x) + 0.5F * static_cast<float>(r.roi.width - 1);
  const float rcy = static_cast<float>(r.roi.y) + 0.5F * static_cast<float>(r.roi.height - 1);
  const float tol = std::fmax(3.0F, 0.06F * d.diameter);
  const bool pos_ok = std::fabs(rcx - d.cx) <= tol && std::fabs(rcy - d.cy) <= tol;
  const bool size_ok =
      std::fabs(static_cast<float>(r.roi.width) - d.diameter) <= 0.25F * d.diameter;
  return {pos_ok && size_ok, r.method};
}
}  // namespace

TEST_GROUP(DetectorScenario){void setup() override{ensure_bank();
}
}
;

TEST(DetectorScenario, DetectionRateOverScalePositionBrightnessNoise) {
  const float scales[] = {30, 40, 55, 75, 100, 140, 190, 260, 330, 400};
  const float gains[] = {0.7F, 1.0F, 1.25F};
  const float noises[] = {0.0F, 6.0F};
  std::printf("\n  scale  frames  found  TM  fallback  rate");
  int total = 0;
  int total_ok = 0;
  int total_tm = 0;
  float worst_rate = 1.0F;
  std::uint32_t seed = 1;
  for (const float s : scales) {
    int n = 0;
    int ok = 0;
    int tm = 0;
    int fb = 0;
    // Positions: centre, off-centre, and near the border (the dark centre
    // inside the frame, the canopy partly outside for large drogues).
    const float r = 0.5F * s;
    const float rc = r / 2.5F;
    const float px[] = {320.0F, 200.0F, rc + 6.0F, kW - rc - 8.0F};
    const float py[] = {240.0F, 300.0F, 240.0F, rc + 7.0F};
    for (int p = 0; p < 4; ++p) {
      for (const float g : gains) {
        for (const float nz : noises) {
          synth::Drogue d;
          d.diameter = s;
          d.cx = px[p] + 0.3F;
          d.cy = py[p] + 0.6F;
          d.gain = g;
          d.rotation = 0.37F * static_cast<float>(seed % 7);
          const Outcome o = run_case(d, nz, seed++);
          ++n;
          ok += o.ok ? 1 : 0;
          tm += o.ok && o.method == Method::TemplateMatch ? 1 : 0;
          fb += o.ok && o.method == Method::Fallback ? 1 : 0;
        }
      }
    }
    std::printf("\n  %5.0f  %6d  %5d  %2d  %8d  %.2f", static_cast<double>(s), n, ok, tm, fb,
                static_cast<double>(ok) / n);
    total += n;
    total_ok += ok;
    total_tm += tm;
    worst_rate = std::fmin(worst_rate, static_cast<float>(ok) / static_cast<float>(n));
  }
  std::printf("\n  all    %6d  %5d  %2d  %8d  %.2f\n", total, total_ok, total_tm,
              total_ok - total_tm, static_cast<double>(total_ok) / total);
  CHECK(total_ok * 10 >= total * 9);  // >= 90 % overall
  CHECK(worst_rate >= 0.75F);         // >= 75 % at every scale
}

TEST(DetectorScenario, RateByPositionBrightnessAndNoise) {
  // Mid scale (100 px), one factor at a time.
  std::printf("\n  factor               frames  found");
  struct Case {
    const char* name;
    float x, y, gain, noise;
  };
  const Case cases[] = {
      {"centre", 320, 240, 1.0F, 0},          {"left border", 22, 240, 1.0F, 0},
      {"top border", 320, 22, 1.0F, 0},       {"corner", 620, 460, 1.0F, 0},
      {"dark (gain 0.6)", 320, 240, 0.6F, 0}, {"bright (gain 1.4)", 320, 240, 1.4F, 0},
      {"noise 4", 300, 200, 1.0F, 4},         {"noise 8", 300, 200, 1.0F, 8},
      {"noise 12", 300, 200, 1.0F, 12},
  };
  int all = 0;
  int all_ok = 0;
  std::uint32_t seed = 100;
  for (const Case& c : cases) {
    int ok = 0;
    const int n = 6;
    for (int i = 0; i < n; ++i) {
      synth::Drogue d;
      d.diameter = 100.0F + 4.0F * static_cast<float>(i);
      d.cx = c.x + 0.5F * static_cast<float>(i % 3);
      d.cy = c.y + 0.4F * static_cast<float>(i % 2);
      d.gain = c.gain;
      d.rotation = 0.3F * static_cast<float>(i);
      ok += run_case(d, c.noise, seed++).ok ? 1 : 0;
    }
    std::printf("\n  %-20s %6d  %5d", c.name, n, ok);
    all += n;
    all_ok += ok;
  }
  std::printf("\n");
  CHECK(all_ok * 10 >= all * 8);
}

TEST(DetectorScenario, NoDetectionsOnDrogueFreeFrames) {
  int found = 0;
  int frames = 0;
  std::uint32_t seed = 500;
  for (int i = 0; i < 40; ++i) {
    CHECK(g_frame.resize(kW, kH));
    auto f = g_frame.view();
    synth::sky(f, 140 + (i % 5) * 20, 230);
    if (i % 4 != 3) synth::clutter(f, seed++, 20 + i);
    // Dark round non-drogue objects (a wheel, a porthole...), plain or ringed.
    if (i % 2 == 0) {
      const float r = 8.0F + static_cast<float>(i);
      synth::draw_disc(f, 100.0F + 11.0F * static_cast<float>(i),
                       150.0F + 5.0F * static_cast<float>(i), r, 20);
      if (i % 4 == 0) synth::draw_disc(f, 400.0F, 300.0F, 0.5F * r, 15);
    }
    if (i == 39) synth::fill(f, 252);  // bright sky
    synth::noise(f, 3.0F, seed++);
    const Detection r = g_det.detect(f);
    ++frames;
    if (r.found) {
      ++found;
      std::printf("\n  false detection frame %d: %s roi %d %d %d", i, to_string(r.method), r.roi.x,
                  r.roi.y, r.roi.width);
    }
  }
  std::printf("\n  %d drogue-free frames, %d detections\n", frames, found);
  LONGS_EQUAL(0, found);
}
