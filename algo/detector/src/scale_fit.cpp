#include "aarvis/detector/scale_fit.hpp"

#include <algorithm>
#include <cmath>
#include <Eigen/Dense>

#include "aarvis/imaging/sampling.hpp"

namespace aarvis::detector {
namespace {

constexpr int kEdges = kScaleEdges;
constexpr float kClip = 48.0F;              // grey / px: one ray's say in the comb
constexpr float kMinDerivative = 4.0F;      // grey / px: weaker is no edge
constexpr float kLocateShare = 0.35F;       // of the edge's median strength over the rays
constexpr float kAmbiguitySeparation = 0.04F;
constexpr float kCombSlack = 1.5F;  // px
constexpr int kHypotheses = 3;
constexpr float kHypothesisShare = 0.6F;
constexpr int kMinEdgePoints = 6;
constexpr int kCoverageSectors = 24;

struct Edge {
  float f;
  float pol;  // +1, -1, 0 (magnitude)
};

float signed_value(float d, float pol) noexcept { return pol == 0.0F ? std::fabs(d) : pol * d; }

}  // namespace

ScaleFit ScaleFitter::fit(imaging::ConstImageU8 frame, float cx, float cy, float expected_radius,
                          imaging::ConstImageU8 probe_mask, const DrogueModel& model,
                          const ScaleFitConfig& config) noexcept {
  ScaleFit out;
  last_ok_ = false;
  np_ = 0;
  if (frame.empty() || !std::isfinite(cx) || !std::isfinite(cy) || !(expected_radius > 2.0F) ||
      !(expected_radius < 4096.0F) || !(config.min_factor > 0.0F) ||
      !(config.max_factor > config.min_factor) || check_model(model, nullptr) != ModelError::Ok) {
    return out;
  }
  const bool use_mask =
      probe_mask.width() == frame.width() && probe_mask.height() == frame.height();
  Edge edges[kEdges];
  int ne = 0;
  edges[ne++] = Edge{1.0F, 0.0F};
  for (int i = 0; i < model.inner_count; ++i) {
    edges[ne++] = Edge{model.inner[i].fraction, static_cast<float>(model.inner[i].polarity)};
  }

  // 1. Ray derivatives (NaN where unusable).
  const float r_max = config.max_factor * expected_radius + 2.0F;
  const float step = std::fmax(0.5F, r_max / static_cast<float>(kScaleSamples - 1));
  const int n = std::min(kScaleSamples, static_cast<int>(r_max / step) + 1);
  float cosv[kScaleRays];
  float sinv[kScaleRays];
  for (int a = 0; a < kScaleRays; ++a) {
    const float t = 6.2831853F * static_cast<float>(a) / static_cast<float>(kScaleRays);
    cosv[a] = std::cos(t);
    sinv[a] = std::sin(t);
    float prof[kScaleSamples];
    bool ok[kScaleSamples];
    for (int j = 0; j < n; ++j) {
      const float r = step * static_cast<float>(j);
      const float x = cx + r * cosv[a];
      const float y = cy + r * sinv[a];
      ok[j] = imaging::sample_bilinear(frame, x, y, &prof[j]);
      if (ok[j] && use_mask) {
        std::uint8_t m = 0;
        ok[j] = imaging::sample_nearest(probe_mask, x, y, &m) && m == 0;
      }
    }
    deriv_[a][0] = NAN;
    deriv_[a][n - 1] = NAN;
    for (int j = 1; j + 1 < n; ++j) {
      deriv_[a][j] =
          ok[j - 1] && ok[j + 1] ? (prof[j + 1] - prof[j - 1]) / (2.0F * step) : NAN;
    }
    // The comb reads the strongest derivative of each sign within
    // +-kCombSlack px: the given centre may be a pixel or two off, which
    // moves a small edge (the throat) by as much on each ray.
    // Unusable samples enter as -inf / +inf (branch-free max / min; the
    // comb skips a window with no usable sample).
    const int slack = std::max(1, static_cast<int>(std::lround(kCombSlack / step)));
    float hi_in[kScaleSamples];
    float lo_in[kScaleSamples];
    for (int j = 0; j < n; ++j) {
      const float d = deriv_[a][j];
      const bool usable = !std::isnan(d);
      hi_in[j] = usable ? d : -INFINITY;
      lo_in[j] = usable ? d : INFINITY;
    }
    for (int j = 0; j < n; ++j) {
      float hi = -INFINITY;
      float lo = INFINITY;
      const int i1 = std::min(n - 1, j + slack);
      for (int i = std::max(0, j - slack); i <= i1; ++i) {
        hi = std::fmax(hi, hi_in[i]);
        lo = std::fmin(lo, lo_in[i]);
      }
      dmax_[a][j] = hi;
      dmin_[a][j] = lo;
    }
  }

  // 2. Comb search over the outer radius.
  const float s_lo = config.min_factor * expected_radius;
  const float s_hi = config.max_factor * expected_radius;
  float score[kScaleCandidates];
  const auto candidate = [&](int c) {
    return s_lo + (s_hi - s_lo) * static_cast<float>(c) / static_cast<float>(kScaleCandidates - 1);
  };
  for (int c = 0; c < kScaleCandidates; ++c) {
    const float s = candidate(c);
    float total = 0.0F;
    for (int k = 0; k < ne; ++k) {
      const int j = static_cast<int>(std::lround(edges[k].f * s / step));
      if (j < 1 || j + 1 >= n) continue;
      float sum = 0.0F;
      int cnt = 0;
      for (int a = 0; a < kScaleRays; ++a) {
        const float hi = dmax_[a][j];
        const float lo = dmin_[a][j];
        if (!(hi > -INFINITY)) continue;  // no usable sample near this radius
        const float pol = edges[k].pol;
        const float v = pol > 0.0F ? hi : pol < 0.0F ? -lo : std::fmax(hi, -lo);
        sum += std::clamp(v, -kClip, kClip);
        ++cnt;
      }
      total += sum / static_cast<float>(std::max(cnt, kScaleRays / 4));
    }
    score[c] = total;
  }
  int best = 0;
  for (int c = 1; c < kScaleCandidates; ++c) {
    if (score[c] > score[best]) best = c;
  }
  if (best == 0 || best == kScaleCandidates - 1 || !(score[best] > 0.0F)) return out;
  // Hypotheses: the best comb peak and up to kHypotheses - 1 others
  // (local maxima more than kAmbiguitySeparation apart, at least
  // kHypothesisShare of the best). The comb reads derivatives with slack
  // for the centre's error, so at a small scale a comb slid by one edge
  // (the band's inner edge taken for the outer one) can score nearly as
  // well; the located edges then decide: the right scale lines up more of
  // them.
  float hyp[kHypotheses];
  int nh = 0;
  hyp[nh++] = candidate(best);
  for (int round = 1; round < kHypotheses; ++round) {
    int pick = -1;
    for (int c = 1; c + 1 < kScaleCandidates; ++c) {
      const bool peak = score[c] >= score[c - 1] && score[c] >= score[c + 1];
      if (!peak || !(score[c] >= kHypothesisShare * score[best])) continue;
      bool apart = true;
      for (int h = 0; h < nh; ++h) {
        apart = apart && std::fabs(candidate(c) / hyp[h] - 1.0F) > kAmbiguitySeparation;
      }
      if (apart && (pick < 0 || score[c] > score[pick])) pick = c;
    }
    if (pick < 0) break;
    hyp[nh++] = candidate(pick);
  }

  // 3-4. For each hypothesis: locate each edge on each ray near its
  // predicted radius, then fit; twice: first around the hypothesis and the
  // given centre, then around the first fit (centre, ellipse) with a
  // narrower window. The hypothesis with the most points kept wins.
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  using Mat5 = Eigen::Matrix<double, 5, 5>;
  Vec5 p = Vec5::Zero();
  const auto predict = [&](const Vec5& q, int k, int a) {
    const auto f = static_cast<double>(edges[k].f);
    const auto c = static_cast<double>(cosv[a]);
    const auto sn = static_cast<double>(sinv[a]);
    return f * (q(0) + q(1) * (c * c - sn * sn) + q(2) * 2.0 * c * sn) + q(3) * c + q(4) * sn;
  };
  Point* const pts = trial_;
  int np = 0;
  double rms = 0.0;
  int inliers = 0;
  Vec5 best_p = Vec5::Zero();
  double best_rms = 0.0;
  int best_inliers = 0;
  int runner_up = 0;
  int best_np = 0;
  double hyp_radius[kHypotheses] = {};
  int hyp_inliers[kHypotheses] = {};
  for (int h = 0; h < nh; ++h) {
  p = Vec5::Zero();
  p(0) = static_cast<double>(hyp[h]);
  bool failed = false;
  for (int pass = 0; pass < 2 && !failed; ++pass) {
    const auto sf = static_cast<float>(p(0));
    np = 0;
    for (int k = 0; k < ne; ++k) {
      float half = pass == 0 ? std::fmax(1.5F, 0.025F * sf) : std::fmax(1.0F, 0.012F * sf);
      for (int o = 0; o < ne; ++o) {
        if (o != k) half = std::fmin(half, 0.45F * std::fabs(edges[o].f - edges[k].f) * sf);
      }
      float peak_v[kScaleRays];
      float peak_r[kScaleRays];
      float sorted[kScaleRays];
      int found = 0;
      for (int a = 0; a < kScaleRays; ++a) {
        peak_v[a] = 0.0F;
        const auto centre = static_cast<float>(predict(p, k, a)) / step;
        const int j_lo = std::max(1, static_cast<int>(std::floor(centre - half / step)));
        const int j_hi = std::min(n - 2, static_cast<int>(std::ceil(centre + half / step)));
        if (j_hi - j_lo < 2) continue;
        int jb = -1;
        for (int j = j_lo; j <= j_hi; ++j) {
          const float d = deriv_[a][j];
          if (std::isnan(d)) {
            jb = -2;  // a gap in the window: no reliable edge on this ray
            break;
          }
          const float v = signed_value(d, edges[k].pol);
          if (jb < 0 || v > peak_v[a]) {
            peak_v[a] = v;
            jb = j;
          }
        }
        if (jb <= j_lo || jb >= j_hi || !(peak_v[a] >= kMinDerivative)) {
          peak_v[a] = 0.0F;
          continue;
        }
        const float vm = signed_value(deriv_[a][jb - 1], edges[k].pol);
        const float vp = signed_value(deriv_[a][jb + 1], edges[k].pol);
        const float den = vm - 2.0F * peak_v[a] + vp;
        const float off = den < 0.0F ? std::clamp(0.5F * (vm - vp) / den, -0.5F, 0.5F) : 0.0F;
        peak_r[a] = step * (static_cast<float>(jb) + off);
        sorted[found++] = peak_v[a];
      }
      if (found < 3) continue;
      std::nth_element(sorted, sorted + found / 2, sorted + found);
      const float threshold = std::fmax(kMinDerivative, kLocateShare * sorted[found / 2]);
      for (int a = 0; a < kScaleRays && np < kMaxPoints; ++a) {
        if (peak_v[a] >= threshold) pts[np++] = Point{a, k, peak_r[a], true};
      }
    }
    // Least squares for [s, a, b, dx, dy], weak priors on the ellipse and
    // centre terms (a partial view leaves them poorly determined); points
    // more than max(1 px, 2.5 rms) off dropped, at most 4 rounds.
    for (int iter = 0; iter < 4; ++iter) {
      Mat5 ata = Mat5::Zero();
      Vec5 atb = Vec5::Zero();
      int m = 0;
      for (int i = 0; i < np; ++i) {
        if (!pts[i].inlier) continue;
        const auto f = static_cast<double>(edges[pts[i].edge].f);
        const auto c = static_cast<double>(cosv[pts[i].ray]);
        const auto sn = static_cast<double>(sinv[pts[i].ray]);
        Vec5 row;
        row << f, f * (c * c - sn * sn), f * 2.0 * c * sn, c, sn;
        ata += row * row.transpose();
        atb += row * static_cast<double>(pts[i].r);
        ++m;
      }
      if (m < 5) {
        failed = true;
        break;
      }
      const double prior = 0.02 * static_cast<double>(m);
      for (int d = 1; d < 5; ++d) ata(d, d) += prior;
      const Vec5 q = ata.ldlt().solve(atb);
      if (!q.allFinite() || !(q(0) > 0.0)) {
        failed = true;
        break;
      }
      p = q;
      double ss = 0.0;
      for (int i = 0; i < np; ++i) {
        if (!pts[i].inlier) continue;
        const double e = static_cast<double>(pts[i].r) - predict(p, pts[i].edge, pts[i].ray);
        ss += e * e;
      }
      rms = std::sqrt(ss / static_cast<double>(m));
      inliers = m;
      const double limit = std::fmax(1.0, 2.5 * rms);
      bool dropped = false;
      for (int i = 0; i < np; ++i) {
        if (pts[i].inlier &&
            std::fabs(static_cast<double>(pts[i].r) - predict(p, pts[i].edge, pts[i].ray)) > limit) {
          pts[i].inlier = false;
          dropped = true;
        }
      }
      if (!dropped) break;
    }
  }
  if (failed) continue;
  hyp_radius[h] = p(0);
  hyp_inliers[h] = inliers;
  if (inliers > best_inliers) {
    best_inliers = inliers;
    best_rms = rms;
    best_p = p;
    best_np = np;
    for (int i = 0; i < np; ++i) pts_[i] = trial_[i];
  }
  }
  // The runner-up: the best of the hypotheses that ended at another scale
  // (two that converged to the same answer are one).
  for (int h = 0; h < nh; ++h) {
    if (hyp_inliers[h] > 0 &&
        std::fabs(hyp_radius[h] / best_p(0) - 1.0) > static_cast<double>(kAmbiguitySeparation)) {
      runner_up = std::max(runner_up, hyp_inliers[h]);
    }
  }
  if (best_inliers == 0) return out;
  p = best_p;
  rms = best_rms;
  inliers = best_inliers;
  np = best_np;
  const Point* const kept = pts_;
  out.ambiguity = static_cast<float>(runner_up) / static_cast<float>(best_inliers);

  // Quality signals.
  bool ray_hit[kScaleRays] = {};
  bool sector_hit[kCoverageSectors] = {};
  double bias_sum[kEdges] = {};
  int bias_n[kEdges] = {};
  for (int i = 0; i < np; ++i) {
    if (!kept[i].inlier) continue;
    ray_hit[kept[i].ray] = true;
    sector_hit[kept[i].ray * kCoverageSectors / kScaleRays] = true;
    bias_sum[kept[i].edge] += static_cast<double>(kept[i].r) - predict(p, kept[i].edge, kept[i].ray);
    ++bias_n[kept[i].edge];
  }
  for (int a = 0; a < kScaleRays; ++a) out.rays += ray_hit[a] ? 1 : 0;
  int sectors = 0;
  for (int q = 0; q < kCoverageSectors; ++q) sectors += sector_hit[q] ? 1 : 0;
  double worst_bias = 0.0;
  for (int k = 0; k < ne; ++k) {
    if (bias_n[k] < kMinEdgePoints) continue;
    ++out.edges_seen;
    worst_bias = std::fmax(worst_bias, std::fabs(bias_sum[k] / bias_n[k]));
  }
  out.points = inliers;
  out.coverage = static_cast<float>(sectors) / static_cast<float>(kCoverageSectors);
  out.radius = static_cast<float>(p(0));
  out.cx = cx + static_cast<float>(p(3));
  out.cy = cy + static_cast<float>(p(4));
  out.ellipticity = p(0) > 0.0 ? static_cast<float>(std::hypot(p(1), p(2)) / p(0)) : 0.0F;
  out.rms_px = static_cast<float>(rms);
  out.worst_edge_bias_px = static_cast<float>(worst_bias);
  np_ = np;
  last_cx_ = cx;
  last_cy_ = cy;
  for (int k = 0; k < ne; ++k) fractions_[k] = edges[k].f;
  out.ok = out.points >= config.min_points && out.rays >= config.min_rays &&
           out.coverage >= config.min_coverage && out.radius >= s_lo * 0.98F &&
           out.radius <= s_hi * 1.02F;
  last_ok_ = out.ok;
  return out;
}

int ScaleFitter::strongest_edge(float* fraction) const noexcept {
  if (!last_ok_) return -1;
  int count[kEdges] = {};
  for (int i = 0; i < np_; ++i) count[pts_[i].edge] += pts_[i].inlier ? 1 : 0;
  int best = 0;
  for (int k = 1; k < kEdges; ++k) {
    if (count[k] > count[best]) best = k;
  }
  if (count[best] == 0) return -1;
  if (fraction != nullptr) *fraction = fractions_[best];
  return best;
}

int ScaleFitter::edge_points(int edge, ContourPoint* out, int capacity) const noexcept {
  if (!last_ok_ || out == nullptr) return 0;
  int n = 0;
  for (int i = 0; i < np_ && n < capacity; ++i) {
    if (!pts_[i].inlier || pts_[i].edge != edge) continue;
    const float t = 6.2831853F * static_cast<float>(pts_[i].ray) / static_cast<float>(kScaleRays);
    out[n++] = ContourPoint{last_cx_ + pts_[i].r * std::cos(t), last_cy_ + pts_[i].r * std::sin(t)};
  }
  return n;
}

}  // namespace aarvis::detector
