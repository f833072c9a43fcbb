// The float kernels of kernels.hpp: the tracker's ICIA warp and sums.
// Compiled with -ffp-contract=off (CMakeLists.txt): a fused multiply-add
// rounds once where the reference rounds twice, and GCC fuses on aarch64 by
// default, so without it neither the warp's bit-exactness nor the same
// results on both machines would hold.
#include <cmath>
#include <cstring>

#include "aarvis/imaging/kernels.hpp"

#include "simd_isa.hpp"

namespace aarvis::imaging::kernels {

namespace {
// One pixel of the warp reference, from i (the SIMD paths' tails).
int warp_from(const float* base, std::ptrdiff_t stride_px, int w, int h, const float* xs,
              const float* ys, int i0, int n, float s, float rx, float ry, float* out,
              std::uint8_t* used) noexcept {
  int count = 0;
  const float wmax = static_cast<float>(w - 1);
  const float hmax = static_cast<float>(h - 1);
  for (int i = i0; i < n; ++i) {
    const float x = s * xs[i] + rx;
    const float y = s * ys[i] + ry;
    out[i] = 0.0f;
    used[i] = 0;
    if (!(x >= 0.0f && y >= 0.0f && x <= wmax && y <= hmax)) continue;
    int x0 = static_cast<int>(x);
    int y0 = static_cast<int>(y);
    if (x0 > w - 2) x0 = w - 2;
    if (y0 > h - 2) y0 = h - 2;
    const float ax = x - static_cast<float>(x0);
    const float ay = y - static_cast<float>(y0);
    const float* r0 = base + static_cast<std::ptrdiff_t>(y0) * stride_px + x0;
    const float* r1 = r0 + stride_px;
    const float top = r0[0] + ax * (r0[1] - r0[0]);
    const float bot = r1[0] + ax * (r1[1] - r1[0]);
    out[i] = top + ay * (bot - top);
    used[i] = 1;
    ++count;
  }
  return count;
}

// The sums' reference from i0, added one by one in double into acc.
void sums_from(const float* v, const std::uint8_t* used, const float* t, const float* m,
               const float* gx, const float* gy, const float* gs, int i0, int n, float a, float c,
               bool full, bool with_h, IciaSums* acc) noexcept {
  for (int i = i0; i < n; ++i) {
    if (used[i] == 0) continue;
    const float e = a * v[i] + c - t[i];
    acc->abs_sum += static_cast<double>(std::fabs(e));
    const float me = m[i] * e;
    acc->r[1] += static_cast<double>(me * gx[i]);
    acc->r[2] += static_cast<double>(me * gy[i]);
    if (full) acc->r[0] += static_cast<double>(me * gs[i]);
    if (with_h) {
      acc->h[3] += static_cast<double>(m[i] * gx[i] * gx[i]);
      acc->h[4] += static_cast<double>(m[i] * gx[i] * gy[i]);
      acc->h[5] += static_cast<double>(m[i] * gy[i] * gy[i]);
      if (full) {
        acc->h[0] += static_cast<double>(m[i] * gs[i] * gs[i]);
        acc->h[1] += static_cast<double>(m[i] * gs[i] * gx[i]);
        acc->h[2] += static_cast<double>(m[i] * gs[i] * gy[i]);
      }
    }
  }
}

// The illumination sums' reference from i0, into acc.
void photometric_from(const float* v, const std::uint8_t* used, const float* t, const float* m,
                      int i0, int n, PhotometricSums* acc) noexcept {
  for (int i = i0; i < n; ++i) {
    if (used[i] == 0) continue;
    const double mm = static_cast<double>(m[i]);
    const double tt = static_cast<double>(t[i]);
    const double vv = static_cast<double>(v[i]);
    acc->sw += mm;
    acc->st += mm * tt;
    acc->si += mm * vv;
    acc->sii += mm * vv * vv;
    acc->sti += mm * tt * vv;
  }
}

// Pixels per float block of the SIMD sums: 16 products per lane.
constexpr int kBlock = 64;
}  // namespace

namespace scalar {
int warp_bilinear(const float* base, std::ptrdiff_t stride_px, int w, int h, const float* xs,
                  const float* ys, int n, float s, float rx, float ry, float* out,
                  std::uint8_t* used) noexcept {
  return warp_from(base, stride_px, w, h, xs, ys, 0, n, s, rx, ry, out, used);
}
IciaSums icia_sums(const float* v, const std::uint8_t* used, const float* t, const float* m,
                   const float* gx, const float* gy, const float* gs, int n, float a, float c,
                   bool full, bool with_h) noexcept {
  IciaSums acc;
  sums_from(v, used, t, m, gx, gy, gs, 0, n, a, c, full, with_h, &acc);
  return acc;
}
PhotometricSums photometric_sums(const float* v, const std::uint8_t* used, const float* t,
                                 const float* m, int n) noexcept {
  PhotometricSums acc;
  photometric_from(v, used, t, m, 0, n, &acc);
  return acc;
}
}  // namespace scalar

#if defined(AARVIS_KERNELS_SSE2)
namespace {
inline double hsum(__m128 x) noexcept {  // the four lanes, added in double
  const __m128d lo = _mm_cvtps_pd(x);
  const __m128d hi = _mm_cvtps_pd(_mm_movehl_ps(x, x));
  const __m128d s = _mm_add_pd(lo, hi);
  return _mm_cvtsd_f64(_mm_add_sd(s, _mm_unpackhi_pd(s, s)));
}
inline __m128 used_mask(const std::uint8_t* u) noexcept {  // lane = all ones if u[k] != 0
  std::int32_t bits = 0;
  std::memcpy(&bits, u, sizeof bits);
  const __m128i z = _mm_setzero_si128();
  const __m128i b = _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(bits), z), z);
  return _mm_castsi128_ps(_mm_cmpgt_epi32(b, z));
}
}  // namespace

int warp_bilinear(const float* base, std::ptrdiff_t stride_px, int w, int h, const float* xs,
                  const float* ys, int n, float s, float rx, float ry, float* out,
                  std::uint8_t* used) noexcept {
  if (stride_px > 32767 || w > 32767 || h > 32767)  // beyond the pmaddwd offsets below
    return warp_from(base, stride_px, w, h, xs, ys, 0, n, s, rx, ry, out, used);
  const __m128 vs = _mm_set1_ps(s);
  const __m128 vrx = _mm_set1_ps(rx);
  const __m128 vry = _mm_set1_ps(ry);
  const __m128 wmax = _mm_set1_ps(static_cast<float>(w - 1));
  const __m128 hmax = _mm_set1_ps(static_cast<float>(h - 1));
  const __m128i w2 = _mm_set1_epi32(w - 2);
  const __m128i h2 = _mm_set1_epi32(h - 2);
  const __m128 zero = _mm_setzero_ps();
  int count = 0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    __m128 x = _mm_add_ps(_mm_mul_ps(vs, _mm_loadu_ps(xs + i)), vrx);
    __m128 y = _mm_add_ps(_mm_mul_ps(vs, _mm_loadu_ps(ys + i)), vry);
    // Ordered compares: NaN is outside. Outside lanes sample (0, 0) and are
    // then zeroed, so every gather stays inside the image.
    const __m128 in = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(x, zero), _mm_cmpge_ps(y, zero)),
                                 _mm_and_ps(_mm_cmple_ps(x, wmax), _mm_cmple_ps(y, hmax)));
    x = _mm_and_ps(x, in);
    y = _mm_and_ps(y, in);
    __m128i xi = _mm_cvttps_epi32(x);
    __m128i yi = _mm_cvttps_epi32(y);
    const __m128i gx = _mm_cmpgt_epi32(xi, w2);
    const __m128i gy = _mm_cmpgt_epi32(yi, h2);
    xi = _mm_or_si128(_mm_and_si128(gx, w2), _mm_andnot_si128(gx, xi));
    yi = _mm_or_si128(_mm_and_si128(gy, h2), _mm_andnot_si128(gy, yi));
    const __m128 ax = _mm_sub_ps(x, _mm_cvtepi32_ps(xi));
    const __m128 ay = _mm_sub_ps(y, _mm_cvtepi32_ps(yi));
    // Offsets y0 stride + x0 by pmaddwd on 16-bit pairs (x0, y0) x (1, stride):
    // x0, y0 and stride are below 2^15 (levels are at most 512 x 512).
    const __m128i st = _mm_set1_epi32(static_cast<std::int32_t>(stride_px) << 16 | 1);
    const __m128i off = _mm_madd_epi16(_mm_or_si128(xi, _mm_slli_epi32(yi, 16)), st);
    alignas(16) std::int32_t o[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(o), off);
    // Each lane's two horizontal neighbours as one 64-bit load per row, then
    // de-interleaved: (p00, p01) of lanes 0..3 -> p00 x 4 and p01 x 4.
    const auto pairs = [&](std::ptrdiff_t dy, __m128* left, __m128* right) noexcept {
      const auto at = [&](int k) noexcept {
        return reinterpret_cast<const __m64*>(base + o[k] + dy);
      };
      const __m128 l01 = _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), at(0)), at(1));
      const __m128 l23 = _mm_loadh_pi(_mm_loadl_pi(_mm_setzero_ps(), at(2)), at(3));
      *left = _mm_shuffle_ps(l01, l23, _MM_SHUFFLE(2, 0, 2, 0));
      *right = _mm_shuffle_ps(l01, l23, _MM_SHUFFLE(3, 1, 3, 1));
    };
    __m128 a0;
    __m128 b0;
    __m128 a1;
    __m128 b1;
    pairs(0, &a0, &b0);
    pairs(stride_px, &a1, &b1);
    const __m128 top = _mm_add_ps(a0, _mm_mul_ps(ax, _mm_sub_ps(b0, a0)));
    const __m128 bot = _mm_add_ps(a1, _mm_mul_ps(ax, _mm_sub_ps(b1, a1)));
    const __m128 v = _mm_add_ps(top, _mm_mul_ps(ay, _mm_sub_ps(bot, top)));
    _mm_storeu_ps(out + i, _mm_and_ps(v, in));
    const int bits = _mm_movemask_ps(in);
    for (int k = 0; k < 4; ++k) {
      const int b = (bits >> k) & 1;
      used[i + k] = static_cast<std::uint8_t>(b);
      count += b;
    }
  }
  return count + warp_from(base, stride_px, w, h, xs, ys, i, n, s, rx, ry, out, used);
}

IciaSums icia_sums(const float* v, const std::uint8_t* used, const float* t, const float* m,
                   const float* gx, const float* gy, const float* gs, int n, float a, float c,
                   bool full, bool with_h) noexcept {
  IciaSums acc;
  const __m128 va = _mm_set1_ps(a);
  const __m128 vc = _mm_set1_ps(c);
  const __m128 sign = _mm_set1_ps(-0.0f);
  int i = 0;
  while (i + 4 <= n) {
    const int end = (n - i < kBlock ? n - i : kBlock) / 4 * 4 + i;
    __m128 sa = _mm_setzero_ps();
    __m128 s0 = sa, s1 = sa, s2 = sa;
    __m128 q0 = sa, q1 = sa, q2 = sa, q3 = sa, q4 = sa, q5 = sa;
    for (; i < end; i += 4) {
      const __m128 u = used_mask(used + i);
      // Unused lanes: e = 0 and m = 0, so they add exact zeros.
      const __m128 e =
          _mm_and_ps(_mm_sub_ps(_mm_add_ps(_mm_mul_ps(va, _mm_loadu_ps(v + i)), vc),
                                _mm_loadu_ps(t + i)),
                     u);
      sa = _mm_add_ps(sa, _mm_andnot_ps(sign, e));
      const __m128 mm = _mm_and_ps(_mm_loadu_ps(m + i), u);
      const __m128 me = _mm_mul_ps(mm, e);
      const __m128 x = _mm_loadu_ps(gx + i);
      const __m128 y = _mm_loadu_ps(gy + i);
      s1 = _mm_add_ps(s1, _mm_mul_ps(me, x));
      s2 = _mm_add_ps(s2, _mm_mul_ps(me, y));
      if (with_h) {
        const __m128 mx = _mm_mul_ps(mm, x);
        q3 = _mm_add_ps(q3, _mm_mul_ps(mx, x));
        q4 = _mm_add_ps(q4, _mm_mul_ps(mx, y));
        q5 = _mm_add_ps(q5, _mm_mul_ps(_mm_mul_ps(mm, y), y));
      }
      if (full) {
        const __m128 g = _mm_loadu_ps(gs + i);
        s0 = _mm_add_ps(s0, _mm_mul_ps(me, g));
        if (with_h) {
          const __m128 mg = _mm_mul_ps(mm, g);
          q0 = _mm_add_ps(q0, _mm_mul_ps(mg, g));
          q1 = _mm_add_ps(q1, _mm_mul_ps(mg, x));
          q2 = _mm_add_ps(q2, _mm_mul_ps(mg, y));
        }
      }
    }
    acc.abs_sum += hsum(sa);
    acc.r[0] += hsum(s0);
    acc.r[1] += hsum(s1);
    acc.r[2] += hsum(s2);
    acc.h[0] += hsum(q0);
    acc.h[1] += hsum(q1);
    acc.h[2] += hsum(q2);
    acc.h[3] += hsum(q3);
    acc.h[4] += hsum(q4);
    acc.h[5] += hsum(q5);
  }
  sums_from(v, used, t, m, gx, gy, gs, i, n, a, c, full, with_h, &acc);
  return acc;
}

PhotometricSums photometric_sums(const float* v, const std::uint8_t* used, const float* t,
                                 const float* m, int n) noexcept {
  // Four pixels per step, each half in double lanes; an unused pixel's weight
  // is masked to 0, so its terms are exact zeros.
  __m128d sw = _mm_setzero_pd();
  __m128d st = sw, si = sw, sii = sw, sti = sw;
  const auto add = [&](__m128d mm, __m128d tt, __m128d vv) noexcept {
    const __m128d mt = _mm_mul_pd(mm, tt);
    const __m128d mv = _mm_mul_pd(mm, vv);
    sw = _mm_add_pd(sw, mm);
    st = _mm_add_pd(st, mt);
    si = _mm_add_pd(si, mv);
    sii = _mm_add_pd(sii, _mm_mul_pd(mv, vv));
    sti = _mm_add_pd(sti, _mm_mul_pd(mt, vv));
  };
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m128 m4 = _mm_and_ps(_mm_loadu_ps(m + i), used_mask(used + i));
    const __m128 t4 = _mm_loadu_ps(t + i);
    const __m128 v4 = _mm_loadu_ps(v + i);
    add(_mm_cvtps_pd(m4), _mm_cvtps_pd(t4), _mm_cvtps_pd(v4));
    add(_mm_cvtps_pd(_mm_movehl_ps(m4, m4)), _mm_cvtps_pd(_mm_movehl_ps(t4, t4)),
        _mm_cvtps_pd(_mm_movehl_ps(v4, v4)));
  }
  const auto h = [](__m128d x) noexcept {
    return _mm_cvtsd_f64(_mm_add_sd(x, _mm_unpackhi_pd(x, x)));
  };
  PhotometricSums acc;
  acc.sw = h(sw);
  acc.st = h(st);
  acc.si = h(si);
  acc.sii = h(sii);
  acc.sti = h(sti);
  photometric_from(v, used, t, m, i, n, &acc);
  return acc;
}

#elif defined(AARVIS_KERNELS_NEON)
namespace {
inline double hsum(float32x4_t x) noexcept {  // the four lanes, added in double
  return vaddvq_f64(vaddq_f64(vcvt_f64_f32(vget_low_f32(x)), vcvt_high_f64_f32(x)));
}
inline uint32x4_t used_mask(const std::uint8_t* u) noexcept {  // all ones if u[k] != 0
  std::uint32_t bits = 0;
  std::memcpy(&bits, u, sizeof bits);
  const uint8x8_t b = vreinterpret_u8_u32(vdup_n_u32(bits));
  return vtstq_u32(vmovl_u16(vget_low_u16(vmovl_u8(b))), vdupq_n_u32(0xFFU));
}
inline float32x4_t and_mask(float32x4_t x, uint32x4_t mask) noexcept {
  return vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(x), mask));
}
}  // namespace

int warp_bilinear(const float* base, std::ptrdiff_t stride_px, int w, int h, const float* xs,
                  const float* ys, int n, float s, float rx, float ry, float* out,
                  std::uint8_t* used) noexcept {
  const float32x4_t vs = vdupq_n_f32(s);
  const float32x4_t vrx = vdupq_n_f32(rx);
  const float32x4_t vry = vdupq_n_f32(ry);
  const float32x4_t wmax = vdupq_n_f32(static_cast<float>(w - 1));
  const float32x4_t hmax = vdupq_n_f32(static_cast<float>(h - 1));
  const int32x4_t w2 = vdupq_n_s32(w - 2);
  const int32x4_t h2 = vdupq_n_s32(h - 2);
  const float32x4_t zero = vdupq_n_f32(0.0f);
  int count = 0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    float32x4_t x = vaddq_f32(vmulq_f32(vs, vld1q_f32(xs + i)), vrx);
    float32x4_t y = vaddq_f32(vmulq_f32(vs, vld1q_f32(ys + i)), vry);
    // Ordered compares: NaN is outside. Outside lanes sample (0, 0) and are
    // then zeroed, so every gather stays inside the image.
    const uint32x4_t in = vandq_u32(vandq_u32(vcgeq_f32(x, zero), vcgeq_f32(y, zero)),
                                    vandq_u32(vcleq_f32(x, wmax), vcleq_f32(y, hmax)));
    x = and_mask(x, in);
    y = and_mask(y, in);
    const int32x4_t xi = vminq_s32(vcvtq_s32_f32(x), w2);
    const int32x4_t yi = vminq_s32(vcvtq_s32_f32(y), h2);
    const float32x4_t ax = vsubq_f32(x, vcvtq_f32_s32(xi));
    const float32x4_t ay = vsubq_f32(y, vcvtq_f32_s32(yi));
    std::int32_t ix[4];
    std::int32_t iy[4];
    vst1q_s32(ix, xi);
    vst1q_s32(iy, yi);
    // Each lane's two horizontal neighbours as one 64-bit load per row, then
    // de-interleaved: (p00, p01) of lanes 0..3 -> p00 x 4 and p01 x 4.
    const float* r[4];
    for (int k = 0; k < 4; ++k) r[k] = base + static_cast<std::ptrdiff_t>(iy[k]) * stride_px + ix[k];
    const float32x4_t t01 = vcombine_f32(vld1_f32(r[0]), vld1_f32(r[1]));
    const float32x4_t t23 = vcombine_f32(vld1_f32(r[2]), vld1_f32(r[3]));
    const float32x4_t u01 = vcombine_f32(vld1_f32(r[0] + stride_px), vld1_f32(r[1] + stride_px));
    const float32x4_t u23 = vcombine_f32(vld1_f32(r[2] + stride_px), vld1_f32(r[3] + stride_px));
    const float32x4_t a0 = vuzp1q_f32(t01, t23);
    const float32x4_t b0 = vuzp2q_f32(t01, t23);
    const float32x4_t a1 = vuzp1q_f32(u01, u23);
    const float32x4_t b1 = vuzp2q_f32(u01, u23);
    const float32x4_t top = vaddq_f32(a0, vmulq_f32(ax, vsubq_f32(b0, a0)));
    const float32x4_t bot = vaddq_f32(a1, vmulq_f32(ax, vsubq_f32(b1, a1)));
    const float32x4_t v = vaddq_f32(top, vmulq_f32(ay, vsubq_f32(bot, top)));
    vst1q_f32(out + i, and_mask(v, in));
    std::uint32_t bits[4];
    vst1q_u32(bits, vshrq_n_u32(in, 31));
    for (int k = 0; k < 4; ++k) {
      used[i + k] = static_cast<std::uint8_t>(bits[k]);
      count += static_cast<int>(bits[k]);
    }
  }
  return count + warp_from(base, stride_px, w, h, xs, ys, i, n, s, rx, ry, out, used);
}

IciaSums icia_sums(const float* v, const std::uint8_t* used, const float* t, const float* m,
                   const float* gx, const float* gy, const float* gs, int n, float a, float c,
                   bool full, bool with_h) noexcept {
  IciaSums acc;
  const float32x4_t va = vdupq_n_f32(a);
  const float32x4_t vc = vdupq_n_f32(c);
  int i = 0;
  while (i + 4 <= n) {
    const int end = (n - i < kBlock ? n - i : kBlock) / 4 * 4 + i;
    float32x4_t sa = vdupq_n_f32(0.0f);
    float32x4_t s0 = sa, s1 = sa, s2 = sa;
    float32x4_t q0 = sa, q1 = sa, q2 = sa, q3 = sa, q4 = sa, q5 = sa;
    for (; i < end; i += 4) {
      const uint32x4_t u = used_mask(used + i);
      // Unused lanes: e = 0 and m = 0, so they add exact zeros.
      const float32x4_t e = and_mask(
          vsubq_f32(vaddq_f32(vmulq_f32(va, vld1q_f32(v + i)), vc), vld1q_f32(t + i)), u);
      sa = vaddq_f32(sa, vabsq_f32(e));
      const float32x4_t mm = and_mask(vld1q_f32(m + i), u);
      const float32x4_t me = vmulq_f32(mm, e);
      const float32x4_t x = vld1q_f32(gx + i);
      const float32x4_t y = vld1q_f32(gy + i);
      s1 = vaddq_f32(s1, vmulq_f32(me, x));
      s2 = vaddq_f32(s2, vmulq_f32(me, y));
      if (with_h) {
        const float32x4_t mx = vmulq_f32(mm, x);
        q3 = vaddq_f32(q3, vmulq_f32(mx, x));
        q4 = vaddq_f32(q4, vmulq_f32(mx, y));
        q5 = vaddq_f32(q5, vmulq_f32(vmulq_f32(mm, y), y));
      }
      if (full) {
        const float32x4_t g = vld1q_f32(gs + i);
        s0 = vaddq_f32(s0, vmulq_f32(me, g));
        if (with_h) {
          const float32x4_t mg = vmulq_f32(mm, g);
          q0 = vaddq_f32(q0, vmulq_f32(mg, g));
          q1 = vaddq_f32(q1, vmulq_f32(mg, x));
          q2 = vaddq_f32(q2, vmulq_f32(mg, y));
        }
      }
    }
    acc.abs_sum += hsum(sa);
    acc.r[0] += hsum(s0);
    acc.r[1] += hsum(s1);
    acc.r[2] += hsum(s2);
    acc.h[0] += hsum(q0);
    acc.h[1] += hsum(q1);
    acc.h[2] += hsum(q2);
    acc.h[3] += hsum(q3);
    acc.h[4] += hsum(q4);
    acc.h[5] += hsum(q5);
  }
  sums_from(v, used, t, m, gx, gy, gs, i, n, a, c, full, with_h, &acc);
  return acc;
}

PhotometricSums photometric_sums(const float* v, const std::uint8_t* used, const float* t,
                                 const float* m, int n) noexcept {
  // Four pixels per step, each half in double lanes; an unused pixel's weight
  // is masked to 0, so its terms are exact zeros.
  float64x2_t sw = vdupq_n_f64(0.0);
  float64x2_t st = sw, si = sw, sii = sw, sti = sw;
  const auto add = [&](float64x2_t mm, float64x2_t tt, float64x2_t vv) noexcept {
    const float64x2_t mt = vmulq_f64(mm, tt);
    const float64x2_t mv = vmulq_f64(mm, vv);
    sw = vaddq_f64(sw, mm);
    st = vaddq_f64(st, mt);
    si = vaddq_f64(si, mv);
    sii = vaddq_f64(sii, vmulq_f64(mv, vv));
    sti = vaddq_f64(sti, vmulq_f64(mt, vv));
  };
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    const float32x4_t m4 = and_mask(vld1q_f32(m + i), used_mask(used + i));
    const float32x4_t t4 = vld1q_f32(t + i);
    const float32x4_t v4 = vld1q_f32(v + i);
    add(vcvt_f64_f32(vget_low_f32(m4)), vcvt_f64_f32(vget_low_f32(t4)),
        vcvt_f64_f32(vget_low_f32(v4)));
    add(vcvt_high_f64_f32(m4), vcvt_high_f64_f32(t4), vcvt_high_f64_f32(v4));
  }
  PhotometricSums acc;
  acc.sw = vaddvq_f64(sw);
  acc.st = vaddvq_f64(st);
  acc.si = vaddvq_f64(si);
  acc.sii = vaddvq_f64(sii);
  acc.sti = vaddvq_f64(sti);
  photometric_from(v, used, t, m, i, n, &acc);
  return acc;
}

#else
int warp_bilinear(const float* base, std::ptrdiff_t stride_px, int w, int h, const float* xs,
                  const float* ys, int n, float s, float rx, float ry, float* out,
                  std::uint8_t* used) noexcept {
  return scalar::warp_bilinear(base, stride_px, w, h, xs, ys, n, s, rx, ry, out, used);
}
IciaSums icia_sums(const float* v, const std::uint8_t* used, const float* t, const float* m,
                   const float* gx, const float* gy, const float* gs, int n, float a, float c,
                   bool full, bool with_h) noexcept {
  return scalar::icia_sums(v, used, t, m, gx, gy, gs, n, a, c, full, with_h);
}
PhotometricSums photometric_sums(const float* v, const std::uint8_t* used, const float* t,
                                 const float* m, int n) noexcept {
  return scalar::photometric_sums(v, used, t, m, n);
}
#endif

}  // namespace aarvis::imaging::kernels
