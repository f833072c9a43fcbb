// The detector's kernels of kernels.hpp: the one-window NCC dot product of
// the refinement, the integral images' rows, the 3 x 3 edge blur, the segmentation's dark pixels,
// the threshold ladder's band test and the region contour flags. All are integer kernels, bit-exact
// with their scalar references on every path.
#include "aarvis/imaging/kernels.hpp"
#include "simd_isa.hpp"

namespace aarvis::imaging::kernels {

#if defined(AARVIS_KERNELS_SSE2) || defined(AARVIS_KERNELS_NEON)
namespace {
// kTailMask + k, 8 bytes: 8 - k zero bytes, then k bytes 0xFF (1 <= k <= 7).
constexpr std::uint8_t kTailMask[16] = {0,    0,    0,    0,    0,    0,    0,    0,
                                        0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF};
}  // namespace
#endif

// ---------------------------------------------------------------- scalar
namespace scalar {

std::uint32_t ncc_dot(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t, int tw,
                      int th) noexcept {
  std::uint32_t dot = 0;  // unsigned: wraps, never UB
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    for (int c = 0; c < tw; ++c) dot += static_cast<std::uint32_t>(tr[c]) * er[c];
  }
  return dot;
}

void integral_row(const std::uint8_t* e, const std::uint32_t* sp, const std::uint32_t* qp,
                  std::uint32_t* s, std::uint32_t* q, int w) noexcept {
  std::uint32_t run = 0;  // unsigned: wraps, never UB
  std::uint32_t runq = 0;
  for (int x = 0; x < w; ++x) {
    const std::uint32_t v = e[x];
    run += v;
    runq += v * v;
    s[x + 1] = sp[x + 1] + run;
    q[x + 1] = qp[x + 1] + runq;
  }
}

void box3_row_u8(const std::uint8_t* s, std::uint16_t* d, int w) noexcept {
  for (int x = 0; x < w; ++x) {
    const int l = x > 0 ? x - 1 : 0;
    const int r = x + 1 < w ? x + 1 : w - 1;
    d[x] = static_cast<std::uint16_t>(s[l] + s[x] + s[r]);
  }
}

void box3_mean_rows(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                    std::uint8_t* d, int w) noexcept {
  for (int x = 0; x < w; ++x) d[x] = static_cast<std::uint8_t>((a[x] + b[x] + c[x] + 4) / 9);
}

void dark_flags_row(const std::uint8_t* g, const std::uint8_t* m, int threshold, std::uint8_t* d,
                    int n) noexcept {
  for (int x = 0; x < n; ++x) {
    d[x] = static_cast<std::uint8_t>(g[x] < threshold && (m == nullptr || m[x] == 0) ? 1 : 0);
  }
}

int band_count_row(const std::uint8_t* g, const std::uint8_t* m, int lo, int hi, int n) noexcept {
  int count = 0;
  for (int x = 0; x < n; ++x) {
    if (g[x] >= lo && g[x] < hi && (m == nullptr || m[x] == 0)) ++count;
  }
  return count;
}

void contour_flags_row(const std::uint16_t* up, const std::uint16_t* row, const std::uint16_t* dn,
                       const std::uint8_t* mup, const std::uint8_t* mrow, const std::uint8_t* mdn,
                       std::uint16_t label, std::uint8_t* f, int n) noexcept {
  const bool use_mask = mrow != nullptr;
  for (int x = 0; x < n; ++x) {
    if (row[x] != label) {
      f[x] = 0;
      continue;
    }
    const std::uint16_t nl[4] = {row[x + 1], row[x - 1], dn[x], up[x]};
    const bool probe[4] = {use_mask && mrow[x + 1] != 0, use_mask && mrow[x - 1] != 0,
                           use_mask && mdn[x] != 0, use_mask && mup[x] != 0};
    unsigned bits = 0;
    for (int k = 0; k < 4; ++k) {
      if (probe[k]) {
        bits |= 16U << k;
      } else if (nl[k] != label) {
        bits |= 1U << k;
      }
    }
    f[x] = static_cast<std::uint8_t>(bits);
  }
}

}  // namespace scalar

// ---------------------------------------------------------------- SSE2
#if defined(AARVIS_KERNELS_SSE2)
namespace {
inline __m128i load8_u16(const std::uint8_t* p) noexcept {  // 8 pixels widened to 16 bits
  return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)),
                           _mm_setzero_si128());
}
inline __m128i load_u16(const std::uint16_t* p) noexcept {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}
inline std::uint32_t hsum32(__m128i v) noexcept {
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(v));
}
}  // namespace

std::uint32_t ncc_dot(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t, int tw,
                      int th) noexcept {
  // pmaddwd of 16-bit pixels: a pair sum <= 2 x 65025, added mod 2^32.
  const __m128i z = _mm_setzero_si128();
  __m128i s = z;
  std::uint32_t tail = 0;
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    int c = 0;
    for (; c + 16 <= tw; c += 16) {
      const __m128i ev = _mm_loadu_si128(reinterpret_cast<const __m128i*>(er + c));
      const __m128i tv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(tr + c));
      s = _mm_add_epi32(s, _mm_madd_epi16(_mm_unpacklo_epi8(ev, z), _mm_unpacklo_epi8(tv, z)));
      s = _mm_add_epi32(s, _mm_madd_epi16(_mm_unpackhi_epi8(ev, z), _mm_unpackhi_epi8(tv, z)));
    }
    for (; c + 8 <= tw; c += 8)
      s = _mm_add_epi32(s, _mm_madd_epi16(load8_u16(er + c), load8_u16(tr + c)));
    if (c < tw && tw >= 8) {
      // The last tw - c < 8 pixels: the 8 ending at tw, the template's
      // already counted lanes zeroed.
      const __m128i keep = load8_u16(kTailMask + (tw - c));
      const __m128i tv = _mm_and_si128(load8_u16(tr + tw - 8), keep);
      s = _mm_add_epi32(s, _mm_madd_epi16(load8_u16(er + tw - 8), tv));
    } else {
      for (; c < tw; ++c) tail += static_cast<std::uint32_t>(tr[c]) * er[c];
    }
  }
  return hsum32(s) + tail;
}

namespace {
// Inclusive prefix sum of 4 u32 lanes plus carry (every lane), mod 2^32.
inline __m128i prefix4(__m128i v, __m128i carry) noexcept {
  v = _mm_add_epi32(v, _mm_slli_si128(v, 4));
  v = _mm_add_epi32(v, _mm_slli_si128(v, 8));
  return _mm_add_epi32(v, carry);
}
inline __m128i last_lane(__m128i v) noexcept {
  return _mm_shuffle_epi32(v, _MM_SHUFFLE(3, 3, 3, 3));
}
}  // namespace

void integral_row(const std::uint8_t* e, const std::uint32_t* sp, const std::uint32_t* qp,
                  std::uint32_t* s, std::uint32_t* q, int w) noexcept {
  const __m128i z = _mm_setzero_si128();
  __m128i cs = z;  // running sums so far, in every lane
  __m128i cq = z;
  const auto ld = [](const std::uint32_t* p) noexcept {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  };
  const auto st = [](std::uint32_t* p, __m128i v) noexcept {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v);
  };
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    const __m128i v16 = load8_u16(e + x);
    const __m128i sq16 = _mm_mullo_epi16(v16, v16);  // <= 65025: exact in 16 bits
    const __m128i v0 = _mm_unpacklo_epi16(v16, z);
    const __m128i v1 = _mm_unpackhi_epi16(v16, z);
    const __m128i q0 = _mm_unpacklo_epi16(sq16, z);
    const __m128i q1 = _mm_unpackhi_epi16(sq16, z);
    const __m128i ps0 = prefix4(v0, cs);
    const __m128i ps1 = prefix4(v1, last_lane(ps0));
    const __m128i pq0 = prefix4(q0, cq);
    const __m128i pq1 = prefix4(q1, last_lane(pq0));
    cs = last_lane(ps1);
    cq = last_lane(pq1);
    st(s + x + 1, _mm_add_epi32(ld(sp + x + 1), ps0));
    st(s + x + 5, _mm_add_epi32(ld(sp + x + 5), ps1));
    st(q + x + 1, _mm_add_epi32(ld(qp + x + 1), pq0));
    st(q + x + 5, _mm_add_epi32(ld(qp + x + 5), pq1));
  }
  auto run = static_cast<std::uint32_t>(_mm_cvtsi128_si32(cs));
  auto runq = static_cast<std::uint32_t>(_mm_cvtsi128_si32(cq));
  for (; x < w; ++x) {
    const std::uint32_t v = e[x];
    run += v;
    runq += v * v;
    s[x + 1] = sp[x + 1] + run;
    q[x + 1] = qp[x + 1] + runq;
  }
}

void box3_row_u8(const std::uint8_t* s, std::uint16_t* d, int w) noexcept {
  if (w < 10) {
    scalar::box3_row_u8(s, d, w);
    return;
  }
  d[0] = static_cast<std::uint16_t>(s[0] + s[0] + s[1]);
  int x = 1;
  for (; x + 8 <= w - 1; x += 8) {  // reads s[x - 1 .. x + 8] < w
    const __m128i v =
        _mm_add_epi16(_mm_add_epi16(load8_u16(s + x - 1), load8_u16(s + x)), load8_u16(s + x + 1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(d + x), v);
  }
  for (; x < w; ++x) {
    const int r = x + 1 < w ? x + 1 : w - 1;
    d[x] = static_cast<std::uint16_t>(s[x - 1] + s[x] + s[r]);
  }
}

void box3_mean_rows(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                    std::uint8_t* d, int w) noexcept {
  // v / 9 = (v x 7282) >> 16 for v <= 2299 (= 3 x 765 + 4): the error
  // v x 2 / (9 x 65536) < 1 / 9 keeps every quotient (Kernels.Box3Mean*).
  const __m128i four = _mm_set1_epi16(4);
  const __m128i inv9 = _mm_set1_epi16(7282);
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    const __m128i v = _mm_add_epi16(
        _mm_add_epi16(_mm_add_epi16(load_u16(a + x), load_u16(b + x)), load_u16(c + x)), four);
    const __m128i q = _mm_mulhi_epu16(v, inv9);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(d + x), _mm_packus_epi16(q, q));
  }
  scalar::box3_mean_rows(a + x, b + x, c + x, d + x, w - x);
}

void dark_flags_row(const std::uint8_t* g, const std::uint8_t* m, int threshold, std::uint8_t* d,
                    int n) noexcept {
  if (threshold <= 0 || threshold > 255) {
    scalar::dark_flags_row(g, m, threshold, d, n);
    return;
  }
  // g < t  <=>  min(g, t - 1) == g (unsigned bytes, 1 <= t <= 255).
  const __m128i tm1 = _mm_set1_epi8(static_cast<char>(threshold - 1));
  const __m128i one = _mm_set1_epi8(1);
  const __m128i z = _mm_setzero_si128();
  int x = 0;
  for (; x + 16 <= n; x += 16) {
    const __m128i gv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(g + x));
    __m128i dk = _mm_cmpeq_epi8(_mm_min_epu8(gv, tm1), gv);
    if (m != nullptr) {
      const __m128i mv = _mm_loadu_si128(reinterpret_cast<const __m128i*>(m + x));
      dk = _mm_and_si128(dk, _mm_cmpeq_epi8(mv, z));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(d + x), _mm_and_si128(dk, one));
  }
  scalar::dark_flags_row(g + x, m != nullptr ? m + x : nullptr, threshold, d + x, n - x);
}

int band_count_row(const std::uint8_t* g, const std::uint8_t* m, int lo, int hi, int n) noexcept {
  if (lo < 0 || hi > 256 || hi - lo < 1 || hi - lo > 255) {
    return scalar::band_count_row(g, m, lo, hi, n);
  }
  // lo <= g < hi  <=>  (g - lo) mod 256 <= hi - lo - 1 (a g below lo wraps
  // to >= 256 - lo >= hi - lo), tested as min(v, d) == v.
  const __m128i vlo = _mm_set1_epi8(static_cast<char>(lo));
  const __m128i d = _mm_set1_epi8(static_cast<char>(hi - lo - 1));
  const __m128i one = _mm_set1_epi8(1);
  const __m128i z = _mm_setzero_si128();
  __m128i sum = z;  // two 64-bit lanes of byte sums
  int x = 0;
  for (; x + 16 <= n; x += 16) {
    const __m128i v = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(g + x)), vlo);
    __m128i in = _mm_cmpeq_epi8(_mm_min_epu8(v, d), v);
    if (m != nullptr) {
      in = _mm_and_si128(
          in, _mm_cmpeq_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(m + x)), z));
    }
    sum = _mm_add_epi64(sum, _mm_sad_epu8(_mm_and_si128(in, one), z));
  }
  const int vec = _mm_cvtsi128_si32(sum) + _mm_cvtsi128_si32(_mm_unpackhi_epi64(sum, sum));
  return vec + scalar::band_count_row(g + x, m != nullptr ? m + x : nullptr, lo, hi, n - x);
}

void contour_flags_row(const std::uint16_t* up, const std::uint16_t* row, const std::uint16_t* dn,
                       const std::uint8_t* mup, const std::uint8_t* mrow, const std::uint8_t* mdn,
                       std::uint16_t label, std::uint8_t* f, int n) noexcept {
  const __m128i lab = _mm_set1_epi16(static_cast<short>(label));
  const __m128i z = _mm_setzero_si128();
  const __m128i ones = _mm_set1_epi16(-1);
  const bool use_mask = mrow != nullptr;
  // Neighbour k differs (or is a probe pixel): bit k (bit 4 + k) of the flag.
  const auto bit = [&](__m128i centre, __m128i nb_label, __m128i probe, int k) noexcept {
    const __m128i differs = _mm_andnot_si128(_mm_cmpeq_epi16(nb_label, lab), ones);
    const __m128i free = _mm_andnot_si128(probe, _mm_and_si128(centre, differs));
    const __m128i occ = _mm_and_si128(centre, probe);
    return _mm_or_si128(_mm_and_si128(free, _mm_set1_epi16(static_cast<short>(1 << k))),
                        _mm_and_si128(occ, _mm_set1_epi16(static_cast<short>(16 << k))));
  };
  if (n < 8) {
    scalar::contour_flags_row(up, row, dn, mup, mrow, mdn, label, f, n);
    return;
  }
  // Blocks of 8; the last block ends at n and recomputes the flags it
  // shares with the one before (the same values: no scalar tail).
  for (int b = 0; b < n; b += 8) {
    const int x = b + 8 <= n ? b : n - 8;
    const __m128i centre = _mm_cmpeq_epi16(load_u16(row + x), lab);
    if (_mm_movemask_epi8(centre) == 0) {  // no region pixel among the 8
      _mm_storel_epi64(reinterpret_cast<__m128i*>(f + x), z);
      continue;
    }
    __m128i pr = z, pl = z, pd = z, pu = z;  // probe pixel: all ones
    if (use_mask) {
      pr = _mm_andnot_si128(_mm_cmpeq_epi16(load8_u16(mrow + x + 1), z), ones);
      pl = _mm_andnot_si128(_mm_cmpeq_epi16(load8_u16(mrow + x - 1), z), ones);
      pd = _mm_andnot_si128(_mm_cmpeq_epi16(load8_u16(mdn + x), z), ones);
      pu = _mm_andnot_si128(_mm_cmpeq_epi16(load8_u16(mup + x), z), ones);
    }
    const __m128i v = _mm_or_si128(
        _mm_or_si128(bit(centre, load_u16(row + x + 1), pr, 0),
                     bit(centre, load_u16(row + x - 1), pl, 1)),
        _mm_or_si128(bit(centre, load_u16(dn + x), pd, 2), bit(centre, load_u16(up + x), pu, 3)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(f + x), _mm_packus_epi16(v, v));
  }
}

// ---------------------------------------------------------------- NEON
#elif defined(AARVIS_KERNELS_NEON)
std::uint32_t ncc_dot(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t, int tw,
                      int th) noexcept {
  // u8 x u8 -> u16 products (<= 65025), pairwise added into u32 lanes.
  uint32x4_t s = vdupq_n_u32(0);
  std::uint32_t tail = 0;
  for (int r = 0; r < th; ++r) {
    const std::uint8_t* er = e + static_cast<std::ptrdiff_t>(r) * e_stride;
    const std::uint8_t* tr = t + static_cast<std::ptrdiff_t>(r) * tw;
    int c = 0;
    for (; c + 16 <= tw; c += 16) {
      const uint8x16_t ev = vld1q_u8(er + c);
      const uint8x16_t tv = vld1q_u8(tr + c);
      s = vpadalq_u16(s, vmull_u8(vget_low_u8(ev), vget_low_u8(tv)));
      s = vpadalq_u16(s, vmull_high_u8(ev, tv));
    }
    for (; c + 8 <= tw; c += 8) s = vpadalq_u16(s, vmull_u8(vld1_u8(er + c), vld1_u8(tr + c)));
    if (c < tw && tw >= 8) {
      // The last tw - c < 8 pixels: the 8 ending at tw, the template's
      // already counted lanes zeroed.
      const uint8x8_t tv = vand_u8(vld1_u8(tr + tw - 8), vld1_u8(kTailMask + (tw - c)));
      s = vpadalq_u16(s, vmull_u8(vld1_u8(er + tw - 8), tv));
    } else {
      for (; c < tw; ++c) tail += static_cast<std::uint32_t>(tr[c]) * er[c];
    }
  }
  return vaddvq_u32(s) + tail;
}

namespace {
// Inclusive prefix sum of 4 u32 lanes plus carry (every lane), mod 2^32.
inline uint32x4_t prefix4(uint32x4_t v, uint32x4_t carry) noexcept {
  const uint32x4_t z = vdupq_n_u32(0);
  v = vaddq_u32(v, vextq_u32(z, v, 3));
  v = vaddq_u32(v, vextq_u32(z, v, 2));
  return vaddq_u32(v, carry);
}
}  // namespace

void integral_row(const std::uint8_t* e, const std::uint32_t* sp, const std::uint32_t* qp,
                  std::uint32_t* s, std::uint32_t* q, int w) noexcept {
  uint32x4_t cs = vdupq_n_u32(0);  // running sums so far, in every lane
  uint32x4_t cq = vdupq_n_u32(0);
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    const uint8x8_t v8 = vld1_u8(e + x);
    const uint16x8_t v16 = vmovl_u8(v8);
    const uint16x8_t sq16 = vmull_u8(v8, v8);  // <= 65025
    const uint32x4_t ps0 = prefix4(vmovl_u16(vget_low_u16(v16)), cs);
    const uint32x4_t ps1 = prefix4(vmovl_high_u16(v16), vdupq_laneq_u32(ps0, 3));
    const uint32x4_t pq0 = prefix4(vmovl_u16(vget_low_u16(sq16)), cq);
    const uint32x4_t pq1 = prefix4(vmovl_high_u16(sq16), vdupq_laneq_u32(pq0, 3));
    cs = vdupq_laneq_u32(ps1, 3);
    cq = vdupq_laneq_u32(pq1, 3);
    vst1q_u32(s + x + 1, vaddq_u32(vld1q_u32(sp + x + 1), ps0));
    vst1q_u32(s + x + 5, vaddq_u32(vld1q_u32(sp + x + 5), ps1));
    vst1q_u32(q + x + 1, vaddq_u32(vld1q_u32(qp + x + 1), pq0));
    vst1q_u32(q + x + 5, vaddq_u32(vld1q_u32(qp + x + 5), pq1));
  }
  std::uint32_t run = vgetq_lane_u32(cs, 0);
  std::uint32_t runq = vgetq_lane_u32(cq, 0);
  for (; x < w; ++x) {
    const std::uint32_t v = e[x];
    run += v;
    runq += v * v;
    s[x + 1] = sp[x + 1] + run;
    q[x + 1] = qp[x + 1] + runq;
  }
}

void box3_row_u8(const std::uint8_t* s, std::uint16_t* d, int w) noexcept {
  if (w < 10) {
    scalar::box3_row_u8(s, d, w);
    return;
  }
  d[0] = static_cast<std::uint16_t>(s[0] + s[0] + s[1]);
  int x = 1;
  for (; x + 8 <= w - 1; x += 8) {  // reads s[x - 1 .. x + 8] < w
    vst1q_u16(d + x, vaddw_u8(vaddl_u8(vld1_u8(s + x - 1), vld1_u8(s + x)), vld1_u8(s + x + 1)));
  }
  for (; x < w; ++x) {
    const int r = x + 1 < w ? x + 1 : w - 1;
    d[x] = static_cast<std::uint16_t>(s[x - 1] + s[x] + s[r]);
  }
}

void box3_mean_rows(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                    std::uint8_t* d, int w) noexcept {
  // v / 9 = (v x 7282) >> 16 for v <= 2299 (see the SSE2 path).
  const uint16x4_t inv9 = vdup_n_u16(7282);
  int x = 0;
  for (; x + 8 <= w; x += 8) {
    const uint16x8_t v = vaddq_u16(
        vaddq_u16(vaddq_u16(vld1q_u16(a + x), vld1q_u16(b + x)), vld1q_u16(c + x)), vdupq_n_u16(4));
    const uint16x4_t lo = vshrn_n_u32(vmull_u16(vget_low_u16(v), inv9), 16);
    const uint16x4_t hi = vshrn_n_u32(vmull_u16(vget_high_u16(v), inv9), 16);
    vst1_u8(d + x, vmovn_u16(vcombine_u16(lo, hi)));
  }
  scalar::box3_mean_rows(a + x, b + x, c + x, d + x, w - x);
}

void dark_flags_row(const std::uint8_t* g, const std::uint8_t* m, int threshold, std::uint8_t* d,
                    int n) noexcept {
  if (threshold <= 0 || threshold > 255) {
    scalar::dark_flags_row(g, m, threshold, d, n);
    return;
  }
  const uint8x16_t t = vdupq_n_u8(static_cast<std::uint8_t>(threshold));
  const uint8x16_t one = vdupq_n_u8(1);
  int x = 0;
  for (; x + 16 <= n; x += 16) {
    uint8x16_t dk = vcltq_u8(vld1q_u8(g + x), t);
    if (m != nullptr) dk = vandq_u8(dk, vceqq_u8(vld1q_u8(m + x), vdupq_n_u8(0)));
    vst1q_u8(d + x, vandq_u8(dk, one));
  }
  scalar::dark_flags_row(g + x, m != nullptr ? m + x : nullptr, threshold, d + x, n - x);
}

int band_count_row(const std::uint8_t* g, const std::uint8_t* m, int lo, int hi, int n) noexcept {
  if (lo < 0 || hi > 256 || hi - lo < 1 || hi - lo > 255) {
    return scalar::band_count_row(g, m, lo, hi, n);
  }
  // lo <= g < hi  <=>  (g - lo) mod 256 < hi - lo (see the SSE2 path).
  const uint8x16_t vlo = vdupq_n_u8(static_cast<std::uint8_t>(lo));
  const uint8x16_t width = vdupq_n_u8(static_cast<std::uint8_t>(hi - lo));
  const uint8x16_t one = vdupq_n_u8(1);
  int count = 0;
  int x = 0;
  for (; x + 16 <= n; x += 16) {
    uint8x16_t in = vcltq_u8(vsubq_u8(vld1q_u8(g + x), vlo), width);
    if (m != nullptr) in = vandq_u8(in, vceqq_u8(vld1q_u8(m + x), vdupq_n_u8(0)));
    count += vaddlvq_u8(vandq_u8(in, one));
  }
  return count + scalar::band_count_row(g + x, m != nullptr ? m + x : nullptr, lo, hi, n - x);
}

void contour_flags_row(const std::uint16_t* up, const std::uint16_t* row, const std::uint16_t* dn,
                       const std::uint8_t* mup, const std::uint8_t* mrow, const std::uint8_t* mdn,
                       std::uint16_t label, std::uint8_t* f, int n) noexcept {
  const uint16x8_t lab = vdupq_n_u16(label);
  const bool use_mask = mrow != nullptr;
  // Neighbour k differs (or is a probe pixel): bit k (bit 4 + k) of the flag.
  const auto bit = [&](uint16x8_t centre, uint16x8_t nb_label, uint16x8_t probe, int k) noexcept {
    const uint16x8_t free = vbicq_u16(vbicq_u16(centre, vceqq_u16(nb_label, lab)), probe);
    const uint16x8_t occ = vandq_u16(centre, probe);
    return vorrq_u16(vandq_u16(free, vdupq_n_u16(static_cast<std::uint16_t>(1U << k))),
                     vandq_u16(occ, vdupq_n_u16(static_cast<std::uint16_t>(16U << k))));
  };
  const auto probe = [](const std::uint8_t* p) noexcept {  // mask byte != 0: all ones
    return vtstq_u16(vmovl_u8(vld1_u8(p)), vdupq_n_u16(0xFF));
  };
  if (n < 8) {
    scalar::contour_flags_row(up, row, dn, mup, mrow, mdn, label, f, n);
    return;
  }
  // Blocks of 8; the last block ends at n and recomputes the flags it
  // shares with the one before (the same values: no scalar tail).
  for (int b = 0; b < n; b += 8) {
    const int x = b + 8 <= n ? b : n - 8;
    const uint16x8_t centre = vceqq_u16(vld1q_u16(row + x), lab);
    if (vmaxvq_u16(centre) == 0) {  // no region pixel among the 8
      vst1_u8(f + x, vdup_n_u8(0));
      continue;
    }
    const uint16x8_t z = vdupq_n_u16(0);
    const uint16x8_t pr = use_mask ? probe(mrow + x + 1) : z;
    const uint16x8_t pl = use_mask ? probe(mrow + x - 1) : z;
    const uint16x8_t pd = use_mask ? probe(mdn + x) : z;
    const uint16x8_t pu = use_mask ? probe(mup + x) : z;
    const uint16x8_t v = vorrq_u16(
        vorrq_u16(bit(centre, vld1q_u16(row + x + 1), pr, 0),
                  bit(centre, vld1q_u16(row + x - 1), pl, 1)),
        vorrq_u16(bit(centre, vld1q_u16(dn + x), pd, 2), bit(centre, vld1q_u16(up + x), pu, 3)));
    vst1_u8(f + x, vmovn_u16(v));
  }
}

// ---------------------------------------------------------------- other
#else
std::uint32_t ncc_dot(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t, int tw,
                      int th) noexcept {
  return scalar::ncc_dot(e, e_stride, t, tw, th);
}
void integral_row(const std::uint8_t* e, const std::uint32_t* sp, const std::uint32_t* qp,
                  std::uint32_t* s, std::uint32_t* q, int w) noexcept {
  scalar::integral_row(e, sp, qp, s, q, w);
}
void box3_row_u8(const std::uint8_t* s, std::uint16_t* d, int w) noexcept {
  scalar::box3_row_u8(s, d, w);
}
void box3_mean_rows(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                    std::uint8_t* d, int w) noexcept {
  scalar::box3_mean_rows(a, b, c, d, w);
}
void dark_flags_row(const std::uint8_t* g, const std::uint8_t* m, int threshold, std::uint8_t* d,
                    int n) noexcept {
  scalar::dark_flags_row(g, m, threshold, d, n);
}
int band_count_row(const std::uint8_t* g, const std::uint8_t* m, int lo, int hi, int n) noexcept {
  return scalar::band_count_row(g, m, lo, hi, n);
}
void contour_flags_row(const std::uint16_t* up, const std::uint16_t* row, const std::uint16_t* dn,
                       const std::uint8_t* mup, const std::uint8_t* mrow, const std::uint8_t* mdn,
                       std::uint16_t label, std::uint8_t* f, int n) noexcept {
  scalar::contour_flags_row(up, row, dn, mup, mrow, mdn, label, f, n);
}
#endif

}  // namespace aarvis::imaging::kernels
