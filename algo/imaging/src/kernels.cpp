#include "aarvis/imaging/kernels.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#define AARVIS_KERNELS_SSE2 1
#elif defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#define AARVIS_KERNELS_NEON 1
#endif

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

void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept {
  // 8 positions at a time, the sums kept in registers over the whole
  // template; two template pixels per pmaddwd (16-bit pairs (e[x+c],
  // e[x+c+1]) times (t[c], t[c+1]), each pair sum <= 130050, added mod 2^32).
  const __m128i zero = _mm_setzero_si128();
  int x = 0;
  for (; x + 8 <= nx; x += 8) {
    __m128i s_lo = zero;
    __m128i s_hi = zero;
    for (int r = 0; r < th; ++r) {
      const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride + x;
      const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
      int c = 0;
      for (; c + 1 < tw; c += 2) {
        const int t0 = tr[c];
        const int t1 = tr[c + 1];
        if ((t0 | t1) == 0) continue;
        const __m128i wt = _mm_set1_epi32(t0 | (t1 << 16));
        const __m128i e0 = load8_u16(er + c);  // reads er[c .. c+7]
        const __m128i e1 = load8_u16(er + c + 1);  // er[c+1 .. c+8], c+8 <= nx-1+tw-1 - x
        s_lo = _mm_add_epi32(s_lo, _mm_madd_epi16(_mm_unpacklo_epi16(e0, e1), wt));
        s_hi = _mm_add_epi32(s_hi, _mm_madd_epi16(_mm_unpackhi_epi16(e0, e1), wt));
      }
      if (c < tw && tr[c] != 0) {  // odd width: the last pixel alone
        const __m128i wt = _mm_set1_epi32(tr[c]);
        const __m128i e0 = load8_u16(er + c);
        s_lo = _mm_add_epi32(s_lo, _mm_madd_epi16(_mm_unpacklo_epi16(e0, zero), wt));
        s_hi = _mm_add_epi32(s_hi, _mm_madd_epi16(_mm_unpackhi_epi16(e0, zero), wt));
      }
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + x), s_lo);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + x + 4), s_hi);
  }
  if (x < nx) scalar::ncc_dot_row(acc + x, e + x, e_stride, t, tw, th, nx - x);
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

void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept {
  // 8 positions at a time, the sums kept in registers over the whole
  // template: u8 x u8 -> u16 products (<= 65025), widened into u32 lanes.
  int x = 0;
  for (; x + 8 <= nx; x += 8) {
    uint32x4_t s_lo = vdupq_n_u32(0);
    uint32x4_t s_hi = vdupq_n_u32(0);
    for (int r = 0; r < th; ++r) {
      const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride + x;
      const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
      for (int c = 0; c < tw; ++c) {
        if (tr[c] == 0) continue;
        const uint16x8_t p = vmull_u8(vld1_u8(er + c), vdup_n_u8(tr[c]));
        s_lo = vaddw_u16(s_lo, vget_low_u16(p));
        s_hi = vaddw_high_u16(s_hi, p);
      }
    }
    vst1q_u32(acc + x, s_lo);
    vst1q_u32(acc + x + 4, s_hi);
  }
  if (x < nx) scalar::ncc_dot_row(acc + x, e + x, e_stride, t, tw, th, nx - x);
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
void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept {
  scalar::ncc_dot_row(acc, e, e_stride, t, tw, th, nx);
}
#endif

}  // namespace aarvis::imaging::kernels
