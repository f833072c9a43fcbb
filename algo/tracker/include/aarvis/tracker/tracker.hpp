#pragma once
// HMPMR-ICIA drogue tracker (paper sections 4.2 and 4.4).
//
// Hierarchical multi-parametric, multi-resolution inverse compositional image
// alignment of a template T (the drogue ROI handed over by detection) in each
// incoming frame. Warp, in frame pixels (pixel-corner coordinates):
//   x' = (1 + p1) * (x - c0) + c0 + (p2, p3),
// where c0 is the centre of the template's ROI and x a template point at its
// initial position in the frame: W = [[1+p1, 0, p2], [0, 1+p1, p3], [0, 0, 1]]
// acting on coordinates centred at c0 (centring decouples scale from
// translation; W = identity right after init, as in the paper).
//
// Levels j = L-1 .. 1 estimate (p2, p3), level 0 estimates (p1, p2, p3);
// parameters pass between levels by eq. 10 (p1 kept, p2, p3 doubled: exact
// here because the 2x2 box pyramid halves pixel-corner coordinates exactly).
// Memory is fixed: a Tracker holds every buffer (see kTrackerBytes), so the
// firmware creates one static instance. No heap, no exceptions, every loop
// bounded: a step does at most levels x max_iterations iterations, each over
// at most kMaxTemplatePixels pixels.
#include <cstdint>

#include "aarvis/imaging/image.hpp"
#include "aarvis/imaging/pyramid.hpp"

namespace aarvis::tracker {

inline constexpr int kMaxLevels = 4;
// Template cap: the template is built at pyramid base level b, the smallest
// b (0..kMaxBaseLog2) at which max(ROI width, height) / 2^b <= this side. A
// 300 px drogue is tracked from the half-resolution level, a 1000 px one from
// 1/8. Precision in frame pixels is then 2^b times the base-level precision.
inline constexpr int kMaxTemplateSide = 160;
inline constexpr int kMaxBaseLog2 = 3;
// Template pyramid capacity (base level): the cap plus the origin alignment.
inline constexpr int kTemplateCapacitySide = kMaxTemplateSide + 8;
inline constexpr int kMaxTemplatePixels = kTemplateCapacitySide * kTemplateCapacitySide;
// Image pyramid capacity (base level) over the predicted ROI neighbourhood.
inline constexpr int kMaxRegionSide = 512;
// The coarsest level keeps at least this many template pixels per side; the
// level count is reduced at init for small ROIs (reported as levels_used).
inline constexpr int kMinCoarseSide = 8;

struct RoiF {
  float x = 0;  // top-left, frame pixels (pixel-corner convention)
  float y = 0;
  float width = 0;
  float height = 0;
};

enum class Criterion : std::uint8_t {
  None = 0,
  MaeCoarse,       // MAE at the coarsest level > thr_mae (thrA)
  RoiJump,         // |dx| or |dy| of the ROI position > thr_jump_px (thrB)
  RoiScaleJump,    // |d width| of the ROI > thr_jump_width_px (thrB, scale)
  InImageShare,    // share of template pixels used < thr_in_image (thrC)
  Diverged,        // non-finite or absurd warp (scale outside [1/4, 4] of init)
  NotInitialised,  // step() without a successful init (or after a loss)
  InitFailed,      // init() refused the frame or ROI
  BadFrame,        // step() frame empty or not the size given at init
};
// Bit (1 << Criterion) of every criterion that fired, in TrackResult::fired.
constexpr std::uint8_t criterion_bit(Criterion c) noexcept {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(c));
}

enum class StopReason : std::uint8_t {
  NotRun = 0,
  SmallStep,      // ||dp|| <= eps
  MaeStalled,     // MAE did not decrease for mae_patience iterations (best p kept)
  MaxIterations,  // max_iterations reached
  TooFewPixels,   // fewer usable pixels than kMinPixels (out of view, occluded)
  Singular,       // Hessian of the used pixels not invertible
};

enum class Illumination : std::uint8_t {
  None = 0,  // plain brightness constancy (the paper)
  GainBias,  // per-iteration gain and bias fitted over the used pixels
};

enum class InitStatus : std::uint8_t { Ok = 0, BadConfig, BadFrame, BadRoi, TooSmall, TooFlat };

struct TrackerConfig {
  int levels = 3;                  // pL
  float thr_mae = 50.0f;           // thrA, grey levels
  float thr_jump_px = 8.0f;        // thrB, x / y
  float thr_jump_width_px = 5.0f;  // thrB, width
  float thr_in_image = 0.15f;      // thrC
  float eps = 1e-5f;               // ||dp|| stopping threshold (level units)
  int max_iterations = 100;        // per level, 1..100
  // Level 0 (full resolution, the dominant cost: 3.0 M aarch64 instructions
  // an iteration at the template cap, docs/results/target-budget.md) only
  // refines what the coarser levels found: its own cap, 1..100; 0 = the
  // same as max_iterations.
  int finest_max_iterations = 0;
  int mae_patience = 10;           // iterations without MAE decrease
  bool use_drogue_mask = true;     // M (false: all ROI pixels, weight 1)
  bool use_probe_mask = true;      // P (needs set_probe_mask)
  Illumination illumination = Illumination::GainBias;
  // Hessian from the pixels used in each iteration (true) or the template's
  // precomputed one (false: cheaper, biased when P or the border cut pixels).
  bool hessian_from_used_pixels = true;
  float mask_sigma = 0.5f;     // Gaussian of M: sigma = mask_sigma * max(w, h)
  float search_margin = 0.5f;  // image pyramid over ROI +- margin * max(w, h)
  // Levels above the base by the [1 3 3 1] filter (imaging::downsample_by_2_smooth)
  // instead of the 2x2 box: less aliasing, a wider coarse-level basin.
  bool smooth_pyramid = true;
  // Template pixels that lie on P at init are not stored (beyond the paper:
  // a template taken while the probe covers the drogue would otherwise carry
  // probe pixels that match nothing once the drogue moves). The in-image
  // share (thrC) still counts them, as occluded.
  bool exclude_probe_from_template = true;
  // Multi-parametric by information (beyond the paper): level 0 estimates
  // the scale p1 only when at least this share of the template's level-0
  // pixels is usable (inside the image and off P) on the frame; below it, the
  // scale is held and level 0 estimates (p2, p3), like the coarser levels.
  // A partial view constrains the scale poorly (moderate approach: -3 % at
  // 70 % occlusion). 0 always estimates the scale (the paper). Not higher:
  // a scale held through a long half-occluded spell drifts from the truth and
  // trips thrB's width test when it is estimated again.
  float min_share_for_scale = 0.5f;
  // Constant-velocity prediction (beyond the paper): each frame starts from
  // the last warp plus the last frame-to-frame change, and thrB compares the
  // ROI with that prediction. A straight move at 2 m/s and 4 m range is
  // 9 px per frame at 60 Hz, above thrB = 8 px from the last ROI, while a
  // wrong lock still jumps away from the predicted path. false: the paper
  // (start from the last warp, thrB against the last ROI).
  bool constant_velocity = true;
  // P is dilated by this many pixels (3x3 max, 0..3) at every level when it
  // is set (beyond the paper): a bilinear sample or a [1 3 3 1]-smoothed
  // level pixel next to the probe carries probe grey; with the exact mask the
  // scale collapsed by 4 % at 45-60 % occlusion (moderate approach).
  int probe_dilate_px = 1;
  // thrB in base-level pixels (beyond the paper): the thresholds are
  // multiplied by 2^base_log2. The paper's 8 / 5 px fit its ~100-200 px
  // drogue tracked at full resolution; a 400 px drogue is tracked from 1/4
  // resolution, where its width jitters by 2-4 frame px between frames.
  bool thr_jump_in_base_pixels = true;
  // Level 0 also holds the scale when the usable pixels constrain it this
  // much worse than the whole template does: the ratio of the p1 variances
  // (inverse Hessian, used pixels / all template pixels) above this holds
  // it. 0 disables the test (the share test above still applies).
  float max_scale_variance_ratio = 0.0f;
  // thrA under GainBias (beyond the paper): MAE^jmax is the coarsest level's
  // residual with the photometric gain (I ~ gain T + bias) held within this
  // factor of the last accepted frame's, the bias refitted for that gain; the
  // free fit (which aligns) is unchanged. Exposure changes are slow
  // at 60 Hz, an appearance change is sudden: unbounded, the fitted gain
  // collapses to its clamp and explains any change away (the residual is then
  // at most about the template's own mean absolute deviation, ~31 grey at the
  // coarsest level of the simulator's drogue, under thrA = 50). Equals the
  // free fit's MAE whenever that fit stays in the bands. 0: the free fit's
  // MAE (no band); otherwise >= 1.
  float mae_photometric_band = 1.25f;
};

struct TrackResult {
  bool lost = true;                                 // L
  Criterion criterion = Criterion::NotInitialised;  // first that fired
  std::uint8_t fired = 0;                           // criterion_bit() of all that fired
  RoiF roi{};                                       // ROI in the frame (valid iff !lost)
  float p[3] = {0, 0, 0};                           // p1 (scale - 1), p2, p3 (frame px)
  float mae[kMaxLevels] = {};                       // final MAE per level (grey levels)
  float mae_coarse = 0;      // MAE^jmax, thrA's (mae_photometric_band; mae[] is the fit's)
  float in_image_share = 0;  // template pixels inside image and outside P
  int iterations[kMaxLevels] = {};
  StopReason stop[kMaxLevels] = {};
  int levels_used = 0;
  int base_log2 = 0;                // pyramid level of tracker level 0
  bool probe_mask_applied = false;  // P set, enabled and of the frame's size
  bool scale_estimated = false;     // level 0 estimated p1 (see min_share_for_scale)
  float scale_variance_ratio = 0;   // var(p1) used pixels / whole template, first iteration
  float jump_xy_px = 0;             // thrB quantities: |ROI - reference| in x/y (max) and width
  float jump_width_px = 0;          // (reference: the prediction, or the last valid ROI)
  float gain = 1;                   // illumination at level 0 (GainBias)
  float bias = 0;
  float mae_gain = 1;  // photometric model of mae_coarse (coarsest level, banded)
  float mae_bias = 0;
};

class Tracker {
 public:
  explicit Tracker(const TrackerConfig& config) noexcept;

  // Replaces the configuration (takes effect at the next init()).
  bool configure(const TrackerConfig& config) noexcept;
  const TrackerConfig& config() const noexcept { return config_; }

  // Probe mask P: nonzero = probe pixel; same size as the frames. An empty
  // view clears it. False (mask cleared) if larger than kMaxFrame*.
  bool set_probe_mask(imaging::ConstImageU8 mask) noexcept;

  // Template init from frame and ROI (detection hand-over): crops T, builds M,
  // the pyramids and per level the steepest-descent images and Hessians.
  InitStatus init(imaging::ConstImageU8 frame, const RoiF& roi) noexcept;
  // Template refresh while tracking: init() at the tracked ROI that keeps the
  // constant-velocity state (scaled to the new template), so a fast-moving
  // drogue does not trip thrB on the frame after the refresh.
  InitStatus refresh(imaging::ConstImageU8 frame, const RoiF& roi) noexcept;

  // One tracking step on the next frame. After a loss, the tracker waits for
  // init() (step() reports NotInitialised).
  TrackResult step(imaging::ConstImageU8 frame) noexcept;

  bool tracking() const noexcept { return tracking_; }
  int levels_used() const noexcept { return levels_; }
  int base_log2() const noexcept { return base_log2_; }
  int template_pixels(int level) const noexcept;  // active pixels (M > 0)

  // Test hook (also used by the benchmark): sets the current warp (p in
  // frame pixels, as in TrackResult::p), as if the previous frame had ended
  // there, and makes that the previous ROI of the jump criterion.
  void set_warp(float p1, float p2, float p3) noexcept;

  // Eq. 10: parameters of level j (p1, p2, p3 in level-j pixels) to level j-1.
  static void propagate_to_finer(const double in[3], double out[3]) noexcept;

  static constexpr int kMinPixels = 16;

 private:
  struct LevelTemplate {
    int offset = 0;  // into the flat pixel arrays
    int count = 0;
    int excluded = 0;  // pixels with M > 0 left out because P covered them at init
    double h[6] = {};  // precomputed Hessian (upper triangle of (p1, p2, p3))
    double m_sum = 0;
  };
  struct LevelRun {
    float mae = 0;
    int iterations = 0;
    StopReason stop = StopReason::NotRun;
    int used = 0;
    float gain = 1;
    float bias = 0;
    // thrA's residual and model (T ~ a I + c, template units) at the coarsest
    // level, the gain banded about a_ref_; equal to mae / the free fit otherwise.
    float mae_band = 0;
    double a_band = 1.0;
    double c_band = 0.0;
  };

  // Runs ICIA at level j on pl (level-j parameters), in place; at level 0
  // the scale is estimated only if enough pixels are usable (scale_used).
  LevelRun run_level(int j, double pl[3], bool* scale_used = nullptr,
                     float* variance_ratio = nullptr) noexcept;
  // Warps the template with pl, samples the level image, fits gain and bias if
  // enabled and accumulates the Gauss-Newton system. Returns the used count.
  int evaluate(int j, const double pl[3], LevelRun* run, double h[6], double rhs[3]) noexcept;
  RoiF roi_of(double s, double tx, double ty) const noexcept;
  bool probe_active() const noexcept;

  TrackerConfig config_;
  bool tracking_ = false;
  bool probe_set_ = false;
  int levels_ = 0;
  int base_log2_ = 0;
  // Template geometry (frame pixels).
  float roi_w_ = 0;
  float roi_h_ = 0;
  double c0x_ = 0;
  double c0y_ = 0;
  int frame_w_ = 0;
  int frame_h_ = 0;
  int probe_w_ = 0;
  int probe_h_ = 0;
  // Current warp in frame pixels: p1 (scale - 1), p2, p3 (centre shift).
  double p_[3] = {0, 0, 0};
  // Last frame-to-frame change of p (constant_velocity), valid if have_v_.
  double v_[3] = {0, 0, 0};
  bool have_v_ = false;
  // Smoothed per-frame change of p1 (followed while the scale is held) and
  // whether the last frame held it.
  double scale_rate_ = 0;
  bool scale_held_ = false;
  RoiF last_roi_{};
  // thrA's photometric model of the last accepted frame at the coarsest
  // level (T ~ a I + c, a = 1 / gain): a_ref_ is the centre of the gain band.
  double a_ref_ = 1.0;
  double c_ref_ = 0.0;
  LevelTemplate lt_[kMaxLevels];

  // Flat per-pixel template arrays over all levels (structure of arrays):
  // centred coordinates in level pixels, T, M, gradient and scale SD image.
  static constexpr int kPixelCapacity = static_cast<int>(
      imaging::detail::pyramid_capacity(kTemplateCapacitySide, kTemplateCapacitySide, kMaxLevels));
  float px_[kPixelCapacity] = {};
  float py_[kPixelCapacity] = {};
  float pt_[kPixelCapacity] = {};
  float pm_[kPixelCapacity] = {};
  float pgx_[kPixelCapacity] = {};
  float pgy_[kPixelCapacity] = {};
  float pgs_[kPixelCapacity] = {};
  // Per-iteration scratch: warped image values, usable flag.
  float warped_[kMaxTemplatePixels] = {};
  std::uint8_t used_[kMaxTemplatePixels] = {};

  imaging::PyramidF<kTemplateCapacitySide, kTemplateCapacitySide, kMaxLevels> tpl_;
  imaging::FixedImage<float, kTemplateCapacitySide, kTemplateCapacitySide> mask_a_;
  imaging::FixedImage<float, kTemplateCapacitySide, kTemplateCapacitySide> mask_b_;
  imaging::FixedImage<float, kTemplateCapacitySide, kTemplateCapacitySide> grad_x_;
  imaging::FixedImage<float, kTemplateCapacitySide, kTemplateCapacitySide> grad_y_;
  imaging::PyramidF<kMaxRegionSide, kMaxRegionSide, kMaxLevels> img_;
  imaging::MaskPyramidU8<imaging::kMaxFrameWidth, imaging::kMaxFrameHeight,
                         kMaxBaseLog2 + kMaxLevels>
      probe_;
};

}  // namespace aarvis::tracker
