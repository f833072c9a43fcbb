#include "aarvis/imaging/kernels.hpp"

#include "simd_isa.hpp"

namespace aarvis::imaging::kernels {

const char* path_name(Path p) noexcept {
  switch (p) {
    case Path::kSse2:
      return "sse2";
    case Path::kNeon:
      return "neon";
    case Path::kScalar:
      break;
  }
  return "scalar";
}

// ---------------------------------------------------------------- scalar
namespace {
// The two halves of the Sobel reference from column x0 on (the SIMD paths
// finish their rows with them). Vertical: smoothing (1 2 1) and difference
// (-1 0 1) of the three rows into smooth/diff[x + 1], then one replicated
// column on each side.
void sobel_vertical(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c, int x0,
                    int w, std::int16_t* smooth, std::int16_t* diff) noexcept {
  for (int x = x0; x < w; ++x) {
    smooth[x + 1] = static_cast<std::int16_t>(a[x] + 2 * b[x] + c[x]);
    diff[x + 1] = static_cast<std::int16_t>(c[x] - a[x]);
  }
  smooth[0] = smooth[1];
  diff[0] = diff[1];
  smooth[w + 1] = smooth[w];
  diff[w + 1] = diff[w];
}
// Horizontal: difference of the smoothed columns and smoothing of the
// differences, L1 magnitude / 4 rounded, saturated.
void sobel_horizontal(const std::int16_t* smooth, const std::int16_t* diff, int x0, int w,
                      std::uint8_t* out) noexcept {
  for (int x = x0; x < w; ++x) {
    int gx = smooth[x + 2] - smooth[x];
    int gy = diff[x] + 2 * diff[x + 1] + diff[x + 2];
    gx = gx < 0 ? -gx : gx;
    gy = gy < 0 ? -gy : gy;
    const int m = (gx + gy + 2) >> 2;
    out[x] = static_cast<std::uint8_t>(m > 255 ? 255 : m);
  }
}
}  // namespace

namespace scalar {

void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept {
  sobel_vertical(a, b, c, 0, w, smooth, diff);
  sobel_horizontal(smooth, diff, 0, w, out);
}

void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept {
  for (int x = 0; x < dw; ++x, a += 2, b += 2) {
    const int s = a[0] + a[1] + b[0] + b[1];
    d[x] = static_cast<std::uint8_t>((s + 2) >> 2);
  }
}

void block_mean_row_u8(const std::uint8_t* src, std::ptrdiff_t stride, int log2_factor, float* d,
                       int dw) noexcept {
  const int f = 1 << log2_factor;
  const float inv = 1.0f / static_cast<float>(f * f);
  for (int x = 0; x < dw; ++x) {
    const std::uint8_t* b = src + static_cast<std::ptrdiff_t>(x) * f;
    int sum = 0;  // <= 128 x 128 x 255 < 2^24: exact in float too
    for (int r = 0; r < f; ++r, b += stride)
      for (int k = 0; k < f; ++k) sum += b[k];
    d[x] = static_cast<float>(sum) * inv;
  }
}

void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept {
  // One long loop over the positions per template pixel (zero pixels skipped:
  // edge templates are sparse). Unsigned arithmetic: wraps, never UB.
  for (int x = 0; x < nx; ++x) acc[x] = 0;
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    for (int c = 0; c < tw; ++c) {
      const std::uint32_t tv = tr[c];
      if (tv == 0) continue;
      const std::uint8_t* ec = er + c;
      for (int x = 0; x < nx; ++x) acc[x] += tv * ec[x];
    }
  }
}

}  // namespace scalar

// ---------------------------------------------------------------- SSE2
#if defined(AARVIS_KERNELS_SSE2)
const Path kPath = Path::kSse2;

namespace {
inline __m128i load8_u16(const std::uint8_t* p) noexcept {  // 8 pixels widened to 16 bits
  return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)),
                           _mm_setzero_si128());
}
inline __m128i abs16(__m128i v) noexcept {
  return _mm_max_epi16(v, _mm_sub_epi16(_mm_setzero_si128(), v));
}
}  // namespace

void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept {
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    const __m128i va = load8_u16(a + x);
    const __m128i vb = load8_u16(b + x);
    const __m128i vc = load8_u16(c + x);
    const __m128i s = _mm_add_epi16(_mm_add_epi16(va, vc), _mm_add_epi16(vb, vb));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(smooth + x + 1), s);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(diff + x + 1), _mm_sub_epi16(vc, va));
  }
  sobel_vertical(a, b, c, x, w, smooth, diff);
  const __m128i two = _mm_set1_epi16(2);
  for (x = 0; x + 8 <= w; x += 8) {
    const auto ld = [](const std::int16_t* p) noexcept {
      return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    };
    const __m128i gx = abs16(_mm_sub_epi16(ld(smooth + x + 2), ld(smooth + x)));
    const __m128i d1 = ld(diff + x + 1);
    const __m128i gy =
        abs16(_mm_add_epi16(_mm_add_epi16(ld(diff + x), ld(diff + x + 2)), _mm_add_epi16(d1, d1)));
    // <= (1020 + 1020 + 2) >> 2 = 510; packus saturates to 255 as min() does.
    const __m128i m = _mm_srai_epi16(_mm_add_epi16(_mm_add_epi16(gx, gy), two), 2);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + x), _mm_packus_epi16(m, m));
  }
  sobel_horizontal(smooth, diff, x, w, out);
}

void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept {
  const __m128i lo = _mm_set1_epi16(0x00FF);
  const __m128i two = _mm_set1_epi16(2);
  int x = 0;
  for (; x + 8 <= dw; x += 8, a += 16, b += 16) {
    const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a));
    const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b));
    // Even and odd pixels as 16-bit lanes; sum <= 1022.
    const __m128i sa = _mm_add_epi16(_mm_and_si128(va, lo), _mm_srli_epi16(va, 8));
    const __m128i sb = _mm_add_epi16(_mm_and_si128(vb, lo), _mm_srli_epi16(vb, 8));
    const __m128i m = _mm_srli_epi16(_mm_add_epi16(_mm_add_epi16(sa, sb), two), 2);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(d + x), _mm_packus_epi16(m, m));
  }
  scalar::downsample2_row_u8(a, b, d + x, dw - x);  // a, b advanced with x
}

void block_mean_row_u8(const std::uint8_t* src, std::ptrdiff_t stride, int log2_factor, float* d,
                       int dw) noexcept {
  const __m128i z = _mm_setzero_si128();
  int x = 0;
  if (log2_factor == 0) {
    for (; x + 8 <= dw; x += 8) {
      const __m128i p = load8_u16(src + x);
      _mm_storeu_ps(d + x, _mm_cvtepi32_ps(_mm_unpacklo_epi16(p, z)));
      _mm_storeu_ps(d + x + 4, _mm_cvtepi32_ps(_mm_unpackhi_epi16(p, z)));
    }
  } else if (log2_factor == 1) {
    const __m128i lo = _mm_set1_epi16(0x00FF);
    const __m128 q = _mm_set1_ps(0.25f);
    const std::uint8_t* a = src;
    const std::uint8_t* b = src + stride;
    for (; x + 8 <= dw; x += 8, a += 16, b += 16) {
      const __m128i va = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a));
      const __m128i vb = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b));
      const __m128i sum = _mm_add_epi16(_mm_add_epi16(_mm_and_si128(va, lo), _mm_srli_epi16(va, 8)),
                                        _mm_add_epi16(_mm_and_si128(vb, lo), _mm_srli_epi16(vb, 8)));
      _mm_storeu_ps(d + x, _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpacklo_epi16(sum, z)), q));
      _mm_storeu_ps(d + x + 4, _mm_mul_ps(_mm_cvtepi32_ps(_mm_unpackhi_epi16(sum, z)), q));
    }
  }
  if (x < dw) {
    scalar::block_mean_row_u8(src + (static_cast<std::ptrdiff_t>(x) << log2_factor), stride,
                              log2_factor, d + x, dw - x);
  }
}

namespace {
// NCC dot products of N = 8 or 16 positions from x (e already at x), the sums
// in registers over the whole template. Two template pixels per pmaddwd:
// 16-bit pairs (e[x+c], e[x+c+1]) times (t[c], t[c+1]); a pair sum is
// <= 130050, added mod 2^32. Reads e[r stride + c + i], i < N + 1, c + 1 < tw
// (the odd last pixel alone: i < N).
template <int N>
void ncc_block(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
               const std::uint8_t* t, int tw, int th) noexcept {
  const __m128i zero = _mm_setzero_si128();
  __m128i s0 = zero;  // positions 0-3, 4-7, 8-11, 12-15
  __m128i s1 = zero;
  __m128i s2 = zero;
  __m128i s3 = zero;
  // Pairs (u[i], v[i]) times (w0, w1) into the sums, for 8 or 16 pixels.
  const auto madd = [&](const std::uint8_t* pu, const std::uint8_t* pv, __m128i wt) noexcept {
    if constexpr (N == 16) {
      const __m128i bu = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pu));
      const __m128i bv = pv != nullptr ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(pv))
                                       : zero;
      const __m128i u0 = _mm_unpacklo_epi8(bu, zero);
      const __m128i u1 = _mm_unpackhi_epi8(bu, zero);
      const __m128i v0 = _mm_unpacklo_epi8(bv, zero);
      const __m128i v1 = _mm_unpackhi_epi8(bv, zero);
      s0 = _mm_add_epi32(s0, _mm_madd_epi16(_mm_unpacklo_epi16(u0, v0), wt));
      s1 = _mm_add_epi32(s1, _mm_madd_epi16(_mm_unpackhi_epi16(u0, v0), wt));
      s2 = _mm_add_epi32(s2, _mm_madd_epi16(_mm_unpacklo_epi16(u1, v1), wt));
      s3 = _mm_add_epi32(s3, _mm_madd_epi16(_mm_unpackhi_epi16(u1, v1), wt));
    } else {
      const __m128i u0 = load8_u16(pu);
      const __m128i v0 = pv != nullptr ? load8_u16(pv) : zero;
      s0 = _mm_add_epi32(s0, _mm_madd_epi16(_mm_unpacklo_epi16(u0, v0), wt));
      s1 = _mm_add_epi32(s1, _mm_madd_epi16(_mm_unpackhi_epi16(u0, v0), wt));
    }
  };
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    int c = 0;
    for (; c + 1 < tw; c += 2) {
      const int t0 = tr[c];
      const int t1 = tr[c + 1];
      if ((t0 | t1) == 0) continue;
      madd(er + c, er + c + 1, _mm_set1_epi32(t0 | (t1 << 16)));
    }
    if (c < tw && tr[c] != 0) madd(er + c, nullptr, _mm_set1_epi32(tr[c]));  // odd width: alone
  }
  _mm_storeu_si128(reinterpret_cast<__m128i*>(acc), s0);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 4), s1);
  if constexpr (N == 16) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 8), s2);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 12), s3);
  }
}
}  // namespace

void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept {
  if (nx < 8) {
    scalar::ncc_dot_row(acc, e, e_stride, t, tw, th, nx);
    return;
  }
  int x = 0;
  for (; x + 16 <= nx; x += 16) ncc_block<16>(acc + x, e + x, e_stride, t, tw, th);
  for (; x + 8 <= nx; x += 8) ncc_block<8>(acc + x, e + x, e_stride, t, tw, th);
  // The last < 8 positions: one more block ending at nx; the positions it
  // repeats get the same values again.
  if (x < nx) ncc_block<8>(acc + nx - 8, e + nx - 8, e_stride, t, tw, th);
}

// ---------------------------------------------------------------- NEON
#elif defined(AARVIS_KERNELS_NEON)
const Path kPath = Path::kNeon;

void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept {
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    const uint8x8_t va = vld1_u8(a + x);
    const uint8x8_t vb = vld1_u8(b + x);
    const uint8x8_t vc = vld1_u8(c + x);
    const uint16x8_t s = vaddq_u16(vaddl_u8(va, vc), vshll_n_u8(vb, 1));
    vst1q_s16(smooth + x + 1, vreinterpretq_s16_u16(s));
    vst1q_s16(diff + x + 1, vreinterpretq_s16_u16(vsubl_u8(vc, va)));  // wraps to c - a
  }
  sobel_vertical(a, b, c, x, w, smooth, diff);
  for (x = 0; x + 8 <= w; x += 8) {
    const int16x8_t gx = vabsq_s16(vsubq_s16(vld1q_s16(smooth + x + 2), vld1q_s16(smooth + x)));
    const int16x8_t d1 = vld1q_s16(diff + x + 1);
    const int16x8_t gy = vabsq_s16(
        vaddq_s16(vaddq_s16(vld1q_s16(diff + x), vld1q_s16(diff + x + 2)), vaddq_s16(d1, d1)));
    // vrshr: (v + 2) >> 2; vqmovun saturates to 255 as min() does.
    vst1_u8(out + x, vqmovun_s16(vrshrq_n_s16(vaddq_s16(gx, gy), 2)));
  }
  sobel_horizontal(smooth, diff, x, w, out);
}

void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept {
  int x = 0;
  for (; x + 8 <= dw; x += 8, a += 16, b += 16) {
    const uint16x8_t s = vpadalq_u8(vpaddlq_u8(vld1q_u8(a)), vld1q_u8(b));
    vst1_u8(d + x, vrshrn_n_u16(s, 2));  // (s + 2) >> 2, s <= 1020
  }
  scalar::downsample2_row_u8(a, b, d + x, dw - x);  // a, b advanced with x
}

void block_mean_row_u8(const std::uint8_t* src, std::ptrdiff_t stride, int log2_factor, float* d,
                       int dw) noexcept {
  int x = 0;
  if (log2_factor == 0) {
    for (; x + 8 <= dw; x += 8) {
      const uint16x8_t p = vmovl_u8(vld1_u8(src + x));
      vst1q_f32(d + x, vcvtq_f32_u32(vmovl_u16(vget_low_u16(p))));
      vst1q_f32(d + x + 4, vcvtq_f32_u32(vmovl_high_u16(p)));
    }
  } else if (log2_factor == 1) {
    const std::uint8_t* a = src;
    const std::uint8_t* b = src + stride;
    for (; x + 8 <= dw; x += 8, a += 16, b += 16) {
      const uint16x8_t sum = vpadalq_u8(vpaddlq_u8(vld1q_u8(a)), vld1q_u8(b));
      vst1q_f32(d + x, vmulq_n_f32(vcvtq_f32_u32(vmovl_u16(vget_low_u16(sum))), 0.25f));
      vst1q_f32(d + x + 4, vmulq_n_f32(vcvtq_f32_u32(vmovl_high_u16(sum)), 0.25f));
    }
  }
  if (x < dw) {
    scalar::block_mean_row_u8(src + (static_cast<std::ptrdiff_t>(x) << log2_factor), stride,
                              log2_factor, d + x, dw - x);
  }
}

namespace {
// NCC dot products of N = 8 or 16 positions from x (e already at x), the sums
// in registers over the whole template: u8 x u8 -> u16 products (<= 65025),
// widened into u32 lanes. Reads e[r stride + c + i], i < N, c < tw.
template <int N>
void ncc_block(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
               const std::uint8_t* t, int tw, int th) noexcept {
  uint32x4_t s0 = vdupq_n_u32(0);
  uint32x4_t s1 = vdupq_n_u32(0);
  uint32x4_t s2 = vdupq_n_u32(0);
  uint32x4_t s3 = vdupq_n_u32(0);
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    for (int c = 0; c < tw; ++c) {
      if (tr[c] == 0) continue;
      if constexpr (N == 16) {
        const uint8x16_t ev = vld1q_u8(er + c);
        const uint16x8_t p0 = vmull_u8(vget_low_u8(ev), vdup_n_u8(tr[c]));
        const uint16x8_t p1 = vmull_high_u8(ev, vdupq_n_u8(tr[c]));
        s0 = vaddw_u16(s0, vget_low_u16(p0));
        s1 = vaddw_high_u16(s1, p0);
        s2 = vaddw_u16(s2, vget_low_u16(p1));
        s3 = vaddw_high_u16(s3, p1);
      } else {
        const uint16x8_t p0 = vmull_u8(vld1_u8(er + c), vdup_n_u8(tr[c]));
        s0 = vaddw_u16(s0, vget_low_u16(p0));
        s1 = vaddw_high_u16(s1, p0);
      }
    }
  }
  vst1q_u32(acc, s0);
  vst1q_u32(acc + 4, s1);
  if constexpr (N == 16) {
    vst1q_u32(acc + 8, s2);
    vst1q_u32(acc + 12, s3);
  }
}
}  // namespace

void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept {
  if (nx < 8) {
    scalar::ncc_dot_row(acc, e, e_stride, t, tw, th, nx);
    return;
  }
  int x = 0;
  for (; x + 16 <= nx; x += 16) ncc_block<16>(acc + x, e + x, e_stride, t, tw, th);
  for (; x + 8 <= nx; x += 8) ncc_block<8>(acc + x, e + x, e_stride, t, tw, th);
  // The last < 8 positions: one more block ending at nx; the positions it
  // repeats get the same values again.
  if (x < nx) ncc_block<8>(acc + nx - 8, e + nx - 8, e_stride, t, tw, th);
}

// ---------------------------------------------------------------- other
#else
const Path kPath = Path::kScalar;

void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept {
  scalar::sobel_row(a, b, c, out, w, smooth, diff);
}
void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept {
  scalar::downsample2_row_u8(a, b, d, dw);
}
void block_mean_row_u8(const std::uint8_t* src, std::ptrdiff_t stride, int log2_factor, float* d,
                       int dw) noexcept {
  scalar::block_mean_row_u8(src, stride, log2_factor, d, dw);
}
void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept {
  scalar::ncc_dot_row(acc, e, e_stride, t, tw, th, nx);
}
#endif

}  // namespace aarvis::imaging::kernels
