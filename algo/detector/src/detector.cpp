#include "aarvis/detector/detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "aarvis/imaging/downsample.hpp"
#include "aarvis/imaging/kernels.hpp"
#include "aarvis/imaging/sobel.hpp"

namespace aarvis::detector {

namespace {

constexpr float kPi = 3.14159265F;
constexpr int kRimDirections = 32;
// cos(2 pi a / 32); sin(t) = cos(t - pi / 2) is the entry 8 places earlier.
constexpr float kRimCos[kRimDirections] = {
    1.0F,         0.98078528F,  0.92387953F,  0.83146961F,  0.70710678F,  0.55557023F,
    0.38268343F,  0.19509032F,  0.0F,         -0.19509032F, -0.38268343F, -0.55557023F,
    -0.70710678F, -0.83146961F, -0.92387953F, -0.98078528F, -1.0F,        -0.98078528F,
    -0.92387953F, -0.83146961F, -0.70710678F, -0.55557023F, -0.38268343F, -0.19509032F,
    0.0F,         0.19509032F,  0.38268343F,  0.55557023F,  0.70710678F,  0.83146961F,
    0.92387953F,  0.98078528F};
constexpr int kMinRegionArea = 3;  // half-resolution pixels

int clampi(int v, int lo, int hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }

// Integral images of E and E^2 ((w + 1) x (h + 1), first row and column 0).
using S = std::uint32_t;
using Q = std::uint32_t;  // wraps; window sums are exact (see the header)

void integrate(imaging::ConstImageU8 e, imaging::ImageView<S> isum,
               imaging::ImageView<Q> isq) noexcept {
  const int w = e.width();
  const int h = e.height();
  S* s0 = isum.row(0);
  Q* q0 = isq.row(0);
  for (int x = 0; x <= w; ++x) {
    s0[x] = 0;
    q0[x] = 0;
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* er = e.row(y);
    const S* sp = isum.row(y);
    const Q* qp = isq.row(y);
    S* sr = isum.row(y + 1);
    Q* qr = isq.row(y + 1);
    sr[0] = 0;
    qr[0] = 0;
    imaging::kernels::integral_row(er, sp, qp, sr, qr, w);  // SIMD, bit-exact (kernels.hpp)
  }
}

}  // namespace

const char* to_string(Method m) noexcept {
  switch (m) {
    case Method::None:
      return "none";
    case Method::TemplateMatch:
      return "template-match";
    case Method::Fallback:
      return "fallback";
  }
  return "?";
}

const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::None:
      return "none";
    case Reject::BadInput:
      return "bad-input";
    case Reject::NoTemplates:
      return "no-templates";
    case Reject::BelowCcThr:
      return "below-ccThr";
    case Reject::Ambiguous:
      return "ambiguous";
    case Reject::NoDarkRegion:
      return "no-dark-region";
    case Reject::AreaOutOfRange:
      return "area-out-of-range";
    case Reject::NotCircular:
      return "not-circular";
    case Reject::NotCentred:
      return "not-centred";
    case Reject::TooOccluded:
      return "too-occluded";
    case Reject::NoRim:
      return "no-rim";
    case Reject::TooManyRegions:
      return "too-many-regions";
  }
  return "?";
}

Detector::Detector(const DetectorConfig& config) noexcept { configure(config); }

void Detector::configure(const DetectorConfig& config) noexcept {
  config_ = config;
  count_ = 0;
  has_mask_ = false;
  use_mask_ = false;
  config_.candidates_per_template =
      clampi(config_.candidates_per_template, 1, kMaxCandidatesPerTemplate);
  config_.refine_radius = clampi(config_.refine_radius, 0, kMaxRefineRadius);
  config_.edge_blur = clampi(config_.edge_blur, 0, 2);
  config_.coarse_min_side = clampi(config_.coarse_min_side, 3, kTplHalf);
  config_.final_max_side = clampi(config_.final_max_side, config_.coarse_min_side, kTplHalf);
  config_.max_verify = clampi(config_.max_verify, 0, kMaxTemplates * kMaxCandidatesPerTemplate);
  if (!(config_.drogue_to_centre_ratio >= 1.0F)) config_.drogue_to_centre_ratio = 1.0F;
  // NaN or above 1 would switch the overlap check off: at most cc_thr.
  if (!(config_.second_drogue_cc_ratio >= 0.0F && config_.second_drogue_cc_ratio <= 1.0F)) {
    config_.second_drogue_cc_ratio = 1.0F;
  }
}

int Detector::coarse_level(int k) const noexcept {
  return k >= 0 && k < count_ ? bank_[k].coarse : -1;
}
int Detector::final_level(int k) const noexcept {
  return k >= 0 && k < count_ ? bank_[k].final_level : -1;
}

bool Detector::add_template(imaging::ConstImageU8 grey) noexcept {
  if (count_ >= kMaxTemplates || grey.empty()) return false;
  if (grey.width() > kMaxTemplateSide || grey.height() > kMaxTemplateSide) return false;
  const int w0 = grey.width() / 2;
  const int h0 = grey.height() / 2;
  if (w0 < config_.coarse_min_side || h0 < config_.coarse_min_side) return false;
  // Scratch: the frame buffers (init time, no frame in flight).
  if (!grey_half_.resize(w0, h0)) return false;
  layout_levels(w0, h0);
  if (!imaging::downsample_by_2(grey, grey_half_.view())) return false;
  if (!imaging::sobel_magnitude(grey_half_.view(), edge_[0])) return false;
  blur_edges(edge_[0]);

  Template& t = bank_[count_];
  t = Template{};
  t.full_width = grey.width();
  t.full_height = grey.height();
  int offset = 0;
  int coarse = 0;
  int fin = -1;
  for (int l = 0; l < kPyramidLevels; ++l) {
    const int w = w0 >> l;
    const int h = h0 >> l;
    if (w < 1 || h < 1) break;
    if (l > 0 && !imaging::downsample_by_2(edge_[l - 1], edge_[l])) break;
    TemplateLevel& tl = t.level[l];
    tl.width = w;
    tl.height = h;
    tl.offset = offset;
    const imaging::ConstImageU8 e = edge_[l];
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const std::uint8_t v = e.at(x, y);
        t.pixels[offset + y * w + x] = v;
        tl.sum += v;
        tl.sum_sq += static_cast<std::int64_t>(v) * v;
      }
    }
    offset += w * h;
    if ((w < h ? w : h) >= config_.coarse_min_side) coarse = l;
    if (fin < 0 && (w > h ? w : h) <= config_.final_max_side) fin = l;
  }
  if (fin < 0 || fin > coarse) fin = coarse;
  t.coarse = coarse;
  t.final_level = fin;
  // A flat template (no edges at its final or coarse level) would match any
  // flat window: refuse it.
  const int check_levels[2] = {fin, coarse};
  for (const int l : check_levels) {
    const TemplateLevel& tl = t.level[l];
    const double n = static_cast<double>(tl.width) * tl.height;
    const double var = (n * static_cast<double>(tl.sum_sq) -
                        static_cast<double>(tl.sum) * static_cast<double>(tl.sum)) /
                       (n * n);
    if (!(var >= static_cast<double>(config_.min_edge_stddev * config_.min_edge_stddev))) {
      return false;
    }
  }
  ++count_;
  return true;
}

void Detector::layout_levels(int w, int h) noexcept {
  int e_off = 0;
  int i_off = 0;
  levels_ = 0;
  for (int l = 0; l < kPyramidLevels; ++l) {
    const int lw = w >> l;
    const int lh = h >> l;
    if (lw < 1 || lh < 1) {
      edge_[l] = imaging::ImageU8{};
      isum_[l] = imaging::ImageView<std::uint32_t>{};
      isq_[l] = imaging::ImageView<std::uint32_t>{};
      pair_[l] = imaging::ImageView<std::uint32_t>{};
      continue;
    }
    edge_[l] = imaging::ImageU8(edge_buf_ + e_off, lw, lh);
    isum_[l] = imaging::ImageView<std::uint32_t>(isum_buf_ + i_off, lw + 1, lh + 1);
    isq_[l] = imaging::ImageView<std::uint32_t>(isq_buf_ + i_off, lw + 1, lh + 1);
    pair_[l] = imaging::ImageView<std::uint32_t>(pair_buf_ + e_off, lw, lh);
    e_off += lw * lh;
    i_off += (lw + 1) * (lh + 1);
    levels_ = l + 1;
  }
}

void Detector::blur_edges(imaging::ImageU8 e) noexcept {
  const int r = config_.edge_blur;
  if (r <= 0) return;
  const int w = e.width();
  const int h = e.height();
  if (!blur_tmp_.resize(w, h)) return;
  const imaging::ImageView<std::uint16_t> t = blur_tmp_.view();
  // Horizontal box sums (clamped at the ends), then vertical sums of 2r + 1
  // rows (clamped row indices), then the rounded mean.
  if (r == 1) {  // the configured blur: SIMD kernels (kernels.hpp, bit-exact)
    for (int y = 0; y < h; ++y) imaging::kernels::box3_row_u8(e.row(y), t.row(y), w);
    for (int y = 0; y < h; ++y) {
      imaging::kernels::box3_mean_rows(t.row(clampi(y - 1, 0, h - 1)), t.row(y),
                                       t.row(clampi(y + 1, 0, h - 1)), e.row(y), w);
    }
    return;
  }
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = e.row(y);
    std::uint16_t* dst = t.row(y);
    for (int x = 0; x < w; ++x) {
      if (x >= r && x + r < w) {
        int s = 0;
        for (int d = -r; d <= r; ++d) s += src[x + d];
        dst[x] = static_cast<std::uint16_t>(s);
      } else {
        int s = 0;
        for (int d = -r; d <= r; ++d) s += src[clampi(x + d, 0, w - 1)];
        dst[x] = static_cast<std::uint16_t>(s);
      }
    }
  }
  const int n = (2 * r + 1) * (2 * r + 1);
  for (int y = 0; y < h; ++y) {
    const std::uint16_t* rows[5] = {};
    for (int d = -r; d <= r; ++d) rows[d + r] = t.row(clampi(y + d, 0, h - 1));
    std::uint8_t* dst = e.row(y);
    for (int x = 0; x < w; ++x) {  // r == 2 (the constructor clamps r to 0..2)
      const int s = rows[0][x] + rows[1][x] + rows[2][x] + rows[3][x] + rows[4][x];
      dst[x] = static_cast<std::uint8_t>((s + n / 2) / n);
    }
  }
}

bool Detector::set_probe_mask(imaging::ConstImageU8 mask) noexcept {
  has_mask_ = false;
  if (mask.empty()) return true;
  if (mask.width() > imaging::kMaxFrameWidth || mask.height() > imaging::kMaxFrameHeight) {
    return false;
  }
  if (!mask_half_.resize(mask.width() / 2, mask.height() / 2)) return false;
  if (!imaging::downsample_max_by_2(mask, mask_half_.view())) return false;
  mask_full_w_ = mask.width();
  mask_full_h_ = mask.height();
  has_mask_ = true;
  return true;
}

std::int64_t Detector::template_macs(const Template& t, int w, int h) const noexcept {
  const TemplateLevel& c = t.level[t.coarse];
  const int wl = w >> t.coarse;
  const int hl = h >> t.coarse;
  if (c.width > wl || c.height > hl) return 0;
  const std::int64_t area = static_cast<std::int64_t>(c.width) * c.height;
  std::int64_t macs = static_cast<std::int64_t>(wl - c.width + 1) * (hl - c.height + 1) * area;
  const std::int64_t side = 2 * config_.refine_radius + 1;
  const std::int64_t win = side * side;
  for (int l = t.final_level; l < t.coarse; ++l) {
    macs += config_.candidates_per_template * win * static_cast<std::int64_t>(t.level[l].width) *
            t.level[l].height;
  }
  return macs;
}

std::int64_t Detector::worst_case_macs(int frame_width, int frame_height) const noexcept {
  std::int64_t total = 0;
  for (int k = 0; k < count_; ++k)
    total += template_macs(bank_[k], frame_width / 2, frame_height / 2);
  return total;
}

float Detector::ncc_at(const Template& t, int level, int x, int y) noexcept {
  const TemplateLevel& tl = t.level[level];
  const int tw = tl.width;
  const int th = tl.height;
  const imaging::ConstImageU8 e = edge_[level];
  const std::uint8_t* tp = t.pixels + tl.offset;
  // kernels.hpp: SIMD, exact (the template is <= 256 x 256, so each sum <
  // 2^32): the dot product and the window's sums in one pass, so the
  // refinement's levels need no integral images.
  const imaging::kernels::NccWindow win =
      imaging::kernels::ncc_dot_sums(e.row(y) + x, e.stride_bytes(), tp, tw, th);
  const auto dot = static_cast<std::int64_t>(win.dot);
  work_.ncc_macs += static_cast<std::int64_t>(tw) * th;
  ++work_.ncc_positions;
  const std::int64_t n = static_cast<std::int64_t>(tw) * th;
  const auto s1 = static_cast<std::int64_t>(win.sum);
  const auto s2 = static_cast<std::int64_t>(win.sum_sq);
  const double var_i = static_cast<double>(n * s2 - s1 * s1);
  const double var_t = static_cast<double>(n * tl.sum_sq - tl.sum * tl.sum);
  const double nn = static_cast<double>(n) * static_cast<double>(n);
  const double min_var = static_cast<double>(config_.min_edge_stddev) *
                         static_cast<double>(config_.min_edge_stddev) * nn;
  // Flat window (or template): no evidence either way, score 0 (never NaN).
  if (!(var_i >= min_var) || !(var_t >= min_var)) return 0.0F;
  const double num = static_cast<double>(n * dot - tl.sum * s1);
  double score = num / std::sqrt(var_i * var_t);
  if (!(score > -1.0)) score = score <= -1.0 ? -1.0 : 0.0;
  if (score > 1.0) score = 1.0;
  return static_cast<float>(score);
}

void Detector::search_template(int k) noexcept {
  const Template& t = bank_[k];
  const int lc = t.coarse;
  const TemplateLevel& c = t.level[lc];
  const imaging::ConstImageU8 ec = edge_[lc];
  const int nx = ec.width() - c.width + 1;
  const int ny = ec.height() - c.height + 1;
  if (nx <= 0 || ny <= 0) return;
  const int m = config_.candidates_per_template;
  Candidate best[kMaxCandidatesPerTemplate];
  int nb = 0;
  const int sep = (c.width < c.height ? c.width : c.height) / 2 + 1;
  const std::uint8_t* tp = t.pixels + c.offset;
  const std::int64_t n = static_cast<std::int64_t>(c.width) * c.height;
  const double var_t = static_cast<double>(n * c.sum_sq - c.sum * c.sum);
  const double min_var = static_cast<double>(config_.min_edge_stddev) *
                         static_cast<double>(config_.min_edge_stddev) * static_cast<double>(n) *
                         static_cast<double>(n);
  imaging::kernels::NccScore score;
  score.n = n;
  score.sum_t = c.sum;
  score.var_t = var_t;
  score.min_var = min_var;
  const imaging::ImageView<std::uint32_t> pairs = pair_[lc];
  const imaging::ImageView<std::uint32_t> isum = isum_[lc];
  const imaging::ImageView<std::uint32_t> isq = isq_[lc];
  const std::ptrdiff_t pair_stride =
      pairs.stride_bytes() / static_cast<std::ptrdiff_t>(sizeof(std::uint32_t));
  for (int y = 0; y < ny; ++y) {
    // One row of positions at a time (kernels.hpp: SIMD, bit-exact with the
    // scalar references): the dot products of the template with every
    // window from the level's pair image (each sum < 2^32: template <= 256 x
    // 256 pixels, 255 x 255 per product), the window sums from the integral
    // images and the scores, the same double operations as one position's.
    imaging::kernels::ncc_dot_row_pairs(row_acc_, pairs.row(y), pair_stride, tp, c.width, c.height,
                                        nx);
    imaging::kernels::box_row_u32(isum.row(y), isum.row(y + c.height), c.width, row_s1_, nx);
    imaging::kernels::box_row_u32(isq.row(y), isq.row(y + c.height), c.width, row_s2_, nx);
    // A full list takes a position only if it beats the last kept score,
    // which never falls: the row's scores at or below it need not be exact
    // (kernels::kNotAbove, kernels.hpp), the list is the same.
    score.above = nb == m ? best[m - 1].score : -1.0F;
    imaging::kernels::ncc_score_row(row_acc_, row_s1_, row_s2_, score, row_score_, nx);
    work_.ncc_macs += static_cast<std::int64_t>(nx) * n;
    work_.ncc_positions += nx;
    for (int x = 0; x < nx; ++x) {
      const float s = row_score_[x];
      // cppcheck-suppress negativeIndex -- m >= 1 (clamped by the constructor), so nb == m >= 1
      if (nb == m && !(s > best[nb - 1].score)) continue;
      // Non-maximum suppression against the kept list.
      int near = -1;
      for (int i = 0; i < nb; ++i) {
        const int dx = best[i].x - x;
        const int dy = best[i].y - y;
        if (dx < sep && dx > -sep && dy < sep && dy > -sep) {
          near = i;
          break;
        }
      }
      if (near >= 0) {
        if (!(s > best[near].score)) continue;
        for (int i = near; i + 1 < nb; ++i) best[i] = best[i + 1];  // drop it
        --nb;
      }
      int pos = nb < m ? nb : m - 1;
      if (nb < m) ++nb;
      while (pos > 0 && best[pos - 1].score < s) {
        best[pos] = best[pos - 1];
        --pos;
      }
      best[pos] = Candidate{s, x, y, lc, k};
    }
  }
  // Refinement down to the final level.
  const int r = config_.refine_radius;
  for (int i = 0; i < nb; ++i) {
    Candidate cd = best[i];
    for (int l = lc - 1; l >= t.final_level; --l) {
      const TemplateLevel& tl = t.level[l];
      const imaging::ConstImageU8 el = edge_[l];
      const int mx = el.width() - tl.width;
      const int my = el.height() - tl.height;
      if (mx < 0 || my < 0) break;
      const int x0 = clampi(2 * cd.x, 0, mx);
      const int y0 = clampi(2 * cd.y, 0, my);
      Candidate nbest{-2.0F, x0, y0, l, k};
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const int xx = x0 + dx;
          const int yy = y0 + dy;
          if (xx < 0 || yy < 0 || xx > mx || yy > my) continue;
          const float s = ncc_at(t, l, xx, yy);
          if (s > nbest.score) nbest = Candidate{s, xx, yy, l, k};
        }
      }
      cd = nbest;
    }
    if (cd.level != t.final_level) continue;
    if (cand_count_ < kMaxTemplates * kMaxCandidatesPerTemplate) cand_[cand_count_++] = cd;
  }
}

float Detector::rim_coverage(float cx, float cy, float radius) const noexcept {
  // The rim is a circular edge: along each of kRimDirections rays, some pixel
  // in the band [0.85, 1.15] x radius must have a gradient of at least
  // rim_edge_min (Sobel L1 / 4, as E) pointing along the ray (within ~37
  // degrees). Clutter has edges too, but not tangential to this circle all
  // around it.
  const imaging::ConstImageU8 g = grey_half_.view();
  const imaging::ConstImageU8 m = use_mask_ ? mask_half_.view() : imaging::ConstImageU8{};
  constexpr float kBand[7] = {0.85F, 0.9F, 0.95F, 1.0F, 1.05F, 1.1F, 1.15F};
  const int w = g.width();
  const int h = g.height();
  const float min_g = 4.0F * static_cast<float>(config_.rim_edge_min);
  int valid = 0;
  int hits = 0;
  for (int a = 0; a < kRimDirections; ++a) {
    const float ux = kRimCos[a];
    const float uy = kRimCos[(a + kRimDirections - kRimDirections / 4) % kRimDirections];
    bool seen = false;
    bool hit = false;
    for (const float f : kBand) {
      const int x = static_cast<int>(std::lround(cx + f * radius * ux));
      const int y = static_cast<int>(std::lround(cy + f * radius * uy));
      if (x < 1 || y < 1 || x >= w - 1 || y >= h - 1) continue;
      if (!m.empty() && m.at(x, y) != 0) continue;
      seen = true;
      const std::uint8_t* r0 = g.row(y - 1);
      const std::uint8_t* r1 = g.row(y);
      const std::uint8_t* r2 = g.row(y + 1);
      const float gx = static_cast<float>(r0[x + 1] + 2 * r1[x + 1] + r2[x + 1] - r0[x - 1] -
                                          2 * r1[x - 1] - r2[x - 1]);
      const float gy =
          static_cast<float>(r2[x - 1] + 2 * r2[x] + r2[x + 1] - r0[x - 1] - 2 * r0[x] - r0[x + 1]);
      const float gr = std::fabs(gx * ux + gy * uy);
      if (gr >= min_g && gr * gr >= 0.64F * (gx * gx + gy * gy)) {
        hit = true;
        break;
      }
    }
    if (!seen) continue;
    ++valid;
    if (hit) ++hits;
  }
  if (valid < kRimDirections / 4) return 0.0F;
  return static_cast<float>(hits) / static_cast<float>(valid);
}

Detector::RegionVerdict Detector::test_region(int label, const imaging::Rect& area,
                                              bool tm) noexcept {
  RegionVerdict v;
  const Region& r = regions_.region(label);
  const imaging::ConstImageU8 m = use_mask_ ? mask_half_.view() : imaging::ConstImageU8{};
  const float side = static_cast<float>(area.width < area.height ? area.width : area.height);
  const float ratio = config_.drogue_to_centre_ratio;
  // Expected dark-centre area: from the ROI (TM) or the configured diameter
  // range (fallback; full-resolution diameters, halved).
  float a_min = 0.0F;
  float a_max = 0.0F;
  if (tm) {
    const float d = side / ratio;
    const float a_exp = 0.25F * kPi * d * d;
    a_min = config_.area_min_ratio * a_exp;
    a_max = config_.area_max_ratio * a_exp;
  } else {
    const float dmin = 0.5F * fallback_min_diameter_;
    const float dmax = 0.5F * config_.max_centre_diameter;
    a_min = 0.25F * kPi * dmin * dmin;
    a_max = 0.25F * kPi * dmax * dmax;
  }
  const float area_px = static_cast<float>(r.area);
  // Cheap screens first: a visible part below the smallest occluded centre,
  // or a larger one than the largest centre, or a sparse box.
  if (area_px < config_.min_visible_fraction * a_min || area_px > a_max) {
    v.reason = Reject::AreaOutOfRange;
    return v;
  }
  // A centre, even half hidden, fills >= 0.3 of its box and is at most 3:1
  // (this screen also bounds the shape-test work: see README.md).
  const int bw = r.box_width();
  const int bh = r.box_height();
  const float box_fill = area_px / static_cast<float>(bw * bh);
  if (box_fill < 0.3F || bw > 3 * bh || bh > 3 * bw) {
    v.reason = Reject::NotCircular;
    return v;
  }
  const Shape s = regions_.shape(label, labels_.view(), m);
  work_.region_scan_pixels += s.scanned;
  // Fitted rectangle (paper), and a circle fit of the contour: a square
  // passes the rectangle test but not the fit (its radius varies by ~20 %).
  const float max_res = std::fmax(config_.max_fit_residual,
                                  s.radius > 0.0F ? config_.min_fit_residual_px / s.radius : 0.0F);
  const bool fit_ok = s.free_points < 8 || (s.fit_ok && s.residual <= max_res);
  const bool rect_ok = s.aspect <= config_.max_aspect && s.fill >= config_.min_fill &&
                       s.fill <= config_.max_fill && fit_ok;
  if (rect_ok && s.occluded_points * 10 <= s.free_points) {
    v.cx = r.centroid_x();
    v.cy = r.centroid_y();
    v.radius = std::sqrt(area_px / kPi);
    if (area_px < a_min) {
      v.reason = Reject::AreaOutOfRange;
      return v;
    }
  } else if (s.occluded_points > 0) {
    // Partial contour: the centre is cut by the probe or the image border.
    if (!s.fit_ok || s.residual > max_res || s.disc_fill < config_.min_disc_fill) {
      v.reason = Reject::NotCircular;
      return v;
    }
    const float disc = kPi * s.radius * s.radius;
    if (area_px < config_.min_visible_fraction * disc) {
      v.reason = Reject::TooOccluded;
      return v;
    }
    if (disc < a_min || disc > a_max) {
      v.reason = Reject::AreaOutOfRange;
      return v;
    }
    v.cx = s.cx;
    v.cy = s.cy;
    v.radius = s.radius;
    v.occluded = true;
  } else {
    v.reason = Reject::NotCircular;
    return v;
  }
  if (tm) {
    const float rcx = static_cast<float>(area.x) + 0.5F * static_cast<float>(area.width - 1);
    const float rcy = static_cast<float>(area.y) + 0.5F * static_cast<float>(area.height - 1);
    const float tol = config_.centre_tolerance * side;
    if (std::fabs(v.cx - rcx) > tol || std::fabs(v.cy - rcy) > tol) {
      v.reason = Reject::NotCentred;
      return v;
    }
  }
  v.rim = rim_coverage(v.cx, v.cy, ratio * v.radius);
  if (v.rim < config_.min_rim_coverage) {
    v.reason = Reject::NoRim;
    return v;
  }
  v.ok = true;
  v.reason = Reject::None;
  return v;
}

Detector::RegionVerdict Detector::verify_area(const imaging::Rect& area, bool tm) noexcept {
  // Threshold ladder: the configured threshold, then the low one (a dim
  // drogue's struts may fall below the first and join the centre).
  // Only a shape or area failure can be a merge; a lower threshold cannot
  // add a rim, a dark region or centring.
  const RegionVerdict first = verify_area_at(area, tm, config_.dark_threshold);
  const bool merge_suspect = first.reason == Reject::NotCircular ||
                             first.reason == Reject::AreaOutOfRange ||
                             first.reason == Reject::TooOccluded;
  if (first.ok || !merge_suspect || config_.dark_threshold_low <= 0 ||
      config_.dark_threshold_low >= config_.dark_threshold) {
    return first;
  }
  // The low threshold segments differently only if a pixel of the area (not
  // a probe pixel) lies in [low, high): else it finds the same dark pixels,
  // labels and regions, so the same verdict, and the result is `first`.
  // The band test is one SIMD pass (kernels.hpp), labelling and shape tests
  // are many.
  const imaging::ConstImageU8 g = grey_half_.view();
  const imaging::ConstImageU8 m = use_mask_ ? mask_half_.view() : imaging::ConstImageU8{};
  const imaging::Rect a = imaging::intersect(area, g.bounds());
  bool band = false;
  for (int y = a.y; y < a.bottom() && !band; ++y) {
    band = imaging::kernels::band_count_row(g.row(y) + a.x, m.empty() ? nullptr : m.row(y) + a.x,
                                            config_.dark_threshold_low, config_.dark_threshold,
                                            a.width) > 0;
  }
  if (!band) return first;
  const RegionVerdict second = verify_area_at(area, tm, config_.dark_threshold_low);
  return second.ok ? second : first;
}

Detector::RegionVerdict Detector::verify_area_at(const imaging::Rect& area, bool tm,
                                                 int threshold) noexcept {
  const imaging::ConstImageU8 m = use_mask_ ? mask_half_.view() : imaging::ConstImageU8{};
  const int n = regions_.label(grey_half_.view(), m, area, threshold, labels_.view());
  const imaging::Rect a = regions_.area();
  work_.segmented_pixels += static_cast<std::int64_t>(a.width) * a.height;
  work_.regions += n;
  RegionVerdict best;
  best.reason = Reject::NoDarkRegion;
  if (regions_.overflow()) {
    best.reason = Reject::TooManyRegions;
    return best;
  }
  int best_area = -1;  // area of the region whose reason is reported
  for (int i = 1; i <= n; ++i) {
    const Region& r = regions_.region(i);
    if (r.area < kMinRegionArea) continue;
    const RegionVerdict v = test_region(i, a, tm);
    if (v.ok) {
      // Accepted: the most rim-supported one, then the larger.
      if (!best.ok || v.rim > best.rim || (v.rim == best.rim && r.area > best_area)) {
        best = v;
        best_area = r.area;
      }
    } else if (!best.ok && r.area > best_area) {
      best = v;
      best_area = r.area;
    }
  }
  return best;
}

bool Detector::second_drogue(int chosen, const imaging::Rect& roi_half) noexcept {
  const float cx = static_cast<float>(roi_half.x) + 0.5F * static_cast<float>(roi_half.width);
  const float cy = static_cast<float>(roi_half.y) + 0.5F * static_cast<float>(roi_half.height);
  const float floor = config_.cc_thr * config_.second_drogue_cc_ratio;
  bool verified_one = false;  // bounded: at most one extra verification
  for (int j = 0; j < cand_count_; ++j) {
    const Candidate& o = cand_[j];
    if (!(o.score > floor)) return false;  // best first: the rest are lower
    if (j == chosen) continue;
    const Template& t = bank_[o.templ];
    const imaging::Rect other{o.x << o.level, o.y << o.level, t.level[0].width, t.level[0].height};
    const float ox = static_cast<float>(other.x) + 0.5F * static_cast<float>(other.width);
    const float oy = static_cast<float>(other.y) + 0.5F * static_cast<float>(other.height);
    const float side = static_cast<float>(std::max(roi_half.width, other.width));
    const float dist = std::hypot(ox - cx, oy - cy);
    if (dist <= 0.25F * side) continue;  // the same drogue (its own responses: < 0.05 side)
    // A drogue-shaped pattern overlapping this one cannot be verified (the
    // chosen one covers part of it), and the chosen one may be what covers
    // the real drogue: a copy 0.6 diameters beside the drogue scored 0.74,
    // the drogue under it 0.45, and the copy was published 37 cm off.
    // Of a similar size only (within 4/3): a much smaller template also
    // matches a drogue's own centre and coupling, which look like a small
    // drogue (0.44 at a third of a side on a synthetic 8-panel drogue).
    const float size_ratio = static_cast<float>(other.width) / static_cast<float>(roi_half.width);
    if (dist < side && size_ratio > 0.75F && size_ratio < 4.0F / 3.0F) return true;
    // Beyond half a side: a second drogue if it verifies on its own (as
    // before the overlap check); nearer, it is the chosen drogue's own parts.
    if (dist <= 0.5F * side || verified_one || !(o.score > config_.cc_thr)) continue;
    verified_one = true;
    if (verify_area(other, true).ok) return true;
  }
  return false;
}

Detection Detector::detect(imaging::ConstImageU8 frame) noexcept {
  Detection d;
  work_ = WorkStats{};
  d.template_count = count_;
  if (frame.empty() || frame.width() % 2 != 0 || frame.height() % 2 != 0 ||
      frame.width() > imaging::kMaxFrameWidth || frame.height() > imaging::kMaxFrameHeight ||
      frame.width() < 4 || frame.height() < 4) {
    d.tm_reason = Reject::BadInput;
    d.fallback_reason = Reject::BadInput;
    return d;
  }
  const int w = frame.width() / 2;
  const int h = frame.height() / 2;
  use_mask_ = has_mask_ && mask_full_w_ == frame.width() && mask_full_h_ == frame.height();
  (void)grey_half_.resize(w, h);
  (void)labels_.resize(w, h);
  (void)imaging::downsample_by_2(frame, grey_half_.view());
  layout_levels(w, h);
  const int levels = levels_;
  (void)imaging::sobel_magnitude(grey_half_.view(), edge_[0]);
  blur_edges(edge_[0]);
  for (int l = 1; l < levels; ++l) (void)imaging::downsample_by_2(edge_[l - 1], edge_[l]);
  // The exhaustive search's levels (some template's coarse level) need the
  // integral images and the pair image; the refinement's sums come with its
  // dot products (ncc_at).
  unsigned coarse_levels = 0;
  for (int k = 0; k < count_; ++k) coarse_levels |= 1U << bank_[k].coarse;
  for (int l = 0; l < levels; ++l) {
    if ((coarse_levels & (1U << l)) == 0) continue;
    integrate(edge_[l], isum_[l], isq_[l]);
    const imaging::ImageView<std::uint32_t> p = pair_[l];
    for (int y = 0; y < p.height(); ++y) {
      imaging::kernels::pair_row_u8(edge_[l].row(y), p.row(y), p.width());
    }
  }

  // Template matching.
  cand_count_ = 0;
  for (int k = 0; k < count_; ++k) {
    if (bank_[k].coarse < levels) search_template(k);
  }
  for (int i = 0; i < cand_count_; ++i) {
    const Candidate& c = cand_[i];
    if (c.score > d.template_scores[c.templ]) d.template_scores[c.templ] = c.score;
  }
  // Best first (insertion sort of at most K x M entries).
  for (int i = 1; i < cand_count_; ++i) {
    const Candidate c = cand_[i];
    int j = i;
    while (j > 0 && cand_[j - 1].score < c.score) {
      cand_[j] = cand_[j - 1];
      --j;
    }
    cand_[j] = c;
  }
  if (cand_count_ > 0) {
    d.best_score = cand_[0].score;
    d.best_template = cand_[0].templ;
  }
  if (count_ == 0) {
    d.tm_reason = Reject::NoTemplates;
  } else if (cand_count_ == 0 || !(cand_[0].score > config_.cc_thr)) {
    d.tm_reason = Reject::BelowCcThr;
  } else {
    d.tm_reason = Reject::NoDarkRegion;
    for (int i = 0; i < cand_count_ && i < config_.max_verify; ++i) {
      const Candidate& c = cand_[i];
      if (!(c.score > config_.cc_thr)) break;
      const Template& t = bank_[c.templ];
      const imaging::Rect roi_half{c.x << c.level, c.y << c.level, t.level[0].width,
                                   t.level[0].height};
      const RegionVerdict v = verify_area(roi_half, true);
      if (i == 0) d.tm_reason = v.reason;
      if (!v.ok) continue;
      // The drogue is one (second_drogue): a second candidate away from
      // this one by more than half a side that overlaps it and scores above
      // second_drogue_cc_ratio x cc_thr, or lies apart and verifies too,
      // makes the frame ambiguous (a copy beside the drogue was taken on
      // frame 0 and published 37 cm off). Nothing is found; the fallback is
      // not tried (it would pick one of the two as well).
      if (second_drogue(i, roi_half)) {
        d.tm_reason = Reject::Ambiguous;
        return d;
      }
      d.found = true;
      d.method = Method::TemplateMatch;
      d.tm_reason = Reject::None;
      d.roi = imaging::Rect{2 * roi_half.x, 2 * roi_half.y, t.full_width, t.full_height};
      d.best_template = c.templ;
      d.centre_x = 2.0F * v.cx + 0.5F;
      d.centre_y = 2.0F * v.cy + 0.5F;
      d.centre_radius = 2.0F * v.radius;
      d.centre_occluded = v.occluded;
      d.rim_coverage = v.rim;
      return d;
    }
  }

  // Fallback: the whole half-resolution image, no location test.
  if (!config_.fallback_enabled) return d;
  fallback_min_diameter_ = config_.min_centre_diameter;
  if (config_.fallback_bank_margin > 0.0F && count_ > 0) {
    int smallest = bank_[0].full_width;
    for (int k = 0; k < count_; ++k) {
      const Template& t = bank_[k];
      const int side = t.full_width < t.full_height ? t.full_width : t.full_height;
      if (side < smallest) smallest = side;
    }
    const float bound = static_cast<float>(smallest) / config_.drogue_to_centre_ratio /
                        config_.fallback_bank_margin;
    if (bound > fallback_min_diameter_) fallback_min_diameter_ = bound;
  }
  const RegionVerdict v = verify_area(grey_half_.view().bounds(), false);
  d.fallback_reason = v.reason;
  if (!v.ok) return d;
  d.found = true;
  d.method = Method::Fallback;
  d.centre_x = 2.0F * v.cx + 0.5F;
  d.centre_y = 2.0F * v.cy + 0.5F;
  d.centre_radius = 2.0F * v.radius;
  d.centre_occluded = v.occluded;
  d.rim_coverage = v.rim;
  const float half_side = config_.drogue_to_centre_ratio * d.centre_radius;
  const int side = static_cast<int>(std::lround(2.0F * half_side));
  d.roi = imaging::Rect{static_cast<int>(std::lround(d.centre_x - half_side + 0.5F)),
                        static_cast<int>(std::lround(d.centre_y - half_side + 0.5F)), side, side};
  return d;
}

int Detector::extract_dark_centre_contour(imaging::ConstImageU8 frame, const imaging::Rect& roi,
                                          int threshold, ContourPoint* out, int capacity,
                                          imaging::ConstImageU8 probe_mask) noexcept {
  return detector::extract_dark_centre_contour(contour_, frame, roi, threshold, out, capacity,
                                               probe_mask);
}

int extract_dark_centre_contour(ContourWorkspace& ws, imaging::ConstImageU8 frame,
                                const imaging::Rect& roi, int threshold, ContourPoint* out,
                                int capacity, imaging::ConstImageU8 probe_mask) noexcept {
  if (frame.empty() || out == nullptr || capacity <= 0 || frame.width() > imaging::kMaxFrameWidth ||
      frame.height() > imaging::kMaxFrameHeight) {
    return 0;
  }
  if (!ws.labels.resize(frame.width(), frame.height())) return 0;
  const bool mask_ok = !probe_mask.empty() && probe_mask.width() == frame.width() &&
                       probe_mask.height() == frame.height();
  const imaging::ConstImageU8 m = mask_ok ? probe_mask : imaging::ConstImageU8{};
  const int n = ws.table.label(frame, m, roi, threshold, ws.labels.view());
  if (n <= 0) return 0;
  const imaging::Rect a = ws.table.area();
  int largest = 0;
  for (int i = 1; i <= n; ++i) {
    const int ar = ws.table.region(i).area;
    if (ar > largest) largest = ar;
  }
  // Among the sizeable regions (>= 1/5 of the largest), the nearest the centre.
  const float rcx = static_cast<float>(roi.x) + 0.5F * static_cast<float>(roi.width - 1);
  const float rcy = static_cast<float>(roi.y) + 0.5F * static_cast<float>(roi.height - 1);
  int pick = 0;
  float pick_d2 = 0.0F;
  for (int i = 1; i <= n; ++i) {
    const Region& r = ws.table.region(i);
    if (r.area < 4 || r.area * 5 < largest) continue;
    const float dx = r.centroid_x() - rcx;
    const float dy = r.centroid_y() - rcy;
    const float d2 = dx * dx + dy * dy;
    if (pick == 0 || d2 < pick_d2) {
      pick = i;
      pick_d2 = d2;
    }
  }
  (void)a;
  if (pick == 0) return 0;
  return ws.table.contour(pick, ws.labels.view(), m, 1.0F, 0.0F, out, capacity);
}

}  // namespace aarvis::detector
