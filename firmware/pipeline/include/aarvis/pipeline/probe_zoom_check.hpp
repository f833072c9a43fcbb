#pragma once
// Probe zoom check: has the image been scaled about its centre?
//
// Why: an ISP crop or scaler set wrong, a zoom ring that slipped, focus
// breathing: the drogue is scaled, so is the range (8 % at about 4 m:
// 29.5 cm, tests/faults/corrupt scale-long), while the probe's outline
// mostly stays in place. A probe pointing near the image centre has its
// sides on lines through the centre, which a zoom maps onto themselves, so
// ProbeOutlineMonitor's share of points in place hardly moves (0.75 at 8 %).
//
// What is compared: the probe's own image just inside its outline. A zoom z
// moves an outline point q to c + (1 + z)(q - c), c the image centre: its
// edge (outward unit normal v, from the mask's first moment) by
// z (q - c) . v px, u = z (q - c) . v / (n . v) steps along its search
// direction n; the probe's pattern moves with it. So the frame at k steps
// inward from the learned edge shows what the reference showed at k + u.
// Per point, the reference profile r_k (k = 0.. inward from the first
// sample inside the learned edge) gives both hypotheses for the frame's
// samples c_j at k = max(0, -u) + j, j < kProfile: zoomed, c_j ~
// r(max(0, u) + j); not, c_j ~ r(max(0, -u) + j) (linear between samples).
// Only the probe lies there in a clean frame, never the drogue or the sky,
// so the background cannot pose as a zoom (a test of the outline's edges,
// with the drogue's rim and hub behind the tip, refused clean frames under
// a dark sky: docs/notes.md).
//
// Reference: each sample's mean over the first kLearnFrames frames checked
// after ProbeOutlineMonitor set its reference (frames whose outline was in
// place), on the mask and in the image, up to kProfileLength samples.
// Score of a zoom: samples centred per point (an offset per point), one
// gain over all points (exposure), fitted to each hypothesis by least
// squares (a negative gain explains nothing); F = (SSE_none - SSE_zoom) /
// (SSE_zoom / dof), dof = points (kProfile - 1) - 1, the residual at least
// kMinResidualVariance per degree of freedom. Scored on a kZoomStep grid,
// kMinZoom <= |z| <= kMaxZoom, over the points z moves kMinShift steps
// (kMinPoints at least). Zoomed when a zoom scores kMinScore.
// Measured (docs/integrity.md): 76 clean simulator runs (every sky and
// background, the four drogue designs, noise x0-x5, exposure x0.5-x3,
// k1 = -0.3) scored at most 31; an 8 % zoom 333 or more, a zoom out
// of 8 % 797; a zoom growing 0.2 % a frame reaches kMinScore at 2.0 %.
// The zoom reported is the best fit among those that score (the scores of
// different zooms compare different samples); a hint, not a measurement: a
// zoom in uncovers the background at the tip, which a zoom out's profile
// may fit (it reads high by about a fifth on the simulator).
// Not seen: a zoom too small to move kMinPoints points kMinShift steps
// (under about 3 % for a probe tip 60-70 px from the centre); a probe with
// no pattern inside its outline (both hypotheses alike: the score stays
// near 0); a zoom present while the reference was learned.
// Assumes: the probe's image is still between frames, up to one gain and
// an offset per point (its shading changes slowly against the approach).
// Bounded: kMaxPoints x kProfileLength reads, then kZooms x kMaxPoints x
// kProfile samples of arithmetic per frame (0.56 million instructions on
// y-400, 81 profiles); no heap.
#include <cstdint>

#include "aarvis/imaging/image.hpp"

namespace aarvis::pipeline {

// A point on the probe mask's outline (ProbeOutlineMonitor's).
struct ProbeOutlinePoint {
  static constexpr int kNotLearned = -128;
  std::int16_t x = 0;
  std::int16_t y = 0;
  std::int8_t dx = 0;  // outward normal, a unit step of the 8-neighbourhood
  std::int8_t dy = 0;
  std::int8_t learned = kNotLearned;  // learned edge offset along the normal (steps)
  std::int8_t depth = 0;              // mask pixels inward along the normal
  float normal_x = 0.0F;              // the outline's own outward unit normal
  float normal_y = 0.0F;
};

class ProbeZoomCheck {
 public:
  static constexpr int kMaxPoints = 256;
  static constexpr int kLearnFrames = 10;
  static constexpr int kProfile = 6;         // samples compared per point
  static constexpr int kProfileLength = 24;  // reference samples per point, at most
  static constexpr float kZoomStep = 0.01F;
  static constexpr int kFirstStep = 2;  // kMinZoom = 2 %
  static constexpr int kLastStep = 20;  // kMaxZoom = 20 %
  static constexpr int kZooms = 2 * (kLastStep - kFirstStep + 1);
  static constexpr float kMinShift = 2.0F;  // steps the zoom moves the edge
  static constexpr float kMinAlong =
      0.7F;  // px a search step moves along the edge's normal, at least
  static constexpr int kMinPoints = 6;
  static constexpr float kMinResidualVariance = 1.0F;  // grey levels^2
  static constexpr float kMinScore = 100.0F;

  // Not checking (no reference).
  void clear() noexcept;
  // A new reference: the learned points of `outline` (up to kMaxPoints), for
  // frames of width x height. Learning the profiles starts.
  void start(const ProbeOutlinePoint* outline, int count, int width, int height) noexcept;
  // One checked frame; `outline_in_place`: the share test passed (only such
  // frames are learned). Returns zoomed.
  bool observe(imaging::ConstImageU8 frame, bool outline_in_place) noexcept;

  bool active() const noexcept { return active_; }
  bool learning() const noexcept { return active_ && frames_ < kLearnFrames; }
  int points() const noexcept { return count_; }  // outline points a zoom can move kMinShift
  // Of the last frame scored: the best zoom (0 if none scored above 0) and
  // its score.
  float zoom() const noexcept { return zoom_; }
  float score() const noexcept { return score_; }
  bool zoomed() const noexcept { return score_ >= kMinScore; }
  // The zoom of grid index z (0 .. kZooms-1): -kMinZoom, +kMinZoom, -...
  static float zoom_of(int z) noexcept;

 private:
  struct Profile {
    std::int16_t x = 0;  // the first sample (inside the learned edge)
    std::int16_t y = 0;
    std::int8_t dx = 0;  // inward step
    std::int8_t dy = 0;
    std::int8_t length = 0;
    float lever = 0.0F;  // steps a unit zoom moves the edge outward
    float mean[kProfileLength] = {};
  };
  // The score of zoom z; `fit`: the frame's correlation with its hypothesis.
  // (on the frame's lines, read into line_ first).
  float score_of(int z, float* fit) const noexcept;

  Profile profiles_[kMaxPoints];
  float line_[kMaxPoints][kProfileLength] = {};  // the frame along each profile
  int count_ = 0;
  int frames_ = 0;
  bool active_ = false;
  float zoom_ = 0.0F;
  float score_ = 0.0F;
};

}  // namespace aarvis::pipeline
