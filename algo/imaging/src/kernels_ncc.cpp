// The detector's NCC kernels of kernels.hpp: the coarse search's dot products
// on a pair image (SSE2, AVX2 where the CPU has it, NEON), the row of pairs,
// the refinement's window (dot product and window sums in one pass), the
// box sums of a row of positions and the scores of a row. The integer
// kernels are exact mod 2^32; the scores are the same double operations in
// the same order as the reference (exact integers, then one product, root,
// division and rounding to float, each correctly rounded): bit-exact.
#include "aarvis/imaging/kernels.hpp"
#include "simd_isa.hpp"

#include <cmath>
#include <cstddef>

#if defined(AARVIS_KERNELS_SSE2)
#include <immintrin.h>
#endif

namespace aarvis::imaging::kernels {

// ---------------------------------------------------------------- scalar
namespace scalar {

void ncc_dot_row_pairs(std::uint32_t* acc, const std::uint32_t* p, std::ptrdiff_t p_stride,
                       const std::uint8_t* t, int tw, int th, int nx) noexcept {
  // The lower half of p[x] is the pixel e[x]: ncc_dot_row's loops on it.
  for (int x = 0; x < nx; ++x) acc[x] = 0;
  for (int r = 0; r < th; ++r) {
    const std::uint32_t* pr = p + static_cast<std::ptrdiff_t>(r) * p_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    for (int c = 0; c < tw; ++c) {
      const std::uint32_t tv = tr[c];
      if (tv == 0) continue;
      for (int x = 0; x < nx; ++x) acc[x] += tv * (pr[x + c] & 0xFFFFU);
    }
  }
}

void pair_row_u8(const std::uint8_t* e, std::uint32_t* p, int w) noexcept {
  for (int x = 0; x + 1 < w; ++x) p[x] = e[x] | (static_cast<std::uint32_t>(e[x + 1]) << 16);
  p[w - 1] = e[w - 1];
}

NccWindow ncc_dot_sums(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t,
                       int tw, int th) noexcept {
  NccWindow r{};  // unsigned: wraps, never UB
  for (int y = 0; y < th; ++y) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(y) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(y) * tw;
    for (int c = 0; c < tw; ++c) {
      const std::uint32_t v = er[c];
      r.dot += static_cast<std::uint32_t>(tr[c]) * v;
      r.sum += v;
      r.sum_sq += v * v;
    }
  }
  return r;
}

void box_row_u32(const std::uint32_t* top, const std::uint32_t* bot, int w, std::uint32_t* out,
                 int nx) noexcept {
  for (int x = 0; x < nx; ++x) out[x] = bot[x + w] - bot[x] - top[x + w] + top[x];
}

void ncc_score_row(const std::uint32_t* acc, const std::uint32_t* s1, const std::uint32_t* s2,
                   const NccScore& k, float* out, int nx) noexcept {
  for (int x = 0; x < nx; ++x) {
    const std::int64_t a = s1[x];
    const double var_i = static_cast<double>(k.n * static_cast<std::int64_t>(s2[x]) - a * a);
    float s = 0.0F;
    if (var_i >= k.min_var && k.var_t >= k.min_var) {
      const double num = static_cast<double>(k.n * static_cast<std::int64_t>(acc[x]) - k.sum_t * a);
      double v = num / std::sqrt(var_i * k.var_t);
      v = v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v);
      s = static_cast<float>(v);
    }
    out[x] = s;
  }
}

}  // namespace scalar

#if defined(AARVIS_KERNELS_SSE2) || defined(AARVIS_KERNELS_NEON)
namespace {
// The template's non-zero pixel pairs as taps: offset r p_stride + c into
// the pair image and the weight t[c] | t[c + 1] << 16 (0 past tw), for the
// template rows [r0, r1), at most kMaxTaps (one row has at most 128 pairs).
// The blocks then run without a data-dependent branch (edge templates are
// sparse, and skipping their zero pairs in the block loop mispredicted).
constexpr int kMaxTaps = 256;
struct Taps {  // NOLINT(cppcoreguidelines-pro-type-member-init): read below n only
  std::ptrdiff_t off[kMaxTaps];
  std::uint32_t w[kMaxTaps];
  int n = 0;
};
// Fills taps from row r0 on; returns the row after the last one taken.
inline int make_taps(const std::uint8_t* t, int tw, int th, int r0, std::ptrdiff_t stride,
                     Taps& taps) noexcept {
  taps.n = 0;
  const int per_row = (tw + 1) / 2;
  int r = r0;
  for (; r < th && taps.n + per_row <= kMaxTaps; ++r) {
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    for (int c = 0; c < tw; c += 2) {
      const std::uint32_t wt =
          tr[c] | (c + 1 < tw ? static_cast<std::uint32_t>(tr[c + 1]) << 16 : 0U);
      taps.off[taps.n] = static_cast<std::ptrdiff_t>(r) * stride + c;
      taps.w[taps.n] = wt;
      taps.n += wt != 0 ? 1 : 0;
    }
  }
  return r;
}

}  // namespace
#endif

// ---------------------------------------------------------------- SSE2 / AVX2
#if defined(AARVIS_KERNELS_SSE2)
namespace {
int g_avx2_mode = -1;  // -1: as the CPU, 0: off (tests)

bool cpu_has_avx2() noexcept {
  static const bool has = [] {
    __builtin_cpu_init();
    // int in GCC, bool in clang: explicit either way.
    return static_cast<bool>(__builtin_cpu_supports("avx2"));
  }();
  return has;
}

inline __m128i ld128(const void* p) noexcept {
  return _mm_loadu_si128(static_cast<const __m128i*>(p));
}

// N positions (a multiple of 4) from p (already at the first position):
// pmaddwd of the pair lanes (both halves <= 255, so the signed product is the
// unsigned one) with the tap's weight pair, summed mod 2^32 in registers and
// added to acc (add) or stored.
template <std::size_t N>
void taps_block_sse2(std::uint32_t* acc, const std::uint32_t* p, const Taps& taps,
                     bool add) noexcept {
  __m128i s[N / 4];
  for (std::size_t j = 0; j < N / 4; ++j) s[j] = add ? ld128(acc + 4 * j) : _mm_setzero_si128();
  for (int i = 0; i < taps.n; ++i) {
    const std::uint32_t* q = p + taps.off[i];
    const __m128i wv = _mm_set1_epi32(static_cast<int>(taps.w[i]));
    for (std::size_t j = 0; j < N / 4; ++j)
      s[j] = _mm_add_epi32(s[j], _mm_madd_epi16(ld128(q + 4 * j), wv));
  }
  for (std::size_t j = 0; j < N / 4; ++j)
    _mm_storeu_si128(reinterpret_cast<__m128i*>(acc + 4 * j), s[j]);
}

template <std::size_t N>
__attribute__((target("avx2"))) void taps_block_avx2(std::uint32_t* acc, const std::uint32_t* p,
                                                     const Taps& taps, bool add) noexcept {
  __m256i s[N / 8];
  for (std::size_t j = 0; j < N / 8; ++j) {
    s[j] = add ? _mm256_loadu_si256(reinterpret_cast<const __m256i*>(acc + 8 * j))
               : _mm256_setzero_si256();
  }
  for (int i = 0; i < taps.n; ++i) {
    const std::uint32_t* q = p + taps.off[i];
    const __m256i wv = _mm256_set1_epi32(static_cast<int>(taps.w[i]));
    for (std::size_t j = 0; j < N / 8; ++j) {
      const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q + 8 * j));
      s[j] = _mm256_add_epi32(s[j], _mm256_madd_epi16(v, wv));
    }
  }
  for (std::size_t j = 0; j < N / 8; ++j)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(acc + 8 * j), s[j]);
}

__attribute__((target("avx2"))) void taps_row_avx2(std::uint32_t* acc, const std::uint32_t* p,
                                                   const Taps& taps, bool add, int nx) noexcept {
  int x = 0;
  for (; x + 32 <= nx; x += 32) taps_block_avx2<32>(acc + x, p + x, taps, add);
  for (; x + 8 <= nx; x += 8) taps_block_avx2<8>(acc + x, p + x, taps, add);
  // The last < 8 positions: one block ending at nx. Storing, it repeats
  // positions with the same values; adding, it must not add twice: the
  // repeated ones are restored after it.
  if (x < nx) {
    std::uint32_t keep[8];
    for (int i = 0; i < 8; ++i) keep[i] = acc[nx - 8 + i];
    taps_block_avx2<8>(acc + nx - 8, p + nx - 8, taps, add);
    for (int i = 0; i < 8 - (nx - x); ++i) acc[nx - 8 + i] = keep[i];
  }
}

void taps_row_sse2(std::uint32_t* acc, const std::uint32_t* p, const Taps& taps, bool add,
                   int nx) noexcept {
  int x = 0;
  for (; x + 16 <= nx; x += 16) taps_block_sse2<16>(acc + x, p + x, taps, add);
  for (; x + 4 <= nx; x += 4) taps_block_sse2<4>(acc + x, p + x, taps, add);
  if (x < nx) {  // as in taps_row_avx2
    std::uint32_t keep[4];
    for (int i = 0; i < 4; ++i) keep[i] = acc[nx - 4 + i];
    taps_block_sse2<4>(acc + nx - 4, p + nx - 4, taps, add);
    for (int i = 0; i < 4 - (nx - x); ++i) acc[nx - 4 + i] = keep[i];
  }
}

__attribute__((target("avx2"))) inline __m256i w16(const std::uint8_t* q) noexcept {
  return _mm256_cvtepu8_epi16(ld128(q));  // 16 pixels as 16-bit lanes
}
__attribute__((target("avx2"))) inline std::uint32_t hsum256(__m256i v) noexcept {
  __m128i h = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  h = _mm_add_epi32(h, _mm_shuffle_epi32(h, _MM_SHUFFLE(1, 0, 3, 2)));
  h = _mm_add_epi32(h, _mm_shuffle_epi32(h, _MM_SHUFFLE(2, 3, 0, 1)));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(h));
}

// ncc_dot_sums for windows of >= 16 columns: 16 pixels per step as 16-bit
// lanes (vpmovzxbw), the last < 16 of a row as the 16 ending at tw with the
// lanes already counted zeroed in both the window and the template.
__attribute__((target("avx2"))) NccWindow ncc_dot_sums_avx2(const std::uint8_t* e,
                                                            std::ptrdiff_t e_stride,
                                                            const std::uint8_t* t, int tw,
                                                            int th) noexcept {
  alignas(32) static constexpr std::uint8_t kTail16[32] = {
      0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,
      0,    0,    0,    0,    0,    0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
      0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  const __m256i one = _mm256_set1_epi16(1);
  __m256i sd = _mm256_setzero_si256();
  __m256i ss = _mm256_setzero_si256();
  __m256i sq = _mm256_setzero_si256();
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    int c = 0;
    for (; c + 16 <= tw; c += 16) {
      const __m256i ev = w16(er + c);
      const __m256i tv = w16(tr + c);
      sd = _mm256_add_epi32(sd, _mm256_madd_epi16(ev, tv));
      ss = _mm256_add_epi32(ss, _mm256_madd_epi16(ev, one));
      sq = _mm256_add_epi32(sq, _mm256_madd_epi16(ev, ev));
    }
    if (c < tw) {
      const __m256i keep = w16(kTail16 + (tw - c));
      const __m256i ev = _mm256_and_si256(w16(er + tw - 16), keep);
      const __m256i tv = _mm256_and_si256(w16(tr + tw - 16), keep);
      sd = _mm256_add_epi32(sd, _mm256_madd_epi16(ev, tv));
      ss = _mm256_add_epi32(ss, _mm256_madd_epi16(ev, one));
      sq = _mm256_add_epi32(sq, _mm256_madd_epi16(ev, ev));
    }
  }
  return NccWindow{hsum256(sd), hsum256(ss), hsum256(sq)};
}

// The pruned score row's bits with AVX2: four positions per step in double.
// The window sums are below 2^31 when n <= 33025 (65025 n < 2^31), so they
// convert as signed 32-bit integers, exactly.
__attribute__((target("avx2"))) std::uint64_t may_bits_avx2(const std::uint32_t* acc,
                                                            const std::uint32_t* s1,
                                                            const std::uint32_t* s2,
                                                            const NccScore& k, int cn) noexcept {
  const __m256d n = _mm256_set1_pd(static_cast<double>(k.n));
  const __m256d st = _mm256_set1_pd(static_cast<double>(k.sum_t));
  const double above = static_cast<double>(k.above);
  const __m256d a2 = _mm256_set1_pd(above * above);
  const __m256d vtm = _mm256_set1_pd(k.var_t * (1.0 - 1e-9));
  const __m256d zero = _mm256_setzero_pd();
  std::uint64_t may = 0;
  int i = 0;
  for (; i + 4 <= cn; i += 4) {
    const __m256d a = _mm256_cvtepi32_pd(ld128(s1 + i));
    const __m256d var_i =
        _mm256_sub_pd(_mm256_mul_pd(n, _mm256_cvtepi32_pd(ld128(s2 + i))), _mm256_mul_pd(a, a));
    const __m256d num =
        _mm256_sub_pd(_mm256_mul_pd(n, _mm256_cvtepi32_pd(ld128(acc + i))), _mm256_mul_pd(st, a));
    const __m256d m4 =
        _mm256_and_pd(_mm256_cmp_pd(num, zero, _CMP_GT_OQ),
                      _mm256_cmp_pd(_mm256_mul_pd(num, num),
                                    _mm256_mul_pd(_mm256_mul_pd(a2, var_i), vtm), _CMP_GT_OQ));
    may |= static_cast<std::uint64_t>(_mm256_movemask_pd(m4)) << i;
  }
  for (; i < cn; ++i) may |= std::uint64_t{1} << i;  // the last < 4: exact
  return may;
}

inline __m128d u32_to_f64(__m128i v) noexcept {  // the low two lanes, exact
  const __m128i bias = _mm_set1_epi32(static_cast<int>(0x80000000U));
  return _mm_add_pd(_mm_cvtepi32_pd(_mm_xor_si128(v, bias)), _mm_set1_pd(2147483648.0));
}
}  // namespace

bool avx2() noexcept { return g_avx2_mode != 0 && cpu_has_avx2(); }
bool use_avx2(bool on) noexcept {
  g_avx2_mode = on ? -1 : 0;
  return avx2();
}

void ncc_dot_row_pairs(std::uint32_t* acc, const std::uint32_t* p, std::ptrdiff_t p_stride,
                       const std::uint8_t* t, int tw, int th, int nx) noexcept {
  if (nx < 4 || tw <= 0 || th <= 0) {
    scalar::ncc_dot_row_pairs(acc, p, p_stride, t, tw, th, nx);
    return;
  }
  const bool wide = nx >= 8 && avx2();
  Taps taps;
  bool add = false;
  for (int r = 0; r < th;) {  // chunks of template rows, each one step at least
    r = make_taps(t, tw, th, r, p_stride, taps);
    if (wide) {
      taps_row_avx2(acc, p, taps, add, nx);
    } else {
      taps_row_sse2(acc, p, taps, add, nx);
    }
    add = true;
  }
}

void pair_row_u8(const std::uint8_t* e, std::uint32_t* p, int w) noexcept {
  const __m128i z = _mm_setzero_si128();
  int x = 0;
  for (; x + 16 < w; x += 16) {  // reads e[x .. x + 16], x + 16 <= w - 1
    const __m128i a = ld128(e + x);
    const __m128i b = ld128(e + x + 1);
    const __m128i a0 = _mm_unpacklo_epi8(a, z);
    const __m128i a1 = _mm_unpackhi_epi8(a, z);
    const __m128i b0 = _mm_unpacklo_epi8(b, z);
    const __m128i b1 = _mm_unpackhi_epi8(b, z);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + x), _mm_unpacklo_epi16(a0, b0));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + x + 4), _mm_unpackhi_epi16(a0, b0));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + x + 8), _mm_unpacklo_epi16(a1, b1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p + x + 12), _mm_unpackhi_epi16(a1, b1));
  }
  for (; x + 1 < w; ++x) p[x] = e[x] | (static_cast<std::uint32_t>(e[x + 1]) << 16);
  p[w - 1] = e[w - 1];
}

NccWindow ncc_dot_sums(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t,
                       int tw, int th) noexcept {
  if (tw >= 16 && avx2()) return ncc_dot_sums_avx2(e, e_stride, t, tw, th);
  // 16-bit pixels: pmaddwd with the template (dot), with 1 (sum) and with
  // themselves (squares); pair sums <= 2 x 65025, added mod 2^32.
  constexpr std::uint8_t kTail[16] = {0,    0,    0,    0,    0,    0,    0,    0,
                                      0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  const __m128i z = _mm_setzero_si128();
  const __m128i one = _mm_set1_epi16(1);
  __m128i sd = z;
  __m128i ss = z;
  __m128i sq = z;
  NccWindow tail{};
  const auto add8 = [&](__m128i ev, __m128i tv) noexcept {
    sd = _mm_add_epi32(sd, _mm_madd_epi16(ev, tv));
    ss = _mm_add_epi32(ss, _mm_madd_epi16(ev, one));
    sq = _mm_add_epi32(sq, _mm_madd_epi16(ev, ev));
  };
  const auto load8 = [&](const std::uint8_t* q) noexcept {
    return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(q)), z);
  };
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    int c = 0;
    for (; c + 16 <= tw; c += 16) {
      const __m128i ev = ld128(er + c);
      const __m128i tv = ld128(tr + c);
      add8(_mm_unpacklo_epi8(ev, z), _mm_unpacklo_epi8(tv, z));
      add8(_mm_unpackhi_epi8(ev, z), _mm_unpackhi_epi8(tv, z));
    }
    for (; c + 8 <= tw; c += 8) add8(load8(er + c), load8(tr + c));
    if (c < tw && tw >= 8) {
      // The last tw - c < 8 pixels: the 8 ending at tw, the lanes already
      // counted zeroed in both the window and the template.
      const __m128i keep = load8(kTail + (tw - c));
      add8(_mm_and_si128(load8(er + tw - 8), keep), _mm_and_si128(load8(tr + tw - 8), keep));
    } else {
      for (; c < tw; ++c) {
        const std::uint32_t v = er[c];
        tail.dot += static_cast<std::uint32_t>(tr[c]) * v;
        tail.sum += v;
        tail.sum_sq += v * v;
      }
    }
  }
  const auto hsum = [](__m128i v) noexcept {
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
    v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
    return static_cast<std::uint32_t>(_mm_cvtsi128_si32(v));
  };
  return NccWindow{hsum(sd) + tail.dot, hsum(ss) + tail.sum, hsum(sq) + tail.sum_sq};
}

void box_row_u32(const std::uint32_t* top, const std::uint32_t* bot, int w, std::uint32_t* out,
                 int nx) noexcept {
  int x = 0;
  for (; x + 4 <= nx; x += 4) {
    const __m128i v = _mm_add_epi32(_mm_sub_epi32(ld128(bot + x + w), ld128(bot + x)),
                                    _mm_sub_epi32(ld128(top + x), ld128(top + x + w)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), v);
  }
  scalar::box_row_u32(top + x, bot + x, w, out + x, nx - x);
}

void ncc_score_row(const std::uint32_t* acc, const std::uint32_t* s1, const std::uint32_t* s2,
                   const NccScore& k, float* out, int nx) noexcept {
  // Two positions per step in double: the integers are exact (< 2^53), then
  // the reference's product, root, division, clamp and rounding.
  const __m128d n = _mm_set1_pd(static_cast<double>(k.n));
  const __m128d st = _mm_set1_pd(static_cast<double>(k.sum_t));
  const __m128d vt = _mm_set1_pd(k.var_t);
  const __m128d mv = _mm_set1_pd(k.min_var);
  const __m128d one = _mm_set1_pd(1.0);
  const __m128d mone = _mm_set1_pd(-1.0);
  const __m128d t_ok =
      k.var_t >= k.min_var ? _mm_castsi128_pd(_mm_set1_epi32(-1)) : _mm_setzero_pd();
  int x = 0;
  if (k.above >= 0.0F) {
    // Pruning (kernels.hpp): per chunk of 64 positions, first the bits of
    // those whose score may exceed `above` (no branch, no root, no
    // division), then the exact score of those alone (the reference's
    // scalar form), kNotAbove for the others.
    const double above = static_cast<double>(k.above);
    const __m128d a2 = _mm_set1_pd(above * above);
    const __m128d vtm = _mm_set1_pd(k.var_t * (1.0 - 1e-9));
    const __m128d zero = _mm_setzero_pd();
    const bool wide = k.n <= 33025 && avx2();
    for (; x < nx; x += 64) {
      const int cn = nx - x < 64 ? nx - x : 64;
      // An odd last position has no pair: exact.
      std::uint64_t may = (cn & 1) != 0 ? std::uint64_t{1} << (cn - 1) : 0U;
      if (wide) {
        may = may_bits_avx2(acc + x, s1 + x, s2 + x, k, cn);
      } else {
        for (int i = 0; i + 2 <= cn; i += 2) {
          const auto ld2 = [x, i](const std::uint32_t* q) noexcept {
            return u32_to_f64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(q + x + i)));
          };
          const __m128d a = ld2(s1);
          const __m128d var_i = _mm_sub_pd(_mm_mul_pd(n, ld2(s2)), _mm_mul_pd(a, a));
          const __m128d num = _mm_sub_pd(_mm_mul_pd(n, ld2(acc)), _mm_mul_pd(st, a));
          const __m128d m2 = _mm_and_pd(
              _mm_cmpgt_pd(num, zero),
              _mm_cmpgt_pd(_mm_mul_pd(num, num), _mm_mul_pd(_mm_mul_pd(a2, var_i), vtm)));
          may |= static_cast<std::uint64_t>(_mm_movemask_pd(m2)) << i;
        }
      }
      for (int i = 0; i < cn; ++i) out[x + i] = kNotAbove;
      while (may != 0) {  // at most 64 steps
        const int i = __builtin_ctzll(may);
        may &= may - 1;
        scalar::ncc_score_row(acc + x + i, s1 + x + i, s2 + x + i, k, out + x + i, 1);
      }
    }
    return;
  }
  for (; x + 2 <= nx; x += 2) {
    const auto ld2 = [x](const std::uint32_t* q) noexcept {
      return u32_to_f64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(q + x)));
    };
    const __m128d a = ld2(s1);
    const __m128d var_i = _mm_sub_pd(_mm_mul_pd(n, ld2(s2)), _mm_mul_pd(a, a));
    const __m128d num = _mm_sub_pd(_mm_mul_pd(n, ld2(acc)), _mm_mul_pd(st, a));
    __m128d v = _mm_div_pd(num, _mm_sqrt_pd(_mm_mul_pd(var_i, vt)));
    // v > 1 ? 1 : (v < -1 ? -1 : v), a NaN kept as the reference keeps it.
    const __m128d gt = _mm_cmpgt_pd(v, one);
    const __m128d lt = _mm_cmplt_pd(v, mone);
    v = _mm_or_pd(_mm_andnot_pd(lt, v), _mm_and_pd(lt, mone));
    v = _mm_or_pd(_mm_andnot_pd(gt, v), _mm_and_pd(gt, one));
    const __m128d ok = _mm_and_pd(_mm_cmpge_pd(var_i, mv), t_ok);
    const __m128 f = _mm_cvtpd_ps(_mm_and_pd(ok, v));  // not ok: +0
    _mm_storel_pi(reinterpret_cast<__m64*>(out + x), f);
  }
  scalar::ncc_score_row(acc + x, s1 + x, s2 + x, k, out + x, nx - x);
}

// ---------------------------------------------------------------- NEON
#elif defined(AARVIS_KERNELS_NEON)
namespace {
// N positions (a multiple of 8): the pairs of 8 positions de-interleaved
// into the pixels e[x + c] and e[x + c + 1] (vld2q_u16), each times its
// half of the tap's weight, u16 x u16 -> u32 (<= 65025) added mod 2^32, to
// acc (add) or stored. Five instructions per 16 multiply-adds.
template <std::size_t N>
void taps_block_neon(std::uint32_t* acc, const std::uint32_t* p, const Taps& taps,
                     bool add) noexcept {
  uint32x4_t s[N / 4];
  for (std::size_t j = 0; j < N / 4; ++j) s[j] = add ? vld1q_u32(acc + 4 * j) : vdupq_n_u32(0);
  for (int i = 0; i < taps.n; ++i) {
    const auto* q = reinterpret_cast<const std::uint16_t*>(p + taps.off[i]);
    const auto w0 = static_cast<std::uint16_t>(taps.w[i] & 0xFFFFU);
    const auto w1 = static_cast<std::uint16_t>(taps.w[i] >> 16);
    for (std::size_t j = 0; j < N / 8; ++j) {
      const uint16x8x2_t v = vld2q_u16(q + 16 * j);  // val[0]: e[x + c], val[1]: e[x + c + 1]
      s[2 * j] = vmlal_n_u16(s[2 * j], vget_low_u16(v.val[0]), w0);
      s[2 * j + 1] = vmlal_high_n_u16(s[2 * j + 1], v.val[0], w0);
      s[2 * j] = vmlal_n_u16(s[2 * j], vget_low_u16(v.val[1]), w1);
      s[2 * j + 1] = vmlal_high_n_u16(s[2 * j + 1], v.val[1], w1);
    }
  }
  for (std::size_t j = 0; j < N / 4; ++j) vst1q_u32(acc + 4 * j, s[j]);
}
}  // namespace

bool avx2() noexcept { return false; }
bool use_avx2(bool) noexcept { return false; }

void ncc_dot_row_pairs(std::uint32_t* acc, const std::uint32_t* p, std::ptrdiff_t p_stride,
                       const std::uint8_t* t, int tw, int th, int nx) noexcept {
  if (nx < 8 || tw <= 0 || th <= 0) {
    scalar::ncc_dot_row_pairs(acc, p, p_stride, t, tw, th, nx);
    return;
  }
  Taps taps;
  bool add = false;
  for (int r = 0; r < th;) {  // chunks of template rows, each one step at least
    r = make_taps(t, tw, th, r, p_stride, taps);
    int x = 0;
    for (; x + 16 <= nx; x += 16) taps_block_neon<16>(acc + x, p + x, taps, add);
    for (; x + 8 <= nx; x += 8) taps_block_neon<8>(acc + x, p + x, taps, add);
    if (x < nx) {  // one block ending at nx; the positions it repeats restored
      std::uint32_t keep[8];
      for (int i = 0; i < 8; ++i) keep[i] = acc[nx - 8 + i];
      taps_block_neon<8>(acc + nx - 8, p + nx - 8, taps, add);
      for (int i = 0; i < 8 - (nx - x); ++i) acc[nx - 8 + i] = keep[i];
    }
    add = true;
  }
}

void pair_row_u8(const std::uint8_t* e, std::uint32_t* p, int w) noexcept {
  int x = 0;
  for (; x + 8 < w; x += 8) {  // reads e[x .. x + 8], x + 8 <= w - 1
    const uint16x8_t a = vmovl_u8(vld1_u8(e + x));
    const uint16x8_t b = vmovl_u8(vld1_u8(e + x + 1));
    const uint16x8x2_t ab = vzipq_u16(a, b);  // a0 b0 a1 b1 ...
    vst1q_u32(p + x, vreinterpretq_u32_u16(ab.val[0]));
    vst1q_u32(p + x + 4, vreinterpretq_u32_u16(ab.val[1]));
  }
  for (; x + 1 < w; ++x) p[x] = e[x] | (static_cast<std::uint32_t>(e[x + 1]) << 16);
  p[w - 1] = e[w - 1];
}

NccWindow ncc_dot_sums(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t,
                       int tw, int th) noexcept {
  constexpr std::uint8_t kTail[16] = {0,    0,    0,    0,    0,    0,    0,    0,
                                      0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
  uint32x4_t sd = vdupq_n_u32(0);
  uint32x4_t ss = vdupq_n_u32(0);
  uint32x4_t sq = vdupq_n_u32(0);
  NccWindow tail{};
  const auto add8 = [&](uint8x8_t ev, uint8x8_t tv) noexcept {
    sd = vpadalq_u16(sd, vmull_u8(ev, tv));  // products <= 65025
    ss = vpadalq_u16(ss, vmovl_u8(ev));
    sq = vpadalq_u16(sq, vmull_u8(ev, ev));
  };
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    int c = 0;
    for (; c + 8 <= tw; c += 8) add8(vld1_u8(er + c), vld1_u8(tr + c));
    if (c < tw && tw >= 8) {
      const uint8x8_t keep = vld1_u8(kTail + (tw - c));
      add8(vand_u8(vld1_u8(er + tw - 8), keep), vand_u8(vld1_u8(tr + tw - 8), keep));
    } else {
      for (; c < tw; ++c) {
        const std::uint32_t v = er[c];
        tail.dot += static_cast<std::uint32_t>(tr[c]) * v;
        tail.sum += v;
        tail.sum_sq += v * v;
      }
    }
  }
  return NccWindow{vaddvq_u32(sd) + tail.dot, vaddvq_u32(ss) + tail.sum,
                   vaddvq_u32(sq) + tail.sum_sq};
}

void box_row_u32(const std::uint32_t* top, const std::uint32_t* bot, int w, std::uint32_t* out,
                 int nx) noexcept {
  int x = 0;
  for (; x + 4 <= nx; x += 4) {
    const uint32x4_t v = vaddq_u32(vsubq_u32(vld1q_u32(bot + x + w), vld1q_u32(bot + x)),
                                   vsubq_u32(vld1q_u32(top + x), vld1q_u32(top + x + w)));
    vst1q_u32(out + x, v);
  }
  scalar::box_row_u32(top + x, bot + x, w, out + x, nx - x);
}

void ncc_score_row(const std::uint32_t* acc, const std::uint32_t* s1, const std::uint32_t* s2,
                   const NccScore& k, float* out, int nx) noexcept {
  const float64x2_t n = vdupq_n_f64(static_cast<double>(k.n));
  const float64x2_t st = vdupq_n_f64(static_cast<double>(k.sum_t));
  const float64x2_t vt = vdupq_n_f64(k.var_t);
  const float64x2_t mv = vdupq_n_f64(k.min_var);
  const float64x2_t one = vdupq_n_f64(1.0);
  const float64x2_t mone = vdupq_n_f64(-1.0);
  const uint64x2_t t_ok = vdupq_n_u64(k.var_t >= k.min_var ? ~0ULL : 0ULL);
  const bool prune = k.above >= 0.0F;  // kernels.hpp: skip pairs provably <= above
  const double above = static_cast<double>(k.above);
  const float64x2_t a2 = vdupq_n_f64(above * above);
  const float64x2_t vtm = vdupq_n_f64(k.var_t * (1.0 - 1e-9));
  const float64x2_t zero = vdupq_n_f64(0.0);
  int x = 0;
  for (; x + 2 <= nx; x += 2) {
    const auto ld2 = [x](const std::uint32_t* q) noexcept {
      return vcvtq_f64_u64(vmovl_u32(vld1_u32(q + x)));  // exact
    };
    const float64x2_t a = ld2(s1);
    // Separate multiplies and subtractions (no fused form): the reference's.
    const float64x2_t var_i = vsubq_f64(vmulq_f64(n, ld2(s2)), vmulq_f64(a, a));
    const float64x2_t num = vsubq_f64(vmulq_f64(n, ld2(acc)), vmulq_f64(st, a));
    if (prune) {
      const uint64x2_t may =
          vandq_u64(vcgtq_f64(num, zero),
                    vcgtq_f64(vmulq_f64(num, num), vmulq_f64(vmulq_f64(a2, var_i), vtm)));
      if ((vgetq_lane_u64(may, 0) | vgetq_lane_u64(may, 1)) == 0) {
        out[x] = kNotAbove;
        out[x + 1] = kNotAbove;
        continue;
      }
    }
    float64x2_t v = vdivq_f64(num, vsqrtq_f64(vmulq_f64(var_i, vt)));
    v = vbslq_f64(vcltq_f64(v, mone), mone, v);
    v = vbslq_f64(vcgtq_f64(v, one), one, v);
    const uint64x2_t ok = vandq_u64(vcgeq_f64(var_i, mv), t_ok);
    const float64x2_t r = vreinterpretq_f64_u64(vandq_u64(ok, vreinterpretq_u64_f64(v)));
    vst1_f32(out + x, vcvt_f32_f64(r));
  }
  scalar::ncc_score_row(acc + x, s1 + x, s2 + x, k, out + x, nx - x);
}

// ---------------------------------------------------------------- other
#else
bool avx2() noexcept { return false; }
bool use_avx2(bool) noexcept { return false; }
void ncc_dot_row_pairs(std::uint32_t* acc, const std::uint32_t* p, std::ptrdiff_t p_stride,
                       const std::uint8_t* t, int tw, int th, int nx) noexcept {
  scalar::ncc_dot_row_pairs(acc, p, p_stride, t, tw, th, nx);
}
void pair_row_u8(const std::uint8_t* e, std::uint32_t* p, int w) noexcept {
  scalar::pair_row_u8(e, p, w);
}
NccWindow ncc_dot_sums(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t,
                       int tw, int th) noexcept {
  return scalar::ncc_dot_sums(e, e_stride, t, tw, th);
}
void box_row_u32(const std::uint32_t* top, const std::uint32_t* bot, int w, std::uint32_t* out,
                 int nx) noexcept {
  scalar::box_row_u32(top, bot, w, out, nx);
}
void ncc_score_row(const std::uint32_t* acc, const std::uint32_t* s1, const std::uint32_t* s2,
                   const NccScore& k, float* out, int nx) noexcept {
  scalar::ncc_score_row(acc, s1, s2, k, out, nx);
}
#endif

}  // namespace aarvis::imaging::kernels
