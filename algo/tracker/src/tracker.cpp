#include "aarvis/tracker/tracker.hpp"

#include <cmath>
#include <cstddef>

#include "aarvis/imaging/downsample.hpp"
#include "aarvis/imaging/gradient.hpp"
#include "aarvis/imaging/kernels.hpp"

namespace aarvis::tracker {

namespace {

constexpr double kInf = 1e300;

bool finite(double v) noexcept { return std::isfinite(v); }
bool finite(float v) noexcept { return std::isfinite(v); }

double clampd(double v, double lo, double hi) noexcept { return v < lo ? lo : (v > hi ? hi : v); }

// Solves the symmetric n x n system (n = 2: the translation block of h, n = 3:
// all of it) by Cramer's rule. h = (ss, sx, sy, xx, xy, yy) over (p1, p2, p3).
bool solve(int n, const double h[6], const double rhs[3], double dp[3]) noexcept {
  dp[0] = dp[1] = dp[2] = 0.0;
  if (n == 2) {
    const double a = h[3];
    const double b = h[4];
    const double d = h[5];
    const double det = a * d - b * b;
    const double tr = a + d;
    if (!(tr > 0.0) || !(det > 1e-12 * tr * tr)) return false;
    dp[1] = (d * rhs[1] - b * rhs[2]) / det;
    dp[2] = (a * rhs[2] - b * rhs[1]) / det;
    return true;
  }
  const double a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5];
  const double c00 = d * f - e * e;
  const double c01 = c * e - b * f;
  const double c02 = b * e - c * d;
  const double det = a * c00 + b * c01 + c * c02;
  const double tr = a + d + f;
  if (!(tr > 0.0) || !(det > 1e-15 * tr * tr * tr)) return false;
  const double c11 = a * f - c * c;
  const double c12 = b * c - a * e;
  const double c22 = a * d - b * b;
  dp[0] = (c00 * rhs[0] + c01 * rhs[1] + c02 * rhs[2]) / det;
  dp[1] = (c01 * rhs[0] + c11 * rhs[1] + c12 * rhs[2]) / det;
  dp[2] = (c02 * rhs[0] + c12 * rhs[1] + c22 * rhs[2]) / det;
  return true;
}

// 3x3 dilation (max) of a mask, in place: a horizontal pass, then a vertical
// one that keeps the previous row's original values.
void dilate3(imaging::ImageU8 m) noexcept {
  const int w = m.width();
  const int h = m.height();
  if (w <= 0 || h <= 0 || w > imaging::kMaxFrameWidth) return;
  for (int y = 0; y < h; ++y) {
    std::uint8_t* r = m.row(y);
    std::uint8_t prev = 0;
    for (int x = 0; x < w; ++x) {
      const std::uint8_t cur = r[x];
      const std::uint8_t next = x + 1 < w ? r[x + 1] : 0;
      std::uint8_t v = cur > prev ? cur : prev;
      v = next > v ? next : v;
      r[x] = v;
      prev = cur;
    }
  }
  std::uint8_t above[imaging::kMaxFrameWidth];
  std::uint8_t here[imaging::kMaxFrameWidth];
  for (int x = 0; x < w; ++x) above[x] = 0;
  for (int y = 0; y < h; ++y) {
    std::uint8_t* r = m.row(y);
    const std::uint8_t* below = y + 1 < h ? m.row(y + 1) : nullptr;
    for (int x = 0; x < w; ++x) here[x] = r[x];
    for (int x = 0; x < w; ++x) {
      std::uint8_t v = here[x] > above[x] ? here[x] : above[x];
      if (below != nullptr && below[x] > v) v = below[x];
      r[x] = v;
    }
    for (int x = 0; x < w; ++x) above[x] = here[x];
  }
}

bool config_ok(const TrackerConfig& c) noexcept {
  return c.levels >= 1 && c.levels <= kMaxLevels && c.max_iterations >= 1 &&
         c.max_iterations <= 100 && c.finest_max_iterations >= 0 &&
         c.finest_max_iterations <= 100 && c.mae_patience >= 1 && c.eps >= 0.0f && finite(c.eps) &&
         finite(c.thr_mae) && finite(c.thr_jump_px) && finite(c.thr_jump_width_px) &&
         finite(c.thr_in_image) && c.mask_sigma > 0.0f && finite(c.mask_sigma) &&
         c.search_margin >= 0.0f && c.search_margin <= 4.0f && finite(c.min_share_for_scale) &&
         c.min_share_for_scale >= 0.0f && c.min_share_for_scale <= 1.0f && c.probe_dilate_px >= 0 &&
         c.probe_dilate_px <= 3 && finite(c.max_scale_variance_ratio) &&
         c.max_scale_variance_ratio >= 0.0f && finite(c.mae_photometric_band) &&
         (c.mae_photometric_band == 0.0f ||
          (c.mae_photometric_band >= 1.0f && c.mae_photometric_band <= 8.0f));
}

}  // namespace

Tracker::Tracker(const TrackerConfig& config) noexcept { configure(config); }

bool Tracker::configure(const TrackerConfig& config) noexcept {
  if (!config_ok(config)) return false;
  config_ = config;
  return true;
}

bool Tracker::set_probe_mask(imaging::ConstImageU8 mask) noexcept {
  probe_set_ = false;
  probe_w_ = probe_h_ = 0;
  if (mask.empty()) return true;
  if (mask.width() > imaging::kMaxFrameWidth || mask.height() > imaging::kMaxFrameHeight)
    return false;
  // As many levels as the mask allows (each at least 1 pixel), up to the most
  // any base level plus levels can need.
  int levels = 1;
  while (levels < kMaxBaseLog2 + kMaxLevels && (mask.width() >> levels) >= 1 &&
         (mask.height() >> levels) >= 1)
    ++levels;
  if (!probe_.build(mask, levels)) return false;
  for (int j = 0; j < levels; ++j) {
    for (int k = 0; k < config_.probe_dilate_px; ++k) dilate3(probe_.mutable_level(j));
  }
  probe_set_ = true;
  probe_w_ = mask.width();
  probe_h_ = mask.height();
  return true;
}

bool Tracker::probe_active() const noexcept {
  return config_.use_probe_mask && probe_set_ && probe_w_ == frame_w_ && probe_h_ == frame_h_ &&
         base_log2_ + levels_ <= probe_.levels();
}

int Tracker::template_pixels(int level) const noexcept {
  if (level < 0 || level >= levels_) return 0;
  return lt_[level].count;
}

void Tracker::propagate_to_finer(const double in[3], double out[3]) noexcept {
  out[0] = in[0];
  out[1] = 2.0 * in[1];
  out[2] = 2.0 * in[2];
}

void Tracker::set_warp(float p1, float p2, float p3) noexcept {
  p_[0] = static_cast<double>(p1);
  p_[1] = static_cast<double>(p2);
  p_[2] = static_cast<double>(p3);
  v_[0] = v_[1] = v_[2] = 0.0;
  have_v_ = false;
  scale_rate_ = 0.0;
  scale_held_ = false;
  last_roi_ = roi_of(1.0 + p_[0], c0x_ + p_[1], c0y_ + p_[2]);
}

RoiF Tracker::roi_of(double s, double tx, double ty) const noexcept {
  const double w = s * static_cast<double>(roi_w_);
  const double h = s * static_cast<double>(roi_h_);
  return RoiF{static_cast<float>(tx - 0.5 * w), static_cast<float>(ty - 0.5 * h),
              static_cast<float>(w), static_cast<float>(h)};
}

InitStatus Tracker::init(imaging::ConstImageU8 frame, const RoiF& roi) noexcept {
  tracking_ = false;
  levels_ = 0;
  if (!config_ok(config_)) return InitStatus::BadConfig;
  if (frame.empty() || frame.width() > imaging::kMaxFrameWidth ||
      frame.height() > imaging::kMaxFrameHeight || frame.width() < 2 || frame.height() < 2)
    return InitStatus::BadFrame;
  if (!finite(static_cast<double>(roi.x)) || !finite(static_cast<double>(roi.y)) ||
      !(roi.width >= 1.0f) || !(roi.height >= 1.0f) ||
      !(roi.width <= static_cast<float>(4 * imaging::kMaxFrameWidth)) ||
      !(roi.height <= static_cast<float>(4 * imaging::kMaxFrameHeight)))
    return InitStatus::BadRoi;

  const double rw = static_cast<double>(roi.width);
  const double rh = static_cast<double>(roi.height);
  const double side = rw > rh ? rw : rh;
  int b = 0;
  while (b < kMaxBaseLog2 && side > static_cast<double>(kMaxTemplateSide << b)) ++b;
  int levels = config_.levels;
  const double min_side = rw < rh ? rw : rh;
  while (levels > 1 && min_side / static_cast<double>(1 << (b + levels - 1)) <
                           static_cast<double>(kMinCoarseSide))
    --levels;
  if (min_side / static_cast<double>(1 << b) < static_cast<double>(kMinCoarseSide))
    return InitStatus::TooSmall;

  const double fx0 = std::floor(static_cast<double>(roi.x));
  const double fy0 = std::floor(static_cast<double>(roi.y));
  const double fx1 = std::ceil(static_cast<double>(roi.x) + rw);
  const double fy1 = std::ceil(static_cast<double>(roi.y) + rh);
  const double fw = static_cast<double>(frame.width());
  const double fh = static_cast<double>(frame.height());
  if (fx1 <= 0.0 || fy1 <= 0.0 || fx0 >= fw || fy0 >= fh) return InitStatus::BadRoi;
  const imaging::Rect crop{static_cast<int>(fx0), static_cast<int>(fy0),
                           static_cast<int>(fx1 - fx0), static_cast<int>(fy1 - fy0)};
  if (!tpl_.build(frame, crop, b, levels, config_.smooth_pyramid)) return InitStatus::TooSmall;

  base_log2_ = b;
  levels_ = levels;
  frame_w_ = frame.width();
  frame_h_ = frame.height();
  roi_w_ = roi.width;
  roi_h_ = roi.height;
  c0x_ = static_cast<double>(roi.x) + 0.5 * rw;
  c0y_ = static_cast<double>(roi.y) + 0.5 * rh;
  const imaging::Rect reg = tpl_.region();

  // Mask M at the base level: circle of diameter max(w, h) around the ROI
  // centre, times a Gaussian, restricted to the ROI (T is the ROI crop).
  const double radius = 0.5 * side;
  const double sigma = static_cast<double>(config_.mask_sigma) * side;
  const double f0 = static_cast<double>(1 << b);
  {
    const imaging::ConstImageF t0 = tpl_.level(0);
    if (!mask_a_.resize(t0.width(), t0.height())) return InitStatus::TooSmall;
    imaging::ImageF m = mask_a_.view();
    for (int yy = 0; yy < m.height(); ++yy) {
      const double uy = static_cast<double>(reg.y) + f0 * (yy + 0.5);
      float* row = m.row(yy);
      for (int xx = 0; xx < m.width(); ++xx) {
        const double ux = static_cast<double>(reg.x) + f0 * (xx + 0.5);
        const bool in_roi =
            ux >= static_cast<double>(roi.x) && ux <= static_cast<double>(roi.x) + rw &&
            uy >= static_cast<double>(roi.y) && uy <= static_cast<double>(roi.y) + rh;
        const double dx = ux - c0x_;
        const double dy = uy - c0y_;
        const double r2 = dx * dx + dy * dy;
        double w = 0.0;
        if (in_roi) {
          if (!config_.use_drogue_mask) {
            w = 1.0;
          } else if (r2 <= radius * radius) {
            w = std::exp(-r2 / (2.0 * sigma * sigma));
          }
        }
        row[xx] = static_cast<float>(w);
      }
    }
  }

  int offset = 0;
  for (int j = 0; j < levels; ++j) {
    const imaging::ConstImageF t = tpl_.level(j);
    imaging::FixedImage<float, kTemplateCapacitySide, kTemplateCapacitySide>& mcur =
        (j % 2 == 0) ? mask_a_ : mask_b_;
    if (mcur.width() != t.width() || mcur.height() != t.height()) return InitStatus::TooSmall;
    if (!grad_x_.resize(t.width(), t.height()) || !grad_y_.resize(t.width(), t.height()) ||
        !imaging::gradient_central(t, grad_x_.view(), grad_y_.view()))
      return InitStatus::TooSmall;
    const double k = static_cast<double>(1 << (b + j));
    const double ox = (static_cast<double>(reg.x) - c0x_) / k + 0.5;
    const double oy = (static_cast<double>(reg.y) - c0y_) / k + 0.5;
    LevelTemplate& lt = lt_[j];
    lt = LevelTemplate{};
    lt.offset = offset;
    const imaging::ConstImageF m = mcur.view();
    // Border pixels are left out: their gradient is one-sided, and with the
    // smooth filter the outer ring of levels > 0 saw replicated edge pixels
    // (which the image pyramid, built over a larger region, does not).
    const int ring = (config_.smooth_pyramid && j > 0) ? 2 : 1;
    // P at this level (the conservative max pyramid), looked up as step() does.
    const bool drop_probe = config_.exclude_probe_from_template && probe_active();
    const imaging::ConstImageU8 pm =
        drop_probe ? probe_.level(base_log2_ + j) : imaging::ConstImageU8{};
    for (int yy = ring; yy < t.height() - ring; ++yy) {
      const float* tr = t.row(yy);
      const float* mr = m.row(yy);
      const float* gxr = static_cast<imaging::ConstImageF>(grad_x_.view()).row(yy);
      const float* gyr = static_cast<imaging::ConstImageF>(grad_y_.view()).row(yy);
      for (int xx = ring; xx < t.width() - ring; ++xx) {
        if (!(mr[xx] > 1e-4f)) continue;
        const double xc = ox + xx;
        const double yc = oy + yy;
        if (drop_probe) {
          const double mx = xc + c0x_ / k;
          const double my = yc + c0y_ / k;
          if (mx >= 0.0 && my >= 0.0 && mx < static_cast<double>(pm.width()) &&
              my < static_cast<double>(pm.height()) &&
              pm.at(static_cast<int>(mx), static_cast<int>(my)) != 0) {
            ++lt.excluded;
            continue;
          }
        }
        if (offset >= kPixelCapacity) return InitStatus::TooSmall;
        const auto i = static_cast<std::size_t>(offset);
        px_[i] = static_cast<float>(xc);
        py_[i] = static_cast<float>(yc);
        pt_[i] = tr[xx];
        pm_[i] = mr[xx];
        pgx_[i] = gxr[xx];
        pgy_[i] = gyr[xx];
        pgs_[i] = static_cast<float>(xc * static_cast<double>(gxr[xx]) +
                                     yc * static_cast<double>(gyr[xx]));
        const double w = static_cast<double>(mr[xx]);
        const double gs = static_cast<double>(pgs_[i]);
        const double gx = static_cast<double>(gxr[xx]);
        const double gy = static_cast<double>(gyr[xx]);
        lt.h[0] += w * gs * gs;
        lt.h[1] += w * gs * gx;
        lt.h[2] += w * gs * gy;
        lt.h[3] += w * gx * gx;
        lt.h[4] += w * gx * gy;
        lt.h[5] += w * gy * gy;
        lt.m_sum += w;
        ++offset;
        ++lt.count;
      }
    }
    if (lt.count < kMinPixels || lt.count > kMaxTemplatePixels) return InitStatus::TooSmall;
    const double zero[3] = {0, 0, 0};
    double dp[3];
    if (!solve(j == 0 ? 3 : 2, lt.h, zero, dp)) return InitStatus::TooFlat;
    if (j + 1 < levels) {
      imaging::FixedImage<float, kTemplateCapacitySide, kTemplateCapacitySide>& mnext =
          (j % 2 == 0) ? mask_b_ : mask_a_;
      if (!mnext.resize(t.width() / 2, t.height() / 2) ||
          !imaging::downsample_by_2(m, mnext.view()))
        return InitStatus::TooSmall;
    }
  }

  p_[0] = p_[1] = p_[2] = 0.0;
  v_[0] = v_[1] = v_[2] = 0.0;
  have_v_ = false;
  scale_rate_ = 0.0;
  scale_held_ = false;
  a_ref_ = 1.0;
  c_ref_ = 0.0;
  last_roi_ = roi;
  tracking_ = true;
  return InitStatus::Ok;
}

InitStatus Tracker::refresh(imaging::ConstImageU8 frame, const RoiF& roi) noexcept {
  const double s_old = 1.0 + p_[0];
  const double v[3] = {v_[0], v_[1], v_[2]};
  const double rate = scale_rate_;
  const bool had_v = have_v_ && tracking_ && s_old > 0.0;
  const InitStatus st = init(frame, roi);
  if (st == InitStatus::Ok && had_v) {
    // p1 is relative to the template's size: the new template is s_old times
    // the old one. Translations are in frame pixels.
    v_[0] = v[0] / s_old;
    v_[1] = v[1];
    v_[2] = v[2];
    scale_rate_ = rate / s_old;
    have_v_ = true;
  }
  return st;
}

int Tracker::evaluate(int j, const double pl[3], LevelRun* run, double h[6],
                      double rhs[3]) noexcept {
  const LevelTemplate& lt = lt_[j];
  const imaging::ConstImageF img = img_.level(j);
  const int n = lt.count;
  for (int q = 0; q < 6; ++q) h[q] = 0.0;
  rhs[0] = rhs[1] = rhs[2] = 0.0;
  run->used = 0;
  if (img.width() < 2 || img.height() < 2) return 0;
  const double k = static_cast<double>(1 << (base_log2_ + j));
  const float s = static_cast<float>(1.0 + pl[0]);
  // Template centre in level-j pixel-centre coordinates: of the region image
  // and of the whole frame (for the probe mask).
  const double cx = c0x_ / k + pl[1];
  const double cy = c0y_ / k + pl[2];
  const float rx = static_cast<float>(cx - static_cast<double>(img_.origin_x(j)) - 0.5);
  const float ry = static_cast<float>(cy - static_cast<double>(img_.origin_y(j)) - 0.5);
  const float* base = img.data();
  const std::ptrdiff_t stride = img.stride_bytes() / static_cast<std::ptrdiff_t>(sizeof(float));
  const int w = img.width();
  const int hh = img.height();
  const float* xs = &px_[static_cast<std::size_t>(lt.offset)];
  const float* ys = &py_[static_cast<std::size_t>(lt.offset)];
  const bool probe = probe_active();
  const imaging::ConstImageU8 pm = probe ? probe_.level(base_log2_ + j) : imaging::ConstImageU8{};
  const float pdx = static_cast<float>(cx - 0.5) + 0.5f;  // + 0.5: round half up below
  const float pdy = static_cast<float>(cy - 0.5) + 0.5f;

  // Warp and bilinear sampling (kernels.hpp: SIMD, bit-exact with its
  // reference), then the probe mask on the sampled points.
  int used = imaging::kernels::warp_bilinear(base, stride, w, hh, xs, ys, n, s, rx, ry, warped_,
                                             used_);
  if (probe) {
    for (int i = 0; i < n; ++i) {
      if (used_[static_cast<std::size_t>(i)] == 0) continue;
      const float mx = s * xs[i] + pdx;
      const float my = s * ys[i] + pdy;
      if (mx >= 0.0f && my >= 0.0f && mx < static_cast<float>(pm.width()) &&
          my < static_cast<float>(pm.height()) &&
          pm.at(static_cast<int>(mx), static_cast<int>(my)) != 0) {
        used_[static_cast<std::size_t>(i)] = 0;
        --used;
      }
    }
  }
  run->used = used;
  if (used < kMinPixels) return used;

  const float* ts = &pt_[static_cast<std::size_t>(lt.offset)];
  const float* ms = &pm_[static_cast<std::size_t>(lt.offset)];
  // Illumination (GainBias): T ~ a * I + c fitted over the used pixels by
  // weighted least squares, so the residual e = a * I + c - T is the one the
  // geometric step minimises too (one objective in template grey levels; the
  // degenerate a -> 0 leaves the template's own contrast as the error).
  double a = 1.0;
  double c = 0.0;
  // thrA's model at the coarsest level (mae_photometric_band): the same fit
  // with the gain held in its band about the last accepted frame's gain and
  // the bias refitted for it (the mean level itself is not banded).
  double ab = a_ref_;
  double cb = c_ref_;
  const bool banded = config_.illumination == Illumination::GainBias &&
                      config_.mae_photometric_band > 0.0f && j == levels_ - 1;
  if (config_.illumination == Illumination::GainBias) {
    // kernels.hpp: double sums, SIMD in two lanes.
    const imaging::kernels::PhotometricSums ps =
        imaging::kernels::photometric_sums(warped_, used_, ts, ms, n);
    const double sw = ps.sw;
    const double st = ps.st;
    const double si = ps.si;
    const double sii = ps.sii;
    const double sti = ps.sti;
    if (sw > 0.0) {
      const double mt = st / sw;
      const double mi = si / sw;
      const double vi = sii / sw - mi * mi;
      const double ct = sti / sw - mt * mi;
      a = vi > 1e-3 ? clampd(ct / vi, 0.125, 8.0) : 1.0;
      c = mt - a * mi;
      ab = a;
      cb = c;
      if (banded) {
        // The gain held in its band about the last accepted frame's, the
        // bias refitted for it (least squares: the means still match, so a
        // change of mean level alone stays explained).
        const double band = static_cast<double>(config_.mae_photometric_band);
        const double lo = clampd(a_ref_ / band, 0.125, 8.0);
        const double hi = clampd(a_ref_ * band, 0.125, 8.0);
        ab = vi > 1e-3 ? clampd(ct / vi, lo, hi) : clampd(a_ref_, lo, hi);
        cb = mt - ab * mi;
      }
    }
  }
  run->a_band = ab;
  run->c_band = cb;
  run->gain = static_cast<float>(1.0 / a);  // I ~ gain * T + bias
  run->bias = static_cast<float>(-c / a);
  const float fa = static_cast<float>(a);
  const float fc = static_cast<float>(c);

  const float* gxs = &pgx_[static_cast<std::size_t>(lt.offset)];
  const float* gys = &pgy_[static_cast<std::size_t>(lt.offset)];
  const float* gss = &pgs_[static_cast<std::size_t>(lt.offset)];
  const bool full = j == 0;
  const bool own_h = config_.hessian_from_used_pixels;
  // Residual and Gauss-Newton sums (kernels.hpp: SIMD, float blocks summed
  // in double; within 2e-6 of the terms' magnitude of the scalar reference).
  const imaging::kernels::IciaSums sums = imaging::kernels::icia_sums(
      warped_, used_, ts, ms, gxs, gys, gss, n, fa, fc, full, own_h);
  const double abs_sum = sums.abs_sum;
  for (int q = 0; q < 3; ++q) rhs[q] = sums.r[q];
  for (int q = 0; q < 6; ++q) h[q] = own_h ? sums.h[q] : lt.h[q];
  run->mae = static_cast<float>(abs_sum / used);
  run->mae_band = run->mae;
  if (banded && (ab != a || cb != c)) {
    const float fab = static_cast<float>(ab);
    const float fcb = static_cast<float>(cb);
    double band_sum = 0.0;
    for (int i = 0; i < n; ++i) {
      if (used_[static_cast<std::size_t>(i)] == 0) continue;
      band_sum +=
          static_cast<double>(std::fabs(fab * warped_[static_cast<std::size_t>(i)] + fcb - ts[i]));
    }
    run->mae_band = static_cast<float>(band_sum / used);
  }
  return used;
}

namespace {
// Variance of p1 from a (p1, p2, p3) Hessian (upper triangle): (H^-1)_00.
double p1_variance(const double h[6]) noexcept {
  const double det = h[0] * (h[3] * h[5] - h[4] * h[4]) - h[1] * (h[1] * h[5] - h[4] * h[2]) +
                     h[2] * (h[1] * h[4] - h[3] * h[2]);
  if (!(det > 0.0)) return kInf;
  return (h[3] * h[5] - h[4] * h[4]) / det;
}
}  // namespace

Tracker::LevelRun Tracker::run_level(int j, double pl[3], bool* scale_used,
                                     float* variance_ratio) noexcept {
  LevelRun run;
  run.a_band = a_ref_;
  run.c_band = c_ref_;
  int nparams = j == 0 ? 3 : 2;
  if (scale_used != nullptr) *scale_used = nparams == 3;
  double best_mae = kInf;
  double best[3] = {pl[0], pl[1], pl[2]};
  float best_gain = 1.0f;
  float best_bias = 0.0f;
  float best_mae_band = 0.0f;
  double best_a_band = a_ref_;
  double best_c_band = c_ref_;
  int stall = 0;
  run.stop = StopReason::MaxIterations;
  const int cap = j == 0 && config_.finest_max_iterations > 0 ? config_.finest_max_iterations
                                                              : config_.max_iterations;
  for (int it = 0; it < cap; ++it) {
    double h[6];
    double rhs[3];
    run.iterations = it + 1;
    const int used = evaluate(j, pl, &run, h, rhs);
    if (used < kMinPixels) {
      run.stop = StopReason::TooFewPixels;
      break;
    }
    if (it == 0 && nparams == 3) {
      // Scale only from a view that shows enough of the drogue.
      const int total = lt_[0].count + lt_[0].excluded;
      bool hold = static_cast<double>(used) <
                  static_cast<double>(config_.min_share_for_scale) * static_cast<double>(total);
      if (config_.hessian_from_used_pixels) {
        const double ratio = p1_variance(h) / p1_variance(lt_[0].h);
        if (variance_ratio != nullptr)
          *variance_ratio = static_cast<float>(ratio < 1e6 ? ratio : 1e6);
        if (config_.max_scale_variance_ratio > 0.0f &&
            !(ratio <= static_cast<double>(config_.max_scale_variance_ratio)))
          hold = true;
      }
      if (hold) {
        nparams = 2;
        if (scale_used != nullptr) *scale_used = false;
      }
    }
    const double mae = static_cast<double>(run.mae);
    if (mae < best_mae) {
      best_mae = mae;
      best[0] = pl[0];
      best[1] = pl[1];
      best[2] = pl[2];
      best_gain = run.gain;
      best_bias = run.bias;
      best_mae_band = run.mae_band;
      best_a_band = run.a_band;
      best_c_band = run.c_band;
      stall = 0;
    } else if (++stall >= config_.mae_patience) {
      pl[0] = best[0];
      pl[1] = best[1];
      pl[2] = best[2];
      run.mae = static_cast<float>(best_mae);
      run.gain = best_gain;
      run.bias = best_bias;
      run.mae_band = best_mae_band;
      run.a_band = best_a_band;
      run.c_band = best_c_band;
      run.stop = StopReason::MaeStalled;
      break;
    }
    double dp[3];
    if (!solve(nparams, h, rhs, dp) || !(1.0 + dp[0] > 0.5) || !finite(dp[1]) || !finite(dp[2])) {
      run.stop = StopReason::Singular;
      break;
    }
    // Inverse compositional update, closed form: W <- W o W(dp)^-1, i.e.
    // s' = s / (1 + dp1), c' = c - s * (dp2, dp3) / (1 + dp1).
    const double s = 1.0 + pl[0];
    const double inv = 1.0 / (1.0 + dp[0]);
    pl[0] = s * inv - 1.0;
    pl[1] -= s * dp[1] * inv;
    pl[2] -= s * dp[2] * inv;
    const double norm = std::sqrt(dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]);
    if (norm <= static_cast<double>(config_.eps)) {
      run.stop = StopReason::SmallStep;
      break;
    }
  }
  return run;
}

TrackResult Tracker::step(imaging::ConstImageU8 frame) noexcept {
  TrackResult r;
  r.levels_used = levels_;
  r.base_log2 = base_log2_;
  if (!tracking_) {
    r.criterion = Criterion::NotInitialised;
    r.fired = criterion_bit(Criterion::NotInitialised);
    return r;
  }
  if (frame.empty() || frame.width() != frame_w_ || frame.height() != frame_h_) {
    tracking_ = false;
    r.criterion = Criterion::BadFrame;
    r.fired = criterion_bit(Criterion::BadFrame);
    return r;
  }

  // Start (and thrB reference): the last warp, plus its last change.
  const bool cv = config_.constant_velocity && have_v_;
  const double pq[3] = {p_[0] + (cv ? v_[0] : 0.0), p_[1] + (cv ? v_[1] : 0.0),
                        p_[2] + (cv ? v_[2] : 0.0)};
  // Image pyramid over the predicted ROI neighbourhood only.
  const RoiF pred = roi_of(1.0 + pq[0], c0x_ + pq[1], c0y_ + pq[2]);
  const double side = static_cast<double>(pred.width > pred.height ? pred.width : pred.height);
  const double margin = static_cast<double>(config_.search_margin) * side +
                        4.0 * static_cast<double>(1 << (base_log2_ + levels_ - 1));
  const double x0 = clampd(std::floor(static_cast<double>(pred.x) - margin), -1e6, 1e6);
  const double y0 = clampd(std::floor(static_cast<double>(pred.y) - margin), -1e6, 1e6);
  const double x1 = clampd(std::ceil(static_cast<double>(pred.x + pred.width) + margin), -1e6, 1e6);
  const double y1 =
      clampd(std::ceil(static_cast<double>(pred.y + pred.height) + margin), -1e6, 1e6);
  const imaging::Rect region{static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0),
                             static_cast<int>(y1 - y0)};
  const bool have_img =
      finite(side) && img_.build(frame, region, base_log2_, levels_, config_.smooth_pyramid);

  double pl[3];
  // Frame-pixel parameters to the coarsest level (inverse of eq. 10 applied
  // levels-1 times, and the base level factor).
  const double kc = static_cast<double>(1 << (base_log2_ + levels_ - 1));
  pl[0] = pq[0];
  pl[1] = pq[1] / kc;
  pl[2] = pq[2] / kc;
  int used0 = 0;
  double a_band = a_ref_;
  double c_band = c_ref_;
  for (int j = levels_ - 1; j >= 0; --j) {
    LevelRun run;
    run.a_band = a_ref_;
    run.c_band = c_ref_;
    if (have_img) {
      run = run_level(j, pl, j == 0 ? &r.scale_estimated : nullptr,
                      j == 0 ? &r.scale_variance_ratio : nullptr);
    } else {
      run.stop = StopReason::TooFewPixels;
    }
    r.mae[j] = run.mae;
    if (j == levels_ - 1) {
      r.mae_coarse = run.mae_band;
      a_band = run.a_band;
      c_band = run.c_band;
      r.mae_gain = static_cast<float>(1.0 / a_band);  // I ~ gain * T + bias
      r.mae_bias = static_cast<float>(-c_band / a_band);
    }
    r.iterations[j] = run.iterations;
    r.stop[j] = run.stop;
    if (j == 0) {
      used0 = run.used;
      r.gain = run.gain;
      r.bias = run.bias;
    }
    if (j > 0) {
      double next[3];
      propagate_to_finer(pl, next);
      pl[0] = next[0];
      pl[1] = next[1];
      pl[2] = next[2];
    }
  }
  const double k0 = static_cast<double>(1 << base_log2_);
  // A held scale follows the smoothed scale rate of the frames before the
  // hold (constant_velocity), not the last frame-to-frame change.
  const double np1 =
      r.scale_estimated ? pl[0] : p_[0] + (config_.constant_velocity ? scale_rate_ : 0.0);
  const double np2 = pl[1] * k0;
  const double np3 = pl[2] * k0;
  r.p[0] = static_cast<float>(np1);
  r.p[1] = static_cast<float>(np2);
  r.p[2] = static_cast<float>(np3);
  r.probe_mask_applied = probe_active();
  r.in_image_share = lt_[0].count > 0 ? static_cast<float>(used0) /
                                            static_cast<float>(lt_[0].count + lt_[0].excluded)
                                      : 0.0f;
  r.roi = roi_of(1.0 + np1, c0x_ + np2, c0y_ + np3);

  // Switching criteria (paper section 4.1 / 5.1.2), all evaluated.
  std::uint8_t fired = 0;
  const bool finite_warp = finite(np1) && finite(np2) && finite(np3);
  if (!finite_warp || !(1.0 + np1 >= 0.25 && 1.0 + np1 <= 4.0))
    fired |= criterion_bit(Criterion::Diverged);
  if (!(r.in_image_share >= config_.thr_in_image)) fired |= criterion_bit(Criterion::InImageShare);
  if (!(r.mae_coarse <= config_.thr_mae)) fired |= criterion_bit(Criterion::MaeCoarse);
  const RoiF ref = config_.constant_velocity ? pred : last_roi_;
  r.jump_xy_px = std::fmax(std::fabs(r.roi.x - ref.x), std::fabs(r.roi.y - ref.y));
  r.jump_width_px = std::fabs(r.roi.width - ref.width);
  const float thr_k = config_.thr_jump_in_base_pixels ? static_cast<float>(1 << base_log2_) : 1.0f;
  if (!(std::fabs(r.roi.x - ref.x) <= thr_k * config_.thr_jump_px) ||
      !(std::fabs(r.roi.y - ref.y) <= thr_k * config_.thr_jump_px))
    fired |= criterion_bit(Criterion::RoiJump);
  // The width was not measured while the scale was held: the first frame
  // that measures it again is not a width jump (thrB's x / y test stays).
  const bool release = r.scale_estimated && scale_held_;
  if (!release && !(r.jump_width_px <= thr_k * config_.thr_jump_width_px))
    fired |= criterion_bit(Criterion::RoiScaleJump);
  r.fired = fired;
  // The first that fired, in order of severity.
  r.criterion = Criterion::None;
  const Criterion order[] = {Criterion::Diverged, Criterion::InImageShare, Criterion::MaeCoarse,
                             Criterion::RoiJump, Criterion::RoiScaleJump};
  for (int q = 4; q >= 0; --q) {
    if ((fired & criterion_bit(order[q])) != 0) r.criterion = order[q];
  }
  r.lost = fired != 0;
  if (r.lost) {
    tracking_ = false;
  } else {
    if (r.scale_estimated) {
      const double d = np1 - p_[0];
      scale_rate_ = have_v_ ? 0.8 * scale_rate_ + 0.2 * d : d;
    }
    scale_held_ = !r.scale_estimated;
    v_[0] = np1 - p_[0];
    v_[1] = np2 - p_[1];
    v_[2] = np3 - p_[2];
    have_v_ = true;
    p_[0] = np1;
    p_[1] = np2;
    p_[2] = np3;
    last_roi_ = r.roi;
    a_ref_ = a_band;
    c_ref_ = c_band;
  }
  return r;
}

}  // namespace aarvis::tracker
