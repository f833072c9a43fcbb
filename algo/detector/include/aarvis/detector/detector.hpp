#pragma once
// Drogue detection (paper 4.3): NCC template matching on half-resolution
// Sobel edge images, verified by the drogue's dark centre, with a whole-image
// segmentation fallback.
//
// Pipeline of detect(frame) (frame W x H, half resolution w = W/2, h = H/2):
//  1. half-resolution grey image (2x2 mean), its Sobel edge image E0 and the
//     edge pyramid E1..E4 (2x2 mean each), with integral images of E and E^2
//     at every level;
//  2. per template k: exhaustive zero-mean NCC over every position at the
//     template's coarse level Lk (the coarsest level where its shorter side is
//     still >= coarse_min_side), the best candidates_per_template local maxima
//     kept, each refined in a (2 refine_radius + 1)^2 window at every finer
//     level down to its final level Fk (the finest level where its longer side
//     is <= final_max_side; 0 for templates up to that size). The score at Fk
//     is the template's score; the best template wins if its score > cc_thr;
//  3. verification of up to max_verify candidates above cc_thr: the dark
//     centre (pixels < dark_threshold, probe pixels excluded) segmented in the
//     ROI with fixed-capacity connected-region tables; accepted if its area is
//     in range, it is circular and centred in the ROI, and the drogue's rim
//     shows as edges on a circle of drogue_to_centre_ratio times its radius;
//  4. fallback if TM found nothing or no candidate verified: the whole
//     half-resolution image segmented, the same tests without the location
//     test; the ROI is the square of side drogue_to_centre_ratio x the centre
//     diameter around the blob.
// Occlusion (beyond the paper): boundary pixels next to the probe mask or the
// image border are not taken as contour; a region with such pixels is tested
// by a circle fit of its free contour (residual, visible fraction of the
// fitted disc), so a centre that is at least half visible still verifies.
//
// Work bound: the template-matching work depends only on the template sizes
// and the frame size, never on pixel values (worst_case_macs()); segmentation
// and region tests are O(pixels) with fixed tables. See README.md.
//
// Memory: every buffer is a member with fixed capacity (a Detector is ~12.2 MB:
// create one static instance at init). detect() allocates nothing.
#include <cstddef>
#include <cstdint>

#include "aarvis/detector/regions.hpp"
#include "aarvis/detector/types.hpp"
#include "aarvis/imaging/image.hpp"

namespace aarvis::detector {

// Workspace of extract_dark_centre_contour(): a region table and a label
// image of the largest frame (~2.8 MB: static storage only, e.g. the member
// of a Detector, never a local).
struct ContourWorkspace {
  RegionTable table;
  imaging::FixedImage<std::uint16_t, imaging::kMaxFrameWidth, imaging::kMaxFrameHeight> labels;
};

struct DetectorConfig {
  // --- template matching
  float cc_thr = 0.45F;             // found if best NCC > cc_thr (paper: ccThr)
  int coarse_min_side = 6;          // coarse level: template's shorter side >= this
  int final_max_side = 64;          // final level: template's longer side <= this
  int candidates_per_template = 3;  // 1..kMaxCandidatesPerTemplate
  int refine_radius = 1;            // 0..kMaxRefineRadius, per level
  float min_edge_stddev = 1.0F;     // flat window / template below this: score 0
  int edge_blur = 1;                // box blur radius on E0 (0..2): scale tolerance
  int max_verify = 3;               // candidates above cc_thr verified, best first
  // A second drogue-shaped candidate overlapping the chosen one (centres
  // 0.5 .. 1 side apart) above this fraction of cc_thr makes the detection
  // ambiguous. Distinct candidates in the eval scenarios score at most 0.35
  // (0.78 x cc_thr); a drogue 40 % under a copy of itself scored 0.447.
  float second_drogue_cc_ratio = 0.9F;
  // --- dark-centre verification
  int dark_threshold = 60;              // dark centre: grey < this (paper: fixed)
  int dark_threshold_low = 38;          // second try if the first fails (0: none), for
                                        // dim scenes where struts fall below the first
  float drogue_to_centre_ratio = 2.5F;  // drogue diameter / dark-centre diameter
  float area_min_ratio = 0.35F;         // TM: centre area / expected, lower bound
  float area_max_ratio = 2.2F;          //     upper bound (expected from ROI side)
  float max_aspect = 1.4F;              // fitted rectangle: long / short side
  float min_fill = 0.6F;                // fitted rectangle: area / (w h)
  float max_fill = 0.88F;
  float centre_tolerance = 0.15F;     // TM: |centre - ROI centre| / ROI side
  float max_fit_residual = 0.08F;     // circle fit: RMS radial residual / radius
  float min_fit_residual_px = 0.5F;   //   ... or this many pixels for small centres
  float min_visible_fraction = 0.5F;  // occluded: visible / fitted disc area
  float min_disc_fill = 0.8F;         // occluded: dark / unmasked pixels in disc
  float min_rim_coverage = 0.7F;      // share of rim directions with a radial edge
  int rim_edge_min = 8;               // radial gradient (Sobel L1 / 4) of a rim edge
  // --- fallback (full-resolution pixels)
  bool fallback_enabled = true;
  float min_centre_diameter = 10.0F;
  float max_centre_diameter = 180.0F;
  // The fallback covers drogues between and somewhat beyond the bank's
  // scales (beyond the paper, found by the robustness sweep): with a bank, its smallest
  // centre diameter is also at least the smallest template's side /
  // drogue_to_centre_ratio / fallback_bank_margin. Small dark squares of
  // hangar clutter (a 10.8 px "centre", a 27 px drogue ~24 m away while the
  // bank spans 94..278 px) pass the circle fit at that size (0.5 px residual
  // at a 2.7 px half-resolution radius) and the rim test. 0: no bank bound.
  float fallback_bank_margin = 1.5F;
};

enum class Method : std::uint8_t { None, TemplateMatch, Fallback };

enum class Reject : std::uint8_t {
  None,            // accepted (or not tried)
  BadInput,        // frame empty, odd-sized or beyond capacity
  NoTemplates,     // TM skipped: empty bank
  BelowCcThr,      // best NCC <= cc_thr
  NoDarkRegion,    // no dark pixels / region in the searched area
  AreaOutOfRange,  // area condition
  NotCircular,     // shape condition (rectangle aspect / fill, or circle fit)
  NotCentred,      // location condition (TM only)
  TooOccluded,     // less than min_visible_fraction of the centre visible
  NoRim,           // no drogue rim around the dark centre
  TooManyRegions,  // label table full: the image is too fragmented to trust
  Ambiguous,       // a second, distinct candidate verified too: which is the drogue?
};

const char* to_string(Method m) noexcept;
const char* to_string(Reject r) noexcept;

struct Detection {
  bool found = false;
  Method method = Method::None;
  imaging::Rect roi;  // full-resolution drogue square; may extend past the image
  // Dark centre (full-resolution pixel coordinates, pixel centres at integers).
  float centre_x = 0.0F;
  float centre_y = 0.0F;
  float centre_radius = 0.0F;
  bool centre_occluded = false;  // verified by the partial-contour path
  float rim_coverage = 0.0F;
  // Template matching.
  float best_score = 0.0F;  // best NCC over all templates, in [-1, 1]
  int best_template = -1;
  float template_scores[kMaxTemplates] = {};  // best NCC per template
  int template_count = 0;
  // Why a path did not give the result (None if it did or was not run).
  Reject tm_reason = Reject::None;
  Reject fallback_reason = Reject::None;
};

// Work counters of the last detect(), for tests and the benchmark.
struct WorkStats {
  std::int64_t ncc_macs = 0;       // template x window multiply-adds
  std::int64_t ncc_positions = 0;  // NCC scores evaluated
  std::int64_t segmented_pixels = 0;
  std::int64_t region_scan_pixels = 0;  // pixels visited by region shape tests
  int regions = 0;
};

namespace detail {
// Pixels of a 5-level pyramid of a w x h image, each level (w >> l + extra) x
// (h >> l + extra).
constexpr std::size_t level_cells(int w, int h, int extra) noexcept {
  std::size_t n = 0;
  for (int l = 0; l < kPyramidLevels; ++l) {
    n += static_cast<std::size_t>((w >> l) + extra) * static_cast<std::size_t>((h >> l) + extra);
  }
  return n;
}
}  // namespace detail

class Detector {
 public:
  explicit Detector(const DetectorConfig& config) noexcept;

  // Re-configures in place (init time): applies config, empties the bank and
  // clears the probe mask. Use this, not assignment from a temporary: a
  // Detector is ~12.2 MB and a temporary would live on the stack.
  void configure(const DetectorConfig& config) noexcept;

  const DetectorConfig& config() const noexcept { return config_; }

  // Init: stores the edge pyramid of a grey template cropped from a
  // full-resolution frame (the drogue's bounding square). Returns false if the
  // bank is full, the template is larger than kMaxTemplateSide, smaller than
  // 2 * coarse_min_side pixels, or flat (its edge image has no contrast).
  bool add_template(imaging::ConstImageU8 grey_template) noexcept;
  int template_count() const noexcept { return count_; }
  void clear_templates() noexcept { count_ = 0; }
  // Levels chosen for template k (coarse search, final score).
  int coarse_level(int k) const noexcept;
  int final_level(int k) const noexcept;

  // Probe mask P, frame-sized, nonzero = probe pixel. Copied (max-downsampled
  // to half resolution). Used on frames of the mask's size only. An empty view
  // clears it. Returns false if larger than the frame capacity.
  bool set_probe_mask(imaging::ConstImageU8 mask) noexcept;

  // Upper bound of the NCC multiply-adds of one detect() on a frame of the
  // given full-resolution size with the current bank. It depends on sizes
  // only: the exhaustive coarse search does its share on every frame, the
  // refinement at most candidates_per_template x (2 r + 1)^2 windows per level.
  std::int64_t worst_case_macs(int frame_width, int frame_height) const noexcept;

  // One detection on a full-resolution grey frame (even width and height,
  // at most kMaxFrameWidth x kMaxFrameHeight).
  Detection detect(imaging::ConstImageU8 frame) noexcept;

  const WorkStats& last_work() const noexcept { return work_; }

  // extract_dark_centre_contour() (below) on this detector's own workspace:
  // two detectors share no state.
  int extract_dark_centre_contour(imaging::ConstImageU8 frame, const imaging::Rect& roi,
                                  int threshold, ContourPoint* out, int capacity,
                                  imaging::ConstImageU8 probe_mask = {}) noexcept;

  // Half-resolution edge image of the last frame (for tools and tests).
  imaging::ConstImageU8 last_edges() const noexcept { return edge_[0]; }

 private:
  static constexpr int kHalfW = imaging::kMaxFrameWidth / 2;  // half-resolution capacity
  static constexpr int kHalfH = imaging::kMaxFrameHeight / 2;
  static constexpr int kTplHalf = kMaxTemplateSide / 2;
  // Edge pyramid of one template: level l is (w0 >> l) x (h0 >> l), packed.
  static constexpr int kTplPixels = kTplHalf * kTplHalf * 4 / 3 + kPyramidLevels * kTplHalf;

  struct TemplateLevel {
    int width = 0;
    int height = 0;
    int offset = 0;           // into Template::pixels
    std::int64_t sum = 0;     // sum T
    std::int64_t sum_sq = 0;  // sum T^2
  };
  struct Template {
    int full_width = 0;
    int full_height = 0;
    int coarse = 0;
    int final_level = 0;
    TemplateLevel level[kPyramidLevels];
    std::uint8_t pixels[kTplPixels] = {};
  };
  struct Candidate {
    float score = 0.0F;
    int x = 0;  // position at `level`
    int y = 0;
    int level = 0;
    int templ = -1;
  };
  struct RegionVerdict {
    bool ok = false;
    Reject reason = Reject::NoDarkRegion;
    float cx = 0.0F;  // half-resolution pixels
    float cy = 0.0F;
    float radius = 0.0F;
    bool occluded = false;
    float rim = 0.0F;
  };

  float ncc_at(const Template& t, int level, int x, int y) noexcept;
  void search_template(int k) noexcept;
  RegionVerdict verify_area(const imaging::Rect& area, bool tm) noexcept;
  // True if a TM candidate other than `chosen`, distinct from roi_half (half
  // resolution), verifies as a drogue too.
  bool second_drogue(int chosen, const imaging::Rect& roi_half) noexcept;
  RegionVerdict verify_area_at(const imaging::Rect& area, bool tm, int threshold) noexcept;
  RegionVerdict test_region(int label, const imaging::Rect& area, bool tm) noexcept;
  float rim_coverage(float cx, float cy, float radius) const noexcept;
  std::int64_t template_macs(const Template& t, int w, int h) const noexcept;

  DetectorConfig config_;
  WorkStats work_;
  int count_ = 0;
  float fallback_min_diameter_ = 0.0F;  // full resolution, for this detect()
  bool has_mask_ = false;
  int mask_full_w_ = 0;
  int mask_full_h_ = 0;
  bool use_mask_ = false;  // mask matches the current frame

  imaging::FixedImage<std::uint8_t, kHalfW, kHalfH> grey_half_;
  imaging::FixedImage<std::uint8_t, kHalfW, kHalfH> mask_half_;
  // Edge pyramid E0..E4 and integral images of E and E^2 ((w + 1) x (h + 1)
  // per level), packed level after level. The integrals are 32-bit with
  // wrap-around: a window sum is exact modulo 2^32 and every window of at most
  // 256 x 256 pixels sums to less than 2^32 (256 * 256 * 255^2 < 2^32).
  void layout_levels(int w, int h) noexcept;
  void blur_edges(imaging::ImageU8 e) noexcept;
  static constexpr std::size_t kEdgeCells = detail::level_cells(kHalfW, kHalfH, 0);
  static constexpr std::size_t kIntegralCells = detail::level_cells(kHalfW, kHalfH, 1);
  std::uint8_t edge_buf_[kEdgeCells] = {};
  std::uint32_t isum_buf_[kIntegralCells] = {};
  std::uint32_t isq_buf_[kIntegralCells] = {};
  imaging::ImageU8 edge_[kPyramidLevels];
  imaging::ImageView<std::uint32_t> isum_[kPyramidLevels];
  imaging::ImageView<std::uint32_t> isq_[kPyramidLevels];
  // The coarse levels' edges as pixel pairs, e[x] | e[x + 1] << 16, for the
  // exhaustive search's dot products (kernels::ncc_dot_row_pairs).
  std::uint32_t pair_buf_[kEdgeCells] = {};
  imaging::ImageView<std::uint32_t> pair_[kPyramidLevels];
  int levels_ = 0;
  std::uint32_t row_acc_[kHalfW] = {};  // dot products of one row of positions
  std::uint32_t row_s1_[kHalfW] = {};   // its window sums of E and E^2
  std::uint32_t row_s2_[kHalfW] = {};
  float row_score_[kHalfW] = {};  // and its scores
  imaging::FixedImage<std::uint16_t, kHalfW, kHalfH> labels_;
  imaging::FixedImage<std::uint16_t, kHalfW, kHalfH> blur_tmp_;
  RegionTable regions_;
  ContourWorkspace contour_;  // full-resolution labels of extract_dark_centre_contour()

  Template bank_[kMaxTemplates];
  Candidate cand_[kMaxTemplates * kMaxCandidatesPerTemplate];
  int cand_count_ = 0;
};

// Boundary points of the dark centre inside roi (full-resolution frame):
// the dark region (grey < threshold, probe pixels excluded) nearest the ROI
// centre among the sizeable ones. A point is the midpoint between a region
// pixel and a 4-neighbour outside it; points next to the probe mask or the
// image border are left out (they bound the occluder, not the centre). At
// most `capacity` points, evenly subsampled if there are more. Returns the
// number written (0 if no region). All state is in `ws` (the caller's; one
// workspace per concurrent caller). probe_mask is frame-sized (nonzero =
// probe) or empty.
int extract_dark_centre_contour(ContourWorkspace& ws, imaging::ConstImageU8 frame,
                                const imaging::Rect& roi, int threshold, ContourPoint* out,
                                int capacity, imaging::ConstImageU8 probe_mask = {}) noexcept;

}  // namespace aarvis::detector
