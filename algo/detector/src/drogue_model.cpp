#include "aarvis/detector/drogue_model.hpp"

#include <algorithm>
#include <cmath>

#include "aarvis/imaging/sampling.hpp"

namespace aarvis::detector {
namespace {

constexpr float kClusterTolerance = 0.025F;  // fraction, across templates
constexpr float kMinStepGrey = 8.0F;         // an edge steps at least this much...
constexpr float kMinStepShare = 0.15F;       // ... and this share of the template's strongest
constexpr float kSuppressSpacing = 0.04F;    // one edge per this much fraction in a template
constexpr float kMaxMeasuredFraction = 0.94F;
// The crop's outer edge is looked for within this share of the half side
// (at least 2 px) of it: a crop that loose is still "tight".
constexpr float kOuterSearch = 0.04F;

struct Entry {
  float fraction;
  EdgePolarity polarity;
  float step;
  int source;  // template index
  bool taken;
};

}  // namespace

const char* to_string(ModelError e) noexcept {
  switch (e) {
    case ModelError::Ok: return "ok";
    case ModelError::TooManyEdges: return "more inner edges than the model holds (8)";
    case ModelError::FractionOutOfRange:
      return "edge radius outside 6 % .. 97 % of the outer radius";
    case ModelError::NotDescending: return "edge radii must be listed from the rim inward";
    case ModelError::TooClose: return "two edges less than 3 % of the outer radius apart";
    case ModelError::BadPolarity: return "an inner edge must be brighter-outward or darker-outward";
  }
  return "?";
}

ModelError check_model(const DrogueModel& m, int* bad_edge) noexcept {
  int dummy = 0;
  int* bad = bad_edge != nullptr ? bad_edge : &dummy;
  *bad = -1;
  if (m.inner_count < 0 || m.inner_count > kMaxModelEdges) return ModelError::TooManyEdges;
  for (int i = 0; i < m.inner_count; ++i) {
    *bad = i;
    const float f = m.inner[i].fraction;
    if (!(f >= kMinEdgeFraction && f <= kMaxEdgeFraction)) return ModelError::FractionOutOfRange;
    if (m.inner[i].polarity == EdgePolarity::Any) return ModelError::BadPolarity;
    if (i > 0 && !(f < m.inner[i - 1].fraction)) return ModelError::NotDescending;
    if (i > 0 && m.inner[i - 1].fraction - f < kMinEdgeSpacing) return ModelError::TooClose;
  }
  *bad = -1;
  return ModelError::Ok;
}

bool ModelBuilder::add_template(imaging::ConstImageU8 bounding_square) noexcept {
  if (count_ >= kCapacity || bounding_square.empty()) return false;
  per_template_[count_] = measure(bounding_square);
  ++count_;
  return true;
}

int ModelBuilder::usable_templates() const noexcept {
  int n = 0;
  for (int i = 0; i < count_; ++i) n += per_template_[i].usable ? 1 : 0;
  return n;
}

// The angle-median radial profile of the square (ribs, struts and marks are
// outliers in angle and drop out), then the step across each radius between
// two windows of w px, one each side: a thin line (a seam) steps back and
// is not an edge; a band boundary is. The crop is the drogue's bounding
// square, so the outer edge lies at the half side or, for a crop a few
// pixels loose (aarvis-sim's templates have 2 px of margin), just inside
// it: it is measured there, on every ray, and never beyond the half side
// (only the corners' background is there: its edges took the outer edge
// 2-5 % out on the plain design).
TemplateEdges ModelBuilder::measure(imaging::ConstImageU8 img) noexcept {
  TemplateEdges out;
  const int side = std::min(img.width(), img.height());
  const float half_side = 0.5F * static_cast<float>(side);
  if (half_side < static_cast<float>(kMinModelTemplateRadius)) return out;
  const float cx = 0.5F * static_cast<float>(img.width() - 1);
  const float cy = 0.5F * static_cast<float>(img.height() - 1);
  const float tolerance = std::fmax(2.0F, kOuterSearch * half_side);
  // The step across a radius reads w px beyond it: past the half side only
  // the diagonal rays are left, in the corners' background.
  const float w_px = std::clamp(0.02F * half_side, 1.5F, 4.0F);
  const float r_end = half_side + w_px + 1.5F;
  const float step = std::fmax(0.5F, r_end / static_cast<float>(kMaxSamples - 1));
  int n = std::min(kMaxSamples, static_cast<int>(r_end / step) + 1);
  for (int j = 0; j < n; ++j) {
    const float r = step * static_cast<float>(j);
    int m = 0;
    for (int a = 0; a < kRays; ++a) {
      const float ang = 6.2831853F * (static_cast<float>(a) + 0.5F) / static_cast<float>(kRays);
      float v = 0.0F;
      if (imaging::sample_bilinear(img, cx + r * std::cos(ang), cy + r * std::sin(ang), &v)) {
        ray_values_[m++] = v;
      }
    }
    if (m < kRays / 8) {  // too few rays left in the corners
      n = j;
      break;
    }
    std::nth_element(ray_values_, ray_values_ + m / 2, ray_values_ + m);
    profile_[j] = ray_values_[m / 2];
  }
  // Windows: gap g each side of the radius, then w samples.
  const int g = std::max(1, static_cast<int>(std::lround(0.5F / step)));
  const int w = std::max(2, static_cast<int>(std::lround(w_px / step)));
  float steps[kMaxSamples] = {};
  float strongest = 0.0F;
  for (int j = g + w; j + g + w < n; ++j) {
    float in = 0.0F;
    float outv = 0.0F;
    for (int k = 0; k < w; ++k) {
      in += profile_[j - g - k];
      outv += profile_[j + g + k];
    }
    steps[j] = (outv - in) / static_cast<float>(w);
    const float f = step * static_cast<float>(j) / half_side;
    if (f >= kMinEdgeFraction && f <= kMaxMeasuredFraction) {
      strongest = std::fmax(strongest, std::fabs(steps[j]));
    }
  }
  const float threshold = std::fmax(kMinStepGrey, kMinStepShare * strongest);
  const auto peak_at = [&](int j, float* r_px) {
    const float s = std::fabs(steps[j]);
    if (!(s >= threshold) || s < std::fabs(steps[j - 1]) || s < std::fabs(steps[j + 1])) {
      return false;
    }
    const float sm = std::fabs(steps[j - 1]);
    const float sp = std::fabs(steps[j + 1]);
    const float den = sm - 2.0F * s + sp;
    const float off = den < 0.0F ? std::clamp(0.5F * (sm - sp) / den, -0.5F, 0.5F) : 0.0F;
    *r_px = step * (static_cast<float>(j) + off);
    return true;
  };
  // The outer edge: the strongest step within the crop tolerance inside
  // the half side; none (a tight crop, or a sky as bright as the rim)
  // leaves the half side.
  float outer = half_side;
  float outer_step = 0.0F;
  for (int j = g + w + 1; j + g + w + 1 < n; ++j) {
    float r = 0.0F;
    const float rj = step * static_cast<float>(j);
    if (rj >= half_side - tolerance && rj <= half_side && peak_at(j, &r) &&
        std::fabs(steps[j]) > outer_step) {
      outer = r;
      outer_step = std::fabs(steps[j]);
    }
  }
  out.usable = true;
  out.outer_px = outer;
  // Inner edges: local extrema of |step| above the threshold, strongest
  // first within kSuppressSpacing (at most kMaxEdgesPerTemplate kept).
  for (int j = g + w + 1; j + g + w + 1 < n; ++j) {
    float r = 0.0F;
    if (!peak_at(j, &r)) continue;
    const float frac = r / outer;
    if (frac < kMinEdgeFraction || frac > kMaxMeasuredFraction) continue;
    const float s = std::fabs(steps[j]);
    const EdgePolarity pol =
        steps[j] > 0.0F ? EdgePolarity::BrighterOutward : EdgePolarity::DarkerOutward;
    int near = -1;
    for (int e = 0; e < out.count; ++e) {
      if (std::fabs(out.edges[e].fraction - frac) < kSuppressSpacing) near = e;
    }
    if (near >= 0) {
      if (s > out.step[near]) {
        out.edges[near] = ModelEdge{frac, pol};
        out.step[near] = s;
      }
      continue;
    }
    if (out.count < kMaxEdgesPerTemplate) {
      out.edges[out.count] = ModelEdge{frac, pol};
      out.step[out.count] = s;
      ++out.count;
    }
  }
  return out;
}

DrogueModel ModelBuilder::build() const noexcept {
  static constexpr int kMaxEntries = kCapacity * kMaxEdgesPerTemplate;
  Entry entries[kMaxEntries] = {};
  int ne = 0;
  for (int t = 0; t < count_; ++t) {
    const TemplateEdges& te = per_template_[t];
    for (int e = 0; e < te.count && ne < kMaxEntries; ++e) {
      entries[ne++] = Entry{te.edges[e].fraction, te.edges[e].polarity, te.step[e], t, false};
    }
  }
  const int usable = usable_templates();
  const int min_support = std::max(2, (usable + 1) / 2);
  ModelEdge found[kMaxEntries] = {};
  float strength[kMaxEntries] = {};
  int nf = 0;
  // Greedy: the entry with the widest support across templates first; its
  // supporters (same polarity, within kClusterTolerance, one per template)
  // are taken. Bounded by ne rounds of ne x ne work.
  for (int round = 0; round < ne; ++round) {
    int best = -1;
    int best_support = 0;
    for (int i = 0; i < ne; ++i) {
      if (entries[i].taken) continue;
      bool seen[kCapacity] = {};
      int support = 0;
      for (int j = 0; j < ne; ++j) {
        const Entry& o = entries[j];
        if (o.taken || o.polarity != entries[i].polarity || seen[o.source] ||
            std::fabs(o.fraction - entries[i].fraction) > kClusterTolerance) {
          continue;
        }
        seen[o.source] = true;
        ++support;
      }
      if (support > best_support) {
        best_support = support;
        best = i;
      }
    }
    if (best < 0 || best_support < min_support) break;
    // Take the supporters; the cluster's fraction is their median.
    float fr[kCapacity] = {};
    float st = 0.0F;
    int nfr = 0;
    bool seen[kCapacity] = {};
    const Entry ref = entries[best];
    for (int j = 0; j < ne; ++j) {
      Entry& o = entries[j];
      if (o.taken || o.polarity != ref.polarity || seen[o.source] ||
          std::fabs(o.fraction - ref.fraction) > kClusterTolerance) {
        continue;
      }
      seen[o.source] = true;
      o.taken = true;
      fr[nfr++] = o.fraction;
      st += o.step;
    }
    std::sort(fr, fr + nfr);
    const float median = nfr % 2 == 1 ? fr[nfr / 2] : 0.5F * (fr[nfr / 2 - 1] + fr[nfr / 2]);
    found[nf] = ModelEdge{median, ref.polarity};
    strength[nf] = st / static_cast<float>(nfr);
    ++nf;
  }
  // Strongest first; an edge too close to a stronger one or out of range
  // is dropped; at most kMaxModelEdges.
  int order[kMaxEntries] = {};
  for (int i = 0; i < nf; ++i) order[i] = i;
  std::sort(order, order + nf, [&](int a, int b) { return strength[a] > strength[b]; });
  DrogueModel m;
  for (int k = 0; k < nf && m.inner_count < kMaxModelEdges; ++k) {
    const ModelEdge& e = found[order[k]];
    if (e.fraction < kMinEdgeFraction || e.fraction > kMaxEdgeFraction) continue;
    bool clash = false;
    for (int i = 0; i < m.inner_count; ++i) {
      clash = clash || std::fabs(m.inner[i].fraction - e.fraction) < kMinEdgeSpacing;
    }
    if (!clash) m.inner[m.inner_count++] = e;
  }
  std::sort(m.inner, m.inner + m.inner_count,
            [](const ModelEdge& a, const ModelEdge& b) { return a.fraction > b.fraction; });
  return m;
}

}  // namespace aarvis::detector
