#pragma once
// Probe outline monitor: is the image still where the camera put it?
//
// Why: the probe is fixed in front of the camera, so its outline lies on the
// same pixels in every frame. A raster shifted by a DMA offset, a frame
// mirrored or rotated, a lens mount that slips: the drogue in such a frame
// still looks like a drogue (its appearance, rim and centre agree with each
// other), and held for a few tenths of a second such frames were published
// up to 104 cm off (tests/faults/corrupt: raster-shift, rotate, drift,
// flip). The probe's outline moves with the image.
//
// Points: at configure, up to kMaxPoints pixels on the probe mask's boundary
// (mask pixels with a 4-neighbour off the mask), spread evenly along it, each
// with its outward normal rounded to one of 8 directions and its whole
// search window inside the image.
// Step: along a point's normal, |I(p + (s+1) n) - I(p + (s-1) n)| for s in
// [-kReach, kReach]. A point "has an edge" when its strongest step reaches
// kMinStep grey levels (else the background matches the probe there).
// Learning (power-up built-in test): in windows of kLearnFrames frames, a
// point learns the offset s of its strongest step when it came within one
// pixel of the same s on kLearnAgree of them (a mask drawn a few pixels
// loose). The reference is set once at least kMinPoints points learned and
// their offsets fit the mask: o_i = c + d . n_i with |d| <= kMaxMaskShift
// (c: the mask drawn uniformly loose or tight; d: the image shifted against
// it) and kMinFitShare of the points within kMaxFitResidual of that fit
// (else rotated, zoomed, or another scene). So a start on a shifted or
// foreign image does not become the reference. A
// window in which fewer than kMinPoints points ever showed an edge means the
// probe has no contrast at its mask's outline: the monitor turns Off (the
// check cannot run; the pipeline reports it). Inconsistent windows repeat,
// kMaxLearnWindows at most, then Off too.
// Check: a learned point is in place when the strongest step within one
// pixel of its learned offset reaches kMinStep and a third of its window's
// strongest step (the drogue's rim or ribs behind the probe may be
// stronger). Moved: under kMinShare of the learned points are in place
// (the probe went elsewhere, or the frame shows no probe: blank, mid-grey,
// foreign, defocused). Clean runs stayed at 0.65 or more (the closest:
// the drogue's canopy around the probe at contact); the moved images of
// the corrupt catalogue at 0.44 or less (docs/integrity.md).
// Zoom: an image scaled about its centre keeps most of the outline in
// place; ProbeZoomCheck compares the probe's image inside its outline with
// the reference's, from the reference on. Zoomed is Moved too.
// Re-learning: kRelearnAfter Moved frames in a row (with no InPlace between)
// restart learning: a start on a corrupt image, or a camera that moved on its
// mount, would otherwise refuse every later frame. A fault held that long is
// accepted after it (docs/integrity.md states the exposure). Frames refused
// for the zoom alone (their share passes) reset the run instead: the fit to
// the mask bounds the shift a re-learned reference may have
// (kMaxMaskShift), not its zoom, so a zoomed image is never learned as the
// reference; it stays refused while it lasts.
// Bounded: kMaxPoints x (2 kReach + 3) samples per frame, and the zoom
// check's (probe_zoom_check.hpp); no heap.
#include <cstdint>

#include "aarvis/imaging/image.hpp"
#include "aarvis/pipeline/probe_zoom_check.hpp"

namespace aarvis::pipeline {

enum class ProbeOutline : std::uint8_t {
  Off,          // no usable mask outline, no contrast along it, or switched off
  Learning,     // the reference is being learned: the image geometry is not yet verified
  Unmonitored,  // a frame of another size than the mask: not checked
  InPlace,      // the probe's outline is where it was learned
  Moved,        // the outline is off its learned place: the image moved
};

const char* probe_outline_name(ProbeOutline s) noexcept;

class ProbeOutlineMonitor {
 public:
  static constexpr int kMaxPoints = 256;
  static constexpr int kReach = 6;      // px searched each side of the mask's boundary
  static constexpr int kMinStep = 12;   // grey levels for an edge
  static constexpr int kLearnFrames = 10;
  static constexpr int kLearnAgree = 7;
  static constexpr int kMaxLearnWindows = 6;
  static constexpr int kMinPoints = 24;
  static constexpr int kMaxStrongerBy = 3;  // another edge this many times stronger: not in place
  static constexpr float kMinShare = 0.5F;
  static constexpr int kRelearnAfter = 120;  // 2 s at 60 Hz
  static constexpr float kMaxMaskShift = 5.0F;    // px: a mask drawn unevenly (the simulator's: 3.4)
  static constexpr float kMaxFitResidual = 2.0F;  // px
  static constexpr float kMinFitShare = 0.6F;
  static_assert(kMaxPoints <= ProbeZoomCheck::kMaxPoints, "the zoom check takes every point");

  // The mask's boundary points (nonzero = probe). An empty mask, one with
  // fewer than kMinPoints usable boundary points, or enabled = false leaves
  // the monitor Off for good.
  void configure(imaging::ConstImageU8 probe_mask, bool enabled = true) noexcept;
  // One fresh frame. `frame` must have the mask's size (else Unmonitored).
  ProbeOutline observe(imaging::ConstImageU8 frame) noexcept;

  ProbeOutline state() const noexcept { return state_; }
  int points() const noexcept { return count_; }
  int learned_points() const noexcept;
  // Of the last check: learned points with an edge anywhere in their window,
  // and the share of the learned points in place.
  int last_edges() const noexcept { return last_edges_; }
  float last_share() const noexcept { return last_share_; }
  // Of the last check: the zoom check's best zoom and its score (0 while it
  // learns).
  float last_zoom() const noexcept { return zoom_.zoom(); }
  float last_zoom_score() const noexcept { return zoom_.score(); }
  const ProbeZoomCheck& zoom_check() const noexcept { return zoom_; }
  std::uint32_t moved_frames() const noexcept { return moved_frames_; }
  std::uint32_t relearns() const noexcept { return relearns_; }
  // True on the frame a reference was accepted after frames it refused (a
  // learning window that did not fit, or a run of moved frames): whatever
  // was built on those frames (a track, its template and bounds) is suspect.
  bool accepted_after_refusals() const noexcept { return accepted_after_refusals_; }
  // Of the last learning window: the image's shift against the mask (px)
  // and the share of learned points on the fit.
  float mask_shift_px() const noexcept { return mask_shift_px_; }
  float mask_fit_share() const noexcept { return mask_fit_share_; }

 private:
  using Point = ProbeOutlinePoint;
  // Steps of point p along its normal, s = -kReach..kReach.
  static void steps(imaging::ConstImageU8 frame, const Point& p, int* out) noexcept;
  void start_learning() noexcept;
  ProbeOutline learn(imaging::ConstImageU8 frame) noexcept;
  bool fits_mask() noexcept;
  ProbeOutline check(imaging::ConstImageU8 frame) noexcept;

  Point points_[kMaxPoints];
  ProbeZoomCheck zoom_{};
  std::uint8_t votes_[kMaxPoints][2 * kReach + 1] = {};
  std::uint8_t edge_frames_[kMaxPoints] = {};  // frames of this window with an edge
  int count_ = 0;
  int width_ = 0;
  int height_ = 0;
  ProbeOutline state_ = ProbeOutline::Off;
  int window_frames_ = 0;
  int windows_ = 0;
  int moved_run_ = 0;
  bool refused_since_reference_ = false;
  bool accepted_after_refusals_ = false;
  int last_edges_ = 0;
  float last_share_ = 0.0F;
  float mask_shift_px_ = 0.0F;
  float mask_fit_share_ = 0.0F;
  std::uint32_t moved_frames_ = 0;
  std::uint32_t relearns_ = 0;
};

}  // namespace aarvis::pipeline
