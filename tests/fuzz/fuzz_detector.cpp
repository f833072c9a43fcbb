// libFuzzer target: one Detector::detect() on arbitrary image bytes at an
// arbitrary frame size (see fuzz_image_input.hpp), with a small synthetic
// drogue template bank and, at times, a probe mask from the same bytes.
// Invariants: bounded work (last_work().ncc_macs <= worst_case_macs(w, h)),
// finite outputs (centre, radius, scores, rim coverage), scores in [-1, 1],
// a found ROI is non-empty, no out-of-bounds access or UB (ASan / UBSan).
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "aarvis/detector/detector.hpp"
#include "fuzz_image_input.hpp"

namespace det = aarvis::detector;
namespace img = aarvis::imaging;

namespace {
det::Detector g_detector{det::DetectorConfig{}};  // several MB: static, like the firmware's
aarvis::fuzz::ImageInput g_in;
std::uint8_t g_mask[aarvis::fuzz::kMaxW * aarvis::fuzz::kMaxH];
bool g_ready = false;

// A drogue-like template: light background, dark rim ring, dark centre.
void add_template(int side) {
  static std::uint8_t t[64 * 64];
  const float c = static_cast<float>(side - 1) / 2.0F;
  for (int y = 0; y < side; ++y) {
    for (int x = 0; x < side; ++x) {
      const float dx = static_cast<float>(x) - c;
      const float dy = static_cast<float>(y) - c;
      const float r = std::sqrt(dx * dx + dy * dy) / c;
      std::uint8_t v = 170;
      if (r < 0.4F)
        v = 20;
      else if (r > 0.8F && r < 0.95F)
        v = 50;
      t[y * side + x] = v;
    }
  }
  if (!g_detector.add_template(img::ConstImageU8(t, side, side))) std::abort();
}

void fail_if(bool bad) {
  if (bad) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (!g_ready) {
    add_template(32);
    add_template(48);
    add_template(64);
    g_ready = true;
  }
  if (!aarvis::fuzz::take_image(data, size, g_in)) return 0;
  const int w = g_in.width;
  const int h = g_in.height;
  // Probe mask: none, or one derived from the pixels (any size rule is the detector's).
  const bool masked = (g_in.knobs[0] & 1U) != 0U;
  if (masked) {
    for (int i = 0; i < w * h; ++i) g_mask[i] = g_in.pixels[i] > 200 ? 255 : 0;
    (void)g_detector.set_probe_mask(img::ConstImageU8(g_mask, w, h));
  } else {
    (void)g_detector.set_probe_mask(img::ConstImageU8());
  }
  const det::Detection d = g_detector.detect(img::ConstImageU8(g_in.pixels, w, h));
  const det::WorkStats& work = g_detector.last_work();
  fail_if(work.ncc_macs < 0 || work.ncc_macs > g_detector.worst_case_macs(w, h));
  using aarvis::fuzz::finite;
  fail_if(!finite(d.centre_x) || !finite(d.centre_y) || !finite(d.centre_radius));
  fail_if(!finite(d.rim_coverage) || !finite(d.best_score));
  fail_if(d.best_score < -1.001F || d.best_score > 1.001F);
  for (int k = 0; k < det::kMaxTemplates; ++k) fail_if(!finite(d.template_scores[k]));
  if (d.found) fail_if(d.roi.empty() || d.method == det::Method::None);
  return 0;
}
