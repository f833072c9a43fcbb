#pragma once
// The drogue's apparent outer radius from every edge of its model together
// (issue 17): the measurement the detection hand-off, the template refresh
// and the integrity check's scale all use.
//
// How (bounded, no heap):
// 1. Along kScaleRays rays from the given centre, the grey profile is
//    sampled out to max_factor x expected_radius (at most kScaleSamples
//    steps of at least 0.5 px); a sample off the image or on the probe mask
//    is unusable, the rest of the ray still counts (a partial view).
// 2. Comb search: for kScaleCandidates outer radii s in [min_factor,
//    max_factor] x expected_radius, the radial derivative is read at
//    f_k s for every model edge k (the outer edge f = 1 too), signed by the
//    edge's polarity (the outer edge by its magnitude: the sky may be
//    either side of it), clipped and averaged over the rays. The best s is
//    where the whole comb lines up; a single strong edge at the wrong
//    radius cannot win against the rest of the model. Up to 3 comb peaks
//    (more than 4 % apart, at least 60 % of the best) are hypotheses.
// 3. Each ray's edges are located near f_k s (strongest same-polarity
//    derivative, sub-sample parabola) and the least-squares fit of
//        r_ik = f_k (s + a cos 2t_i + b sin 2t_i) + dx cos t_i + dy sin t_i
//    gives the radius s, the centre (cx + dx, cy + dy) and the ellipticity
//    sqrt(a^2 + b^2) / s (a tilted drogue); points more than
//    max(1 px, 2.5 rms) off are dropped and the fit repeated. The
//    hypothesis that keeps the most points wins; the runner-up's share is
//    the ambiguity.
// Quality signals: rms residual, points, rays, edges seen, the largest
// per-edge mean residual (an edge of the model that does not line up with
// the others: another drogue, or the wrong model), the ambiguity.
#include "aarvis/detector/drogue_model.hpp"
#include "aarvis/detector/types.hpp"
#include "aarvis/imaging/image.hpp"

namespace aarvis::detector {

inline constexpr int kScaleRays = 48;
inline constexpr int kScaleSamples = 192;
inline constexpr int kScaleCandidates = 64;
inline constexpr int kScaleEdges = kMaxModelEdges + 1;  // the outer edge, then the model's

struct ScaleFitConfig {
  float min_factor = 0.8F;  // search range for the outer radius, x expected
  float max_factor = 1.25F;
  int min_points = 16;       // located edge points for an answer
  int min_rays = 12;         // rays with at least one located edge
  float min_coverage = 0.4F;  // share of 24 angular sectors with a point
};

struct ScaleFit {
  bool ok = false;
  float radius = 0.0F;  // px, outer edge, full resolution (mean over angle)
  float cx = 0.0F;      // fitted centre (pixel-centre convention)
  float cy = 0.0F;
  float ellipticity = 0.0F;  // (major - minor) / (major + minor) of the outline
  float rms_px = 0.0F;
  float worst_edge_bias_px = 0.0F;  // largest |mean residual| of an edge with >= 6 points
  float ambiguity = 0.0F;  // points kept by the runner-up hypothesis / the winner's (0 .. 1)
  float coverage = 0.0F;
  int points = 0;
  int rays = 0;
  int edges_seen = 0;  // edges (outer included) with at least 6 points
};

// The fit and its workspace (~110 KB of ray derivatives: too large for a
// flight stack frame). One instance per user, a member of its owner.
class ScaleFitter {
 public:
  // centre in pixel-centre coordinates; probe_mask frame-sized (nonzero =
  // probe) or empty.
  ScaleFit fit(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
               imaging::ConstImageU8 probe_mask, const DrogueModel& model,
               const ScaleFitConfig& config = ScaleFitConfig{}) noexcept;

  // After an ok fit(): the edge with the most points the fit kept (0 the
  // outer edge, k the model's inner edge k - 1) and its share of the outer
  // radius; -1 if the last fit was not ok. For an ellipse fit on a whole
  // outline whose metric radius is known (the pose's rim contour).
  int strongest_edge(float* fraction) const noexcept;
  // The kept points of that edge in frame pixels (at most capacity).
  int edge_points(int edge, ContourPoint* out, int capacity) const noexcept;

 private:
  struct Point {
    int ray;
    int edge;
    float r;
    bool inlier;
  };
  static constexpr int kMaxPoints = kScaleRays * kScaleEdges;
  Point pts_[kMaxPoints] = {};    // the kept hypothesis' points
  Point trial_[kMaxPoints] = {};  // the hypothesis being fitted
  int np_ = 0;
  bool last_ok_ = false;
  float last_cx_ = 0.0F;
  float last_cy_ = 0.0F;
  float fractions_[kScaleEdges] = {};
  float deriv_[kScaleRays][kScaleSamples] = {};
  float dmax_[kScaleRays][kScaleSamples] = {};  // deriv_'s running max / min (the comb's)
  float dmin_[kScaleRays][kScaleSamples] = {};
};

}  // namespace aarvis::detector
