// libFuzzer target: Tracker::init() at an arbitrary ROI on arbitrary image
// bytes, then one step() on the same pixels shifted by a few pixels (or, at
// times, on a frame of another size). See fuzz_image_input.hpp for the layout.
// Invariants: bounded work (iterations per level <= max_iterations, levels
// used <= the configured levels), outputs finite when not lost (ROI, p, MAE,
// in-image share), no out-of-bounds access or UB (ASan / UBSan).
#include <cstdint>
#include <cstdlib>

#include "aarvis/tracker/tracker.hpp"
#include "fuzz_image_input.hpp"

namespace trk = aarvis::tracker;
namespace img = aarvis::imaging;

namespace {
trk::Tracker g_tracker{trk::TrackerConfig{}};  // several MB: static
aarvis::fuzz::ImageInput g_in;
std::uint8_t g_next[aarvis::fuzz::kMaxW * aarvis::fuzz::kMaxH];

void fail_if(bool bad) {
  if (bad) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (!aarvis::fuzz::take_image(data, size, g_in)) return 0;
  const int w = g_in.width;
  const int h = g_in.height;
  trk::TrackerConfig cfg;
  cfg.levels = 1 + g_in.knobs[0] % trk::kMaxLevels;
  cfg.max_iterations = 1 + (g_in.knobs[0] >> 2U) % 30;
  cfg.illumination =
      (g_in.knobs[1] & 1U) != 0U ? trk::Illumination::GainBias : trk::Illumination::None;
  cfg.use_drogue_mask = (g_in.knobs[1] & 2U) == 0U;
  if (!g_tracker.configure(cfg)) return 0;

  const trk::RoiF roi{g_in.roi[0], g_in.roi[1], g_in.roi[2], g_in.roi[3]};
  const trk::InitStatus s = g_tracker.init(img::ConstImageU8(g_in.pixels, w, h), roi);
  if (s != trk::InitStatus::Ok) {
    fail_if(g_tracker.tracking());
    return 0;
  }
  fail_if(g_tracker.levels_used() < 1 || g_tracker.levels_used() > cfg.levels);

  // Next frame: the pixels shifted by (sx, sy) in -4..3, edges clamped.
  const int sx = static_cast<int>(g_in.knobs[2] & 7U) - 4;
  const int sy = static_cast<int>((g_in.knobs[2] >> 3U) & 7U) - 4;
  for (int y = 0; y < h; ++y) {
    const int yy = y - sy < 0 ? 0 : (y - sy >= h ? h - 1 : y - sy);
    for (int x = 0; x < w; ++x) {
      const int xx = x - sx < 0 ? 0 : (x - sx >= w ? w - 1 : x - sx);
      g_next[y * w + x] = g_in.pixels[yy * w + xx];
    }
  }
  // At times a frame of another size: must be refused as BadFrame.
  const bool resized = (g_in.knobs[2] & 0xC0U) == 0xC0U && w > 2;
  const trk::TrackResult r = g_tracker.step(img::ConstImageU8(g_next, resized ? w - 2 : w, h));
  if (resized) fail_if(!r.lost);
  fail_if(r.levels_used > cfg.levels);
  int total = 0;
  for (int j = 0; j < trk::kMaxLevels; ++j) {
    fail_if(r.iterations[j] < 0 || r.iterations[j] > cfg.max_iterations);
    total += r.iterations[j];
  }
  fail_if(total > cfg.levels * cfg.max_iterations);
  if (!r.lost) {
    using aarvis::fuzz::finite;
    fail_if(!finite(r.roi.x) || !finite(r.roi.y) || !finite(r.roi.width) || !finite(r.roi.height));
    fail_if(r.roi.width <= 0 || r.roi.height <= 0);
    for (float v : r.p) fail_if(!finite(v));
    for (int j = 0; j < r.levels_used; ++j) fail_if(!finite(r.mae[j]));
    fail_if(!finite(r.mae_coarse) || !finite(r.in_image_share) || !finite(r.gain) ||
            !finite(r.bias));
  }
  return 0;
}
