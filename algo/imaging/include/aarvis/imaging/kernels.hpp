#pragma once
// Pixel kernels with a SIMD path: the inner loops of Sobel, the 8-bit
// half-resolution downsample, the detector's NCC dot products, edge blur and
// region contour test, and the tracker's ICIA warp and Gauss-Newton sums.
//
// Every kernel has two entry points with the same contract:
//   kernels::scalar::f  the reference: plain loops, the definition;
//   kernels::f          the fast path: SSE2 on x86-64 (the baseline ISA, no
//                       run-time check needed), NEON on aarch64 (always
//                       present on ARMv8-A), else the scalar reference. A few
//                       x86-64 kernels (said per kernel) also have an AVX2
//                       path, compiled with a target attribute and taken
//                       only where the CPU has AVX2 (kernels::avx2()), so
//                       the build still runs on any x86-64.
// The integer kernels and the warp are bit-exact: kernels::f == kernels::scalar::f for
// every input (imaging_tests, Kernels.*, on random rows of every width
// 1..67 and on odd and even image sizes; the aarch64 build runs the same
// tests on the NEON path under qemu). kernels::kPath names the path compiled
// in, so a test log shows which one it checked.
//
// Flight rules: no heap, no exceptions, loops bounded by the width arguments;
// the caller guarantees the pointers cover the ranges stated per kernel (the
// SIMD paths read and write nothing outside them: their vector tails fall
// back to the scalar loop, or for ncc_dot_row repeat the last 8 positions).
#include <cstddef>
#include <cstdint>

namespace aarvis::imaging::kernels {

enum class Path { kScalar, kSse2, kNeon };
extern const Path kPath;
const char* path_name(Path p) noexcept;

// Sobel, one output row: out[x] = min(255, (|gx| + |gy| + 2) >> 2) for x in
// [0, w), with a, b, c the rows above, at and below (already clamped at the
// image's top and bottom) and columns clamped at 0 and w - 1. smooth and
// diff are scratch of at least w + 2 int16 each. 1 <= w.
void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept;

// Half-resolution 8-bit downsample, one output row: d[x] = (a[2x] + a[2x+1] +
// b[2x] + b[2x+1] + 2) >> 2 for x in [0, dw); a and b hold 2 dw pixels.
void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept;

// Block mean of an 8-bit image into float, one output row (the pyramid's
// base level): d[x] = float(sum of the 2^k x 2^k block at (2^k x, 0)) / 4^k
// for x in [0, dw); src holds 2^k rows (stride bytes apart) of 2^k dw pixels.
// 0 <= k <= 7; SIMD for k = 0 and 1 (the sums are exact integers below 2^24,
// so the result is exact on every path).
void block_mean_row_u8(const std::uint8_t* src, std::ptrdiff_t stride, int log2_factor, float* d,
                       int dw) noexcept;

// NCC dot products of a tw x th template t (rows packed, tw apart) with nx
// consecutive windows of an 8-bit image: for x in [0, nx),
//   acc[x] = sum_{r < th, c < tw} t[r tw + c] * e[r e_stride + x + c]   (mod 2^32)
// e must cover th rows of nx + tw - 1 pixels. Exact below 2^32, which every
// template of <= 256 x 256 pixels is (255 x 255 per product).
void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept;

// NCC dot product of a tw x th template t (rows packed, tw apart) with one
// window of an 8-bit image (the detector's refinement, one position):
//   sum_{r < th, c < tw} t[r tw + c] * e[r e_stride + c]   (mod 2^32)
// Reads e[r e_stride + c] for c < tw only. Exact below 2^32 (templates of
// <= 256 x 256 pixels).
std::uint32_t ncc_dot(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t, int tw,
                      int th) noexcept;

// The coarse search on a pair image (the detector's exhaustive NCC): p holds
// an 8-bit image e as pixel pairs, p[x] = e[x] | e[x + 1] << 16 (pair_row_u8),
// and acc[x] is ncc_dot_row's sum for the same template and windows (mod
// 2^32): sum_{r < th, c < tw} t[r tw + c] * e[r stride + x + c]. p must cover
// th rows (p_stride elements apart) of nx + tw - 1 pairs; the pair of a row's
// last pixel is read with its upper half times 0. One 32-bit multiply-add per
// two template pixels and four or eight positions; x86-64 runs it with AVX2
// where the CPU has it (kernels::avx2()), else SSE2.
void ncc_dot_row_pairs(std::uint32_t* acc, const std::uint32_t* p, std::ptrdiff_t p_stride,
                       const std::uint8_t* t, int tw, int th, int nx) noexcept;

// Pixel pairs of one 8-bit row for ncc_dot_row_pairs: p[x] = e[x] | e[x + 1]
// << 16 for x in [0, w - 1), p[w - 1] = e[w - 1]. 1 <= w.
void pair_row_u8(const std::uint8_t* e, std::uint32_t* p, int w) noexcept;

// NCC dot product and window sums of one window (the detector's refinement):
// dot as ncc_dot, sum = sum e, sum_sq = sum e^2 over the tw x th window, each
// mod 2^32 (exact for windows of <= 256 x 256 pixels). AVX2 (where the CPU
// has it) for windows of >= 16 columns.
struct NccWindow {
  std::uint32_t dot = 0;
  std::uint32_t sum = 0;
  std::uint32_t sum_sq = 0;
};
NccWindow ncc_dot_sums(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t,
                       int tw, int th) noexcept;

// Window sums of one row of positions from a wrapping 32-bit integral image
// (the detector's box sums): out[x] = bot[x + w] - bot[x] - top[x + w] + top[x]
// (mod 2^32) for x in [0, nx); top and bot are the integral's rows y and y + h,
// read over [0, nx + w].
void box_row_u32(const std::uint32_t* top, const std::uint32_t* bot, int w, std::uint32_t* out,
                 int nx) noexcept;

// Zero-mean NCC scores of one row of positions (the detector's coarse
// search), for x in [0, nx), n pixels per window:
//   var_i = n s2[x] - s1[x]^2,  num = n acc[x] - sum_t s1[x]      (integers)
//   out[x] = var_i >= min_var && var_t >= min_var
//            ? float(v > 1 ? 1 : (v < -1 ? -1 : v)), v = num / sqrt(var_i var_t)
//            : 0                                                   (in double)
// The reference forms var_i and num in int64 and converts them; the SIMD
// path forms them in double, which is exact (so bit-exact) when every integer
// is below 2^53: required here, as for sums of 8-bit windows of n <= 65536
// pixels (s1, sum_t <= 255 n; s2, acc <= 65025 n).
//
// With `above` >= 0 the caller needs only the scores above it (a full
// candidate list that keeps a position only if it beats `above`): the SIMD
// paths may then write kNotAbove instead of a score they prove <= above,
// without its root and division, and write every other score exactly. The
// proof: such a position has num <= 0, or num^2 <= above^2 var_i var_t (1 -
// 1e-9) as computed, whose six roundings (< 7e-16 relative) leave the real
// ratio below above (1 - 4e-10); the score's own three roundings (< 4e-16)
// keep it below `above`, and float rounding is monotone. The scalar reference
// writes every score exactly (also a valid answer). x86-64: the bound runs
// with AVX2 where the CPU has it (windows of <= 33025 pixels).
inline constexpr float kNotAbove = -2.0F;
struct NccScore {
  std::int64_t n = 1;
  std::int64_t sum_t = 0;
  double var_t = 0.0;    // n sum T^2 - sum_t^2
  double min_var = 0.0;  // a flat window or template below this scores 0
  float above = -1.0F;   // < 0 (or NaN): every score exactly
};
void ncc_score_row(const std::uint32_t* acc, const std::uint32_t* s1, const std::uint32_t* s2,
                   const NccScore& k, float* out, int nx) noexcept;

// x86-64: whether the AVX2 paths run (the CPU has AVX2, checked once), and
// for tests: use_avx2(false) runs the SSE2 paths, use_avx2(true) the AVX2
// ones again where the CPU has them. Returns avx2(). Elsewhere always false.
bool avx2() noexcept;
bool use_avx2(bool on) noexcept;

// One row of the integral images of E and E^2 (the detector's window sums),
// wrapping mod 2^32: for x in [0, w),
//   s[x + 1] = sp[x + 1] + sum_{i <= x} e[i],  q[x + 1] = qp[x + 1] + sum_{i <= x} e[i]^2;
// sp, qp: the row above (s[0], q[0] are not written). 1 <= w.
void integral_row(const std::uint8_t* e, const std::uint32_t* sp, const std::uint32_t* qp,
                  std::uint32_t* s, std::uint32_t* q, int w) noexcept;

// Horizontal 3-tap box sum of one 8-bit row, columns clamped at 0 and w - 1:
// d[x] = s[max(x - 1, 0)] + s[x] + s[min(x + 1, w - 1)] for x in [0, w).
// 1 <= w.
void box3_row_u8(const std::uint8_t* s, std::uint16_t* d, int w) noexcept;

// Vertical 3-tap box mean of three such sum rows (a, b, c: above, at, below,
// already clamped), rounded: d[x] = (a[x] + b[x] + c[x] + 4) / 9 for x in
// [0, w); every input <= 765 (three 8-bit pixels).
void box3_mean_rows(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                    std::uint8_t* d, int w) noexcept;

// Dark pixels of one 8-bit row (the detector's segmentation): for x in
// [0, n), d[x] = 1 if g[x] < threshold and (m is null or m[x] == 0), else 0.
// Any int threshold (<= 0: none dark, > 255: every pixel not masked).
void dark_flags_row(const std::uint8_t* g, const std::uint8_t* m, int threshold, std::uint8_t* d,
                    int n) noexcept;

// Pixels of one 8-bit row in a grey band (the detector's threshold ladder):
// the number of x in [0, n) with lo <= g[x] < hi and (m null or m[x] == 0).
// Any ints lo, hi.
int band_count_row(const std::uint8_t* g, const std::uint8_t* m, int lo, int hi, int n) noexcept;

// Contour flags of one row of a label image (the detector's region shape
// test): for x in [0, n), f[x] = 0 if row[x] != label; else bit k (k = 0..3:
// the neighbour at x + 1, x - 1, below, above) is set if that neighbour is
// not a probe pixel and its label differs, and bit 4 + k if it is a probe
// pixel (mask byte != 0). up, row, dn: rows y - 1, y, y + 1 from column x = 0,
// read at [-1, n] (row) and [0, n) (up, dn); mup, mrow, mdn: the mask's same
// rows, read over the same ranges, or all null (no probe pixels).
void contour_flags_row(const std::uint16_t* up, const std::uint16_t* row, const std::uint16_t* dn,
                       const std::uint8_t* mup, const std::uint8_t* mrow, const std::uint8_t* mdn,
                       std::uint16_t label, std::uint8_t* f, int n) noexcept;

// ICIA warp (the tracker's inner loop, paper 4.2): for i in [0, n), the point
// (s xs[i] + rx, s ys[i] + ry) sampled bilinearly in the float image (pixel
// centres; w, h >= 2). used[i] = 1 and out[i] = the sample if the point is in
// [0, w-1] x [0, h-1] (NaN is outside), else 0 and 0. Returns the used count.
// Bit-exact with the reference on both paths: the same float operations in
// the same order, and this file is compiled with -ffp-contract=off so that
// neither path fuses a multiply-add.
int warp_bilinear(const float* base, std::ptrdiff_t stride_px, int w, int h, const float* xs,
                  const float* ys, int n, float s, float rx, float ry, float* out,
                  std::uint8_t* used) noexcept;

// ICIA residual and Gauss-Newton sums over the used pixels (used[i] != 0):
// e = a v[i] + c - t[i], me = m[i] e;
//   abs_sum += |e|, r = (me gs, me gx, me gy), h = m (gs gs, gs gx, gs gy,
//   gx gx, gx gy, gy gy), the gs terms only if full, h only if with_h.
// Per-pixel products in float as in the reference. The reference sums them
// in double one by one; the SIMD path sums blocks of 16 products per lane in
// float and then adds the block in double, so each sum differs from the
// reference by at most ~16 x 2^-24 of the sum of its terms' magnitudes
// (tested: 2e-6 x that).
struct IciaSums {
  double abs_sum = 0.0;
  double r[3] = {0.0, 0.0, 0.0};
  double h[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
};
IciaSums icia_sums(const float* v, const std::uint8_t* used, const float* t, const float* m,
                   const float* gx, const float* gy, const float* gs, int n, float a, float c,
                   bool full, bool with_h) noexcept;

// ICIA illumination (gain-bias) sums over the used pixels, in double:
// sw = sum m, st = sum m t, si = sum m v, sii = sum m v v, sti = sum m t v.
// The terms are the reference's, in double; the SIMD path adds them in two
// double lanes (another order), tested within 1e-12 of the terms' magnitude.
struct PhotometricSums {
  double sw = 0.0;
  double st = 0.0;
  double si = 0.0;
  double sii = 0.0;
  double sti = 0.0;
};
PhotometricSums photometric_sums(const float* v, const std::uint8_t* used, const float* t,
                                 const float* m, int n) noexcept;

namespace scalar {
void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept;
void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept;
void block_mean_row_u8(const std::uint8_t* src, std::ptrdiff_t stride, int log2_factor, float* d,
                       int dw) noexcept;
void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept;
std::uint32_t ncc_dot(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t, int tw,
                      int th) noexcept;
void ncc_dot_row_pairs(std::uint32_t* acc, const std::uint32_t* p, std::ptrdiff_t p_stride,
                       const std::uint8_t* t, int tw, int th, int nx) noexcept;
void pair_row_u8(const std::uint8_t* e, std::uint32_t* p, int w) noexcept;
NccWindow ncc_dot_sums(const std::uint8_t* e, std::ptrdiff_t e_stride, const std::uint8_t* t,
                       int tw, int th) noexcept;
void box_row_u32(const std::uint32_t* top, const std::uint32_t* bot, int w, std::uint32_t* out,
                 int nx) noexcept;
void ncc_score_row(const std::uint32_t* acc, const std::uint32_t* s1, const std::uint32_t* s2,
                   const NccScore& k, float* out, int nx) noexcept;
void integral_row(const std::uint8_t* e, const std::uint32_t* sp, const std::uint32_t* qp,
                  std::uint32_t* s, std::uint32_t* q, int w) noexcept;
void box3_row_u8(const std::uint8_t* s, std::uint16_t* d, int w) noexcept;
void box3_mean_rows(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                    std::uint8_t* d, int w) noexcept;
void dark_flags_row(const std::uint8_t* g, const std::uint8_t* m, int threshold, std::uint8_t* d,
                    int n) noexcept;
int band_count_row(const std::uint8_t* g, const std::uint8_t* m, int lo, int hi, int n) noexcept;
void contour_flags_row(const std::uint16_t* up, const std::uint16_t* row, const std::uint16_t* dn,
                       const std::uint8_t* mup, const std::uint8_t* mrow, const std::uint8_t* mdn,
                       std::uint16_t label, std::uint8_t* f, int n) noexcept;
int warp_bilinear(const float* base, std::ptrdiff_t stride_px, int w, int h, const float* xs,
                  const float* ys, int n, float s, float rx, float ry, float* out,
                  std::uint8_t* used) noexcept;
IciaSums icia_sums(const float* v, const std::uint8_t* used, const float* t, const float* m,
                   const float* gx, const float* gy, const float* gs, int n, float a, float c,
                   bool full, bool with_h) noexcept;
PhotometricSums photometric_sums(const float* v, const std::uint8_t* used, const float* t,
                                 const float* m, int n) noexcept;
}  // namespace scalar

}  // namespace aarvis::imaging::kernels
