// The SIMD kernels (kernels.hpp) against their scalar references: bit-exact
// on random rows of every width 1..67 (every vector tail), on wide rows and on
// whole random images of odd and even sizes. Inputs sit at the end of their
// buffers, so a SIMD read past the stated range is an ASan error, and the
// outputs carry a sentinel past the range, so a write past it fails here.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <utility>

#include "aarvis/imaging/downsample.hpp"
#include "aarvis/imaging/image.hpp"
#include "aarvis/imaging/kernels.hpp"
#include "aarvis/imaging/sobel.hpp"
#include "alloc_guard.hpp"

namespace k = aarvis::imaging::kernels;
using aarvis::imaging::FixedImage;
using aarvis::imaging::kMaxFrameWidth;

namespace {
constexpr int kRow = 2 * kMaxFrameWidth;
std::uint8_t g_a[kRow];
std::uint8_t g_b[kRow];
std::uint8_t g_c[kRow];
std::uint8_t g_out[kRow + 16];
std::uint8_t g_ref[kRow + 16];
std::int16_t g_s1[kMaxFrameWidth + 2];
std::int16_t g_d1[kMaxFrameWidth + 2];
std::int16_t g_s2[kMaxFrameWidth + 2];
std::int16_t g_d2[kMaxFrameWidth + 2];

// NCC: a template of up to 256 x 256 and image rows of up to 320 + 255.
constexpr int kTpl = 256;
constexpr int kEStride = 320 + kTpl;
std::uint8_t g_t[kTpl * kTpl];
std::uint8_t g_e[kTpl * kEStride];
std::uint32_t g_acc[320 + 8];
std::uint32_t g_acc_ref[320 + 8];

std::uint32_t g_seed = 1;
std::uint8_t next_byte() {
  g_seed = g_seed * 1664525U + 1013904223U;
  return static_cast<std::uint8_t>(g_seed >> 24);
}
// Random bytes with runs of 0 and 255 (zero template pixels are skipped,
// 255 saturates Sobel and maximises the sums).
std::uint8_t next_pixel() {
  const std::uint8_t v = next_byte();
  const std::uint8_t sel = next_byte();
  if (sel < 40) return 0;
  if (sel > 215) return 255;
  return v;
}
// The last n bytes of a row buffer, filled at random.
std::uint8_t* tail_row(std::uint8_t* buf, int n) {
  std::uint8_t* p = buf + kRow - n;
  for (int i = 0; i < n; ++i) p[i] = next_pixel();
  return p;
}

void check_sobel_row(int w) {
  const std::uint8_t* a = tail_row(g_a, w);
  const std::uint8_t* b = tail_row(g_b, w);
  const std::uint8_t* c = tail_row(g_c, w);
  for (int i = 0; i < w + 16; ++i) g_out[i] = g_ref[i] = 0xA5;
  k::scalar::sobel_row(a, b, c, g_ref, w, g_s1, g_d1);
  k::sobel_row(a, b, c, g_out, w, g_s2, g_d2);
  for (int x = 0; x < w + 16; ++x) {
    if (g_out[x] != g_ref[x]) {
      std::printf("sobel_row w=%d x=%d: %d != %d\n", w, x, g_out[x], g_ref[x]);
      FAIL("sobel_row differs from the scalar reference");
    }
  }
}

void check_downsample_row(int dw) {
  const std::uint8_t* a = tail_row(g_a, 2 * dw);
  const std::uint8_t* b = tail_row(g_b, 2 * dw);
  for (int i = 0; i < dw + 16; ++i) g_out[i] = g_ref[i] = 0xA5;
  k::scalar::downsample2_row_u8(a, b, g_ref, dw);
  k::downsample2_row_u8(a, b, g_out, dw);
  for (int x = 0; x < dw + 16; ++x) {
    if (g_out[x] != g_ref[x]) {
      std::printf("downsample2_row_u8 dw=%d x=%d: %d != %d\n", dw, x, g_out[x], g_ref[x]);
      FAIL("downsample2_row_u8 differs from the scalar reference");
    }
  }
}

// Fills a tw x th template and th image rows of nx + tw - 1 pixels (the last
// row ending at the end of g_e), then compares both paths.
void check_ncc(int tw, int th, int nx, bool all_max) {
  for (int i = 0; i < tw * th; ++i) g_t[i] = all_max ? 255 : next_pixel();
  const int row = nx + tw - 1;
  std::uint8_t* e = g_e + (kTpl * kEStride - (static_cast<std::ptrdiff_t>(th - 1) * kEStride + row));
  for (int r = 0; r < th; ++r)
    for (int x = 0; x < row; ++x) e[r * kEStride + x] = all_max ? 255 : next_pixel();
  for (int i = 0; i < nx + 8; ++i) g_acc[i] = g_acc_ref[i] = 0xDEADBEEFU;
  k::scalar::ncc_dot_row(g_acc_ref, e, kEStride, g_t, tw, th, nx);
  k::ncc_dot_row(g_acc, e, kEStride, g_t, tw, th, nx);
  for (int x = 0; x < nx + 8; ++x) {
    if (g_acc[x] != g_acc_ref[x]) {
      std::printf("ncc_dot_row tw=%d th=%d nx=%d x=%d: %u != %u\n", tw, th, nx, x, g_acc[x],
                  g_acc_ref[x]);
      FAIL("ncc_dot_row differs from the scalar reference");
    }
  }
}
}  // namespace

TEST_GROUP(Kernels){};

TEST(Kernels, TheSimdPathIsCompiledIn) {
  std::printf("\nkernels path: %s\n", k::path_name(k::kPath));
#if defined(__x86_64__)
  CHECK(k::kPath == k::Path::kSse2);
#elif defined(__aarch64__)
  CHECK(k::kPath == k::Path::kNeon);
#endif
}

TEST(Kernels, SobelRowIsBitExactForEveryWidth) {
  g_seed = 7;
  for (int w = 1; w <= 67; ++w)
    for (int rep = 0; rep < 4; ++rep) check_sobel_row(w);
  check_sobel_row(640);
  check_sobel_row(kMaxFrameWidth - 1);
  check_sobel_row(kMaxFrameWidth);
}

TEST(Kernels, SobelImageIsBitExactOnOddAndEvenSizes) {
  static FixedImage<std::uint8_t, 97, 61> src;
  static FixedImage<std::uint8_t, 97, 61> out;
  static std::uint8_t row[97];
  const int sizes[][2] = {{1, 1}, {2, 3}, {8, 8}, {9, 5}, {16, 2}, {17, 17}, {64, 48}, {97, 61}};
  g_seed = 11;
  for (const auto& s : sizes) {
    CHECK(src.resize(s[0], s[1]));
    CHECK(out.resize(s[0], s[1]));
    for (int y = 0; y < s[1]; ++y)
      for (int x = 0; x < s[0]; ++x) src.view().at(x, y) = next_pixel();
    aarvis::test::AllocGuard guard;
    CHECK(aarvis::imaging::sobel_magnitude(src.view(), out.view()));
    LONGS_EQUAL(0, guard.allocations());
    const int h = s[1];
    for (int y = 0; y < h; ++y) {
      k::scalar::sobel_row(src.view().row(y > 0 ? y - 1 : 0), src.view().row(y),
                           src.view().row(y + 1 < h ? y + 1 : h - 1), row, s[0], g_s1, g_d1);
      for (int x = 0; x < s[0]; ++x) LONGS_EQUAL(row[x], out.view().at(x, y));
    }
  }
}

TEST(Kernels, DownsampleRowIsBitExactForEveryWidth) {
  g_seed = 13;
  for (int dw = 1; dw <= 67; ++dw)
    for (int rep = 0; rep < 4; ++rep) check_downsample_row(dw);
  check_downsample_row(320);
  check_downsample_row(kMaxFrameWidth);
}

TEST(Kernels, DownsampleImageIsBitExactOnOddAndEvenSizes) {
  static FixedImage<std::uint8_t, 99, 63> src;
  static FixedImage<std::uint8_t, 49, 31> out;
  static std::uint8_t row[49];
  const int sizes[][2] = {{2, 2}, {3, 3}, {16, 4}, {17, 9}, {33, 20}, {98, 62}, {99, 63}};
  g_seed = 17;
  for (const auto& s : sizes) {
    CHECK(src.resize(s[0], s[1]));
    CHECK(out.resize(s[0] / 2, s[1] / 2));
    for (int y = 0; y < s[1]; ++y)
      for (int x = 0; x < s[0]; ++x) src.view().at(x, y) = next_pixel();
    CHECK(aarvis::imaging::downsample_by_2(src.view(), out.view()));
    for (int y = 0; y < s[1] / 2; ++y) {
      k::scalar::downsample2_row_u8(src.view().row(2 * y), src.view().row(2 * y + 1), row,
                                    s[0] / 2);
      for (int x = 0; x < s[0] / 2; ++x) LONGS_EQUAL(row[x], out.view().at(x, y));
    }
  }
}

TEST(Kernels, NccDotRowIsBitExactForEveryWidthAndTemplateShape) {
  g_seed = 19;
  const int shapes[][2] = {{1, 1}, {2, 1}, {1, 3}, {3, 3}, {5, 4}, {6, 6}, {7, 9}, {8, 8}, {12, 10}};
  for (const auto& s : shapes)
    for (int nx = 1; nx <= 67; ++nx) check_ncc(s[0], s[1], nx, false);
  check_ncc(13, 11, 307, false);  // a coarse template across a 320 px row
}

TEST(Kernels, NccDotRowIsExactUpToTheLargestTemplate) {
  // 256 x 256 pixels of 255 against 255: 4 261 478 400, above 2^31.
  check_ncc(kTpl, kTpl, 9, true);
  CHECK_EQUAL(4261478400U, g_acc[0]);
  CHECK_EQUAL(4261478400U, g_acc[8]);
  g_seed = 23;
  check_ncc(kTpl, kTpl, 11, false);
}

// ---------------------------------------------------------------- detector kernels
namespace {
// One NCC window: a tw x th template against th rows of tw pixels, the last
// row ending at the end of g_e (a read past c < tw is an ASan error).
std::uint32_t check_ncc_dot(int tw, int th, bool all_max) {
  for (int i = 0; i < tw * th; ++i) g_t[i] = all_max ? 255 : next_pixel();
  std::uint8_t* e = g_e + (kTpl * kEStride - (static_cast<std::ptrdiff_t>(th - 1) * kEStride + tw));
  for (int r = 0; r < th; ++r)
    for (int x = 0; x < tw; ++x) e[r * kEStride + x] = all_max ? 255 : next_pixel();
  const std::uint32_t ref = k::scalar::ncc_dot(e, kEStride, g_t, tw, th);
  const std::uint32_t got = k::ncc_dot(e, kEStride, g_t, tw, th);
  if (got != ref) {
    std::printf("ncc_dot tw=%d th=%d: %u != %u\n", tw, th, got, ref);
    FAIL("ncc_dot differs from the scalar reference");
  }
  return got;
}

std::uint16_t g_h1[kRow + 16];
std::uint16_t g_h2[kRow + 16];
void check_box3_row(int w) {
  const std::uint8_t* a = tail_row(g_a, w);
  for (int i = 0; i < w + 16; ++i) g_h1[i] = g_h2[i] = 0xA5A5;
  k::scalar::box3_row_u8(a, g_h1, w);
  k::box3_row_u8(a, g_h2, w);
  for (int x = 0; x < w + 16; ++x) {
    if (g_h1[x] != g_h2[x]) {
      std::printf("box3_row_u8 w=%d x=%d: %d != %d\n", w, x, g_h2[x], g_h1[x]);
      FAIL("box3_row_u8 differs from the scalar reference");
    }
  }
}

// Three sum rows (each <= 765) at the ends of their buffers.
std::uint16_t g_sa[kRow], g_sb[kRow], g_sc[kRow];
std::uint16_t* tail_sums(std::uint16_t* buf, int n) {
  std::uint16_t* p = buf + kRow - n;
  for (int i = 0; i < n; ++i) {
    const std::uint8_t sel = next_byte();
    p[i] = sel < 40 ? 0 : (sel > 215 ? 765 : static_cast<std::uint16_t>(next_byte() * 3));
  }
  return p;
}
void check_box3_mean(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* c,
                     int w) {
  for (int i = 0; i < w + 16; ++i) g_out[i] = g_ref[i] = 0xA5;
  k::scalar::box3_mean_rows(a, b, c, g_ref, w);
  k::box3_mean_rows(a, b, c, g_out, w);
  for (int x = 0; x < w + 16; ++x) {
    if (g_out[x] != g_ref[x]) {
      std::printf("box3_mean_rows w=%d x=%d: %d != %d\n", w, x, g_out[x], g_ref[x]);
      FAIL("box3_mean_rows differs from the scalar reference");
    }
  }
}

// Label rows y - 1, y, y + 1 of n pixels (row also at -1 and n) drawn from
// {0, L, L + 1} with runs of L, and mask rows with a few probe pixels; row
// and mask rows end at the ends of their buffers.
constexpr std::uint16_t kLab = 300;
std::uint16_t g_lu[kRow], g_lr[kRow], g_ld[kRow];
std::uint8_t g_mu[kRow], g_mr[kRow], g_md[kRow];
std::uint16_t next_label() {
  const std::uint8_t sel = next_byte();
  return sel < 150 ? kLab : (sel < 200 ? 0 : kLab + 1);
}
void check_contour_flags(int n, bool with_mask) {
  std::uint16_t* up = g_lu + kRow - n;
  std::uint16_t* row = g_lr + kRow - n - 1;  // row[-1 .. n]
  std::uint16_t* dn = g_ld + kRow - n;
  std::uint8_t* mu = g_mu + kRow - n;
  std::uint8_t* mr = g_mr + kRow - n - 1;
  std::uint8_t* md = g_md + kRow - n;
  for (int i = -1; i <= n; ++i) {
    row[i] = next_label();
    mr[i] = next_byte() < 24 ? 255 : 0;
  }
  for (int i = 0; i < n; ++i) {
    up[i] = next_label();
    dn[i] = next_label();
    mu[i] = next_byte() < 24 ? 1 : 0;
    md[i] = next_byte() < 24 ? 255 : 0;
  }
  const std::uint8_t* pu = with_mask ? mu : nullptr;
  const std::uint8_t* pr = with_mask ? mr : nullptr;
  const std::uint8_t* pd = with_mask ? md : nullptr;
  for (int i = 0; i < n + 16; ++i) g_out[i] = g_ref[i] = 0xA5;
  k::scalar::contour_flags_row(up, row, dn, pu, pr, pd, kLab, g_ref, n);
  k::contour_flags_row(up, row, dn, pu, pr, pd, kLab, g_out, n);
  for (int x = 0; x < n + 16; ++x) {
    if (g_out[x] != g_ref[x]) {
      std::printf("contour_flags_row n=%d mask=%d x=%d: %d != %d\n", n, with_mask ? 1 : 0, x,
                  g_out[x], g_ref[x]);
      FAIL("contour_flags_row differs from the scalar reference");
    }
  }
}

void check_dark_flags(int n, int threshold, bool with_mask) {
  const std::uint8_t* g = tail_row(g_a, n);
  const std::uint8_t* m = with_mask ? tail_row(g_b, n) : nullptr;
  for (int i = 0; i < n + 16; ++i) g_out[i] = g_ref[i] = 0xA5;
  k::scalar::dark_flags_row(g, m, threshold, g_ref, n);
  k::dark_flags_row(g, m, threshold, g_out, n);
  for (int x = 0; x < n + 16; ++x) {
    if (g_out[x] != g_ref[x]) {
      std::printf("dark_flags_row n=%d t=%d mask=%d x=%d: %d != %d\n", n, threshold,
                  with_mask ? 1 : 0, x, g_out[x], g_ref[x]);
      FAIL("dark_flags_row differs from the scalar reference");
    }
  }
}

// The integral rows: e at the end of its buffer, the row above (sp, qp)
// random 32-bit values (the sums wrap), outputs with sentinels past w.
std::uint32_t g_sp[kRow + 1], g_qp[kRow + 1];
std::uint32_t g_i1[kRow + 16], g_q1[kRow + 16], g_i2[kRow + 16], g_q2[kRow + 16];
std::uint32_t next_u32() {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = (v << 8) | next_byte();
  return v;
}
void check_integral_row(int w, bool all_max) {
  const std::uint8_t* e = tail_row(g_a, w);
  if (all_max) std::memset(g_a + kRow - w, 255, static_cast<std::size_t>(w));
  const std::uint32_t* sp = g_sp + kRow - w;  // sp[0 .. w]
  const std::uint32_t* qp = g_qp + kRow - w;
  for (int i = 0; i <= kRow; ++i) g_sp[i] = g_qp[i] = next_u32();
  for (int i = 0; i < w + 16; ++i) g_i1[i] = g_q1[i] = g_i2[i] = g_q2[i] = 0xDEADBEEFU;
  k::scalar::integral_row(e, sp, qp, g_i1, g_q1, w);
  k::integral_row(e, sp, qp, g_i2, g_q2, w);
  for (int x = 0; x < w + 16; ++x) {
    if (g_i1[x] != g_i2[x] || g_q1[x] != g_q2[x]) {
      std::printf("integral_row w=%d x=%d: %u %u != %u %u\n", w, x, g_i2[x], g_q2[x], g_i1[x],
                  g_q1[x]);
      FAIL("integral_row differs from the scalar reference");
    }
  }
}

void check_band_count(int n, int lo, int hi, bool with_mask) {
  const std::uint8_t* g = tail_row(g_a, n);
  const std::uint8_t* m = with_mask ? tail_row(g_b, n) : nullptr;
  const int ref = k::scalar::band_count_row(g, m, lo, hi, n);
  const int got = k::band_count_row(g, m, lo, hi, n);
  if (got != ref) {
    std::printf("band_count_row n=%d [%d, %d) mask=%d: %d != %d\n", n, lo, hi, with_mask ? 1 : 0,
                got, ref);
    FAIL("band_count_row differs from the scalar reference");
  }
}
}  // namespace

TEST(Kernels, IntegralRowIsBitExactForEveryWidth) {
  g_seed = 59;
  for (int w = 1; w <= 67; ++w)
    for (int rep = 0; rep < 4; ++rep) check_integral_row(w, false);
  check_integral_row(320, true);  // 320 x 255^2 per row: the square sums wrap with the row above
  check_integral_row(kMaxFrameWidth, false);
}

TEST(Kernels, IntegralRowAddsTheRowPrefixToTheRowAbove) {
  const std::uint8_t e[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  const std::uint32_t sp[10] = {0, 10, 10, 10, 10, 10, 10, 10, 10, 0xFFFFFFFFU};
  const std::uint32_t qp[10] = {};
  std::uint32_t s[10] = {};
  std::uint32_t q[10] = {};
  k::integral_row(e, sp, qp, s, q, 9);
  CHECK_EQUAL(11U, s[1]);
  CHECK_EQUAL(46U, s[8]);   // 10 + 36
  CHECK_EQUAL(44U, s[9]);   // 0xFFFFFFFF + 45, wrapped
  CHECK_EQUAL(285U, q[9]);  // 1 + 4 + ... + 81
}

TEST(Kernels, BandCountRowIsExactForEveryWidthAndBand) {
  g_seed = 53;
  for (int n = 1; n <= 67; ++n) {
    for (const auto& b : {std::pair<int, int>{38, 60}, {0, 1}, {0, 255}, {1, 256}, {254, 256}}) {
      check_band_count(n, b.first, b.second, false);
      check_band_count(n, b.first, b.second, true);
    }
  }
  for (int lo = -2; lo <= 258; lo += 13)
    for (int hi = lo - 1; hi <= 260; hi += 17) check_band_count(320, lo, hi, true);
  check_band_count(kMaxFrameWidth, 0, 256, false);
}

TEST(Kernels, BandCountRowCountsTheBandOnly) {
  std::uint8_t g[32];
  std::uint8_t m[32] = {};
  for (int i = 0; i < 32; ++i) g[i] = static_cast<std::uint8_t>(30 + i);  // 30 .. 61
  LONGS_EQUAL(22, k::band_count_row(g, nullptr, 38, 60, 32));               // 38 .. 59
  m[10] = 1;                                                                // 40: a probe pixel
  LONGS_EQUAL(21, k::band_count_row(g, m, 38, 60, 32));
  LONGS_EQUAL(0, k::band_count_row(g, nullptr, 62, 255, 32));
}

TEST(Kernels, DarkFlagsRowIsBitExactForEveryWidthAndThreshold) {
  g_seed = 47;
  for (int n = 1; n <= 67; ++n) {
    for (const int t : {60, 38, 1, 255}) {
      check_dark_flags(n, t, false);
      check_dark_flags(n, t, true);
    }
  }
  for (int t = -1; t <= 257; ++t) check_dark_flags(320, t, true);
}

TEST(Kernels, DarkFlagsRowComparesUnsignedAndHonoursTheMask) {
  const std::uint8_t g[16] = {0, 59, 60, 61, 128, 200, 255, 10, 0, 59, 60, 61, 128, 200, 255, 10};
  const std::uint8_t m[16] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 255};
  std::uint8_t d[16] = {};
  k::dark_flags_row(g, m, 60, d, 16);
  const std::uint8_t want[16] = {1, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0};
  for (int i = 0; i < 16; ++i) LONGS_EQUAL(want[i], d[i]);
  k::dark_flags_row(g, nullptr, 256, d, 16);
  for (int i = 0; i < 16; ++i) LONGS_EQUAL(1, d[i]);
}


TEST(Kernels, NccDotIsBitExactForEveryTemplateShape) {
  g_seed = 29;
  for (int tw = 1; tw <= 67; ++tw)
    for (const int th : {1, 2, 5, 17}) (void)check_ncc_dot(tw, th, false);
  (void)check_ncc_dot(64, 64, false);  // the largest final level (final_max_side)
  (void)check_ncc_dot(kTpl - 1, 7, false);
}

TEST(Kernels, NccDotIsExactUpToTheLargestTemplate) {
  // 256 x 256 pixels of 255 against 255: 4 261 478 400, above 2^31.
  CHECK_EQUAL(4261478400U, check_ncc_dot(kTpl, kTpl, true));
  g_seed = 31;
  (void)check_ncc_dot(kTpl, kTpl, false);
}

TEST(Kernels, Box3RowIsBitExactForEveryWidth) {
  g_seed = 37;
  for (int w = 1; w <= 67; ++w)
    for (int rep = 0; rep < 4; ++rep) check_box3_row(w);
  check_box3_row(320);
  check_box3_row(kMaxFrameWidth);
}

TEST(Kernels, Box3MeanRowsIsBitExactForEveryWidth) {
  g_seed = 41;
  for (int w = 1; w <= 67; ++w) {
    for (int rep = 0; rep < 4; ++rep)
      check_box3_mean(tail_sums(g_sa, w), tail_sums(g_sb, w), tail_sums(g_sc, w), w);
  }
  check_box3_mean(tail_sums(g_sa, 320), tail_sums(g_sb, 320), tail_sums(g_sc, 320), 320);
}

TEST(Kernels, Box3MeanRowsIsBitExactForEverySum) {
  // Every sum 0 .. 3 x 765 (the division by 9 is a multiply-high on the
  // SIMD paths): a = b = c = v / 3 plus the remainder on a.
  constexpr int kSums = 3 * 765 + 1;
  std::uint16_t* a = g_sa + kRow - kSums;
  std::uint16_t* b = g_sb + kRow - kSums;
  std::uint16_t* c = g_sc + kRow - kSums;
  for (int v = 0; v < kSums; ++v) {
    b[v] = c[v] = static_cast<std::uint16_t>(v / 3);
    a[v] = static_cast<std::uint16_t>(v - 2 * (v / 3));
  }
  check_box3_mean(a, b, c, kSums);
  LONGS_EQUAL(255, g_out[kSums - 1]);  // (2295 + 4) / 9
  LONGS_EQUAL(0, g_out[4]);             // (4 + 4) / 9
  LONGS_EQUAL(1, g_out[5]);             // (5 + 4) / 9
}

TEST(Kernels, ContourFlagsRowIsBitExactWithAndWithoutAMask) {
  g_seed = 43;
  for (int n = 1; n <= 67; ++n) {
    for (int rep = 0; rep < 4; ++rep) {
      check_contour_flags(n, false);
      check_contour_flags(n, true);
    }
  }
  check_contour_flags(320, true);
}

TEST(Kernels, ContourFlagsRowMarksFreeAndOccludedNeighbours) {
  // One region pixel at x = 1: right neighbour another label (free), left a
  // probe pixel (occluded), below and above the same label (no point).
  const std::uint16_t up[3] = {0, kLab, 0};
  const std::uint16_t row[5] = {0, 0, kLab, kLab + 1, 0};  // row[-1 .. 3]
  const std::uint16_t dn[3] = {0, kLab, 0};
  const std::uint8_t mu[3] = {0, 0, 0};
  const std::uint8_t mr[5] = {0, 9, 0, 0, 0};
  const std::uint8_t md[3] = {0, 0, 0};
  std::uint8_t f[3] = {0xA5, 0xA5, 0xA5};
  k::contour_flags_row(up, row + 1, dn, mu, mr + 1, md, kLab, f, 3);
  LONGS_EQUAL(0, f[0]);
  LONGS_EQUAL(0x01 | 0x20, f[1]);
  LONGS_EQUAL(0, f[2]);
}

// ---------------------------------------------------------------- float (ICIA)
namespace {
constexpr int kMaxN = 20077;  // the tracker's template cap at level 0
float g_img[61 * 64];
float g_xs[kMaxN], g_ys[kMaxN];
float g_out1[kMaxN + 4], g_out2[kMaxN + 4];
std::uint8_t g_used1[kMaxN + 4], g_used2[kMaxN + 4];
float g_v[kMaxN], g_t2[kMaxN], g_m[kMaxN], g_gx[kMaxN], g_gy[kMaxN], g_gs[kMaxN];

float next_float(float lo, float hi) {
  g_seed = g_seed * 1664525U + 1013904223U;
  return lo + (hi - lo) * static_cast<float>(g_seed >> 8) * (1.0f / 16777216.0f);
}

void check_warp(int w, int h, int n) {
  const std::ptrdiff_t stride = 64;
  for (int i = 0; i < 61 * 64; ++i) g_img[i] = next_float(0.0f, 255.0f);
  for (int i = 0; i < n; ++i) {
    const std::uint8_t kind = next_byte();
    g_xs[i] = next_float(-0.6f * static_cast<float>(w), 0.6f * static_cast<float>(w));
    g_ys[i] = next_float(-0.6f * static_cast<float>(h), 0.6f * static_cast<float>(h));
    if (kind < 8) g_xs[i] = std::nanf("");
    if (kind > 248) g_ys[i] = static_cast<float>(h - 1) / 2.0f;  // the bottom edge exactly
    if (kind > 240 && kind <= 248) g_xs[i] = static_cast<float>(w - 1) / 2.0f;  // the right edge
  }
  // s = 2, no shift: 2 x (w-1)/2 = w-1 exactly, so the border cases are hit.
  const float s = 2.0f;
  const float rx = 0.0f;
  const float ry = 0.0f;
  for (int i = 0; i < n + 4; ++i) {
    g_out1[i] = g_out2[i] = -1.0f;
    g_used1[i] = g_used2[i] = 0xA5;
  }
  const int c1 = k::scalar::warp_bilinear(g_img, stride, w, h, g_xs, g_ys, n, s, rx, ry, g_out1,
                                          g_used1);
  const int c2 = k::warp_bilinear(g_img, stride, w, h, g_xs, g_ys, n, s, rx, ry, g_out2, g_used2);
  LONGS_EQUAL(c1, c2);
  for (int i = 0; i < n + 4; ++i) {
    if (std::memcmp(&g_out1[i], &g_out2[i], sizeof(float)) != 0 || g_used1[i] != g_used2[i]) {
      std::printf("warp_bilinear w=%d h=%d n=%d i=%d: %.9g/%d != %.9g/%d\n", w, h, n, i,
                  static_cast<double>(g_out2[i]), g_used2[i], static_cast<double>(g_out1[i]),
                  g_used1[i]);
      FAIL("warp_bilinear differs from the scalar reference");
    }
  }
}

// |a - b| <= 2e-6 x mag (the sum of the terms' magnitudes), + a denormal floor.
void check_close(double a, double b, double mag, const char* what, int n) {
  if (!(std::fabs(a - b) <= 2e-6 * mag + 1e-300)) {
    std::printf("icia_sums %s n=%d: %.17g vs %.17g (terms %.6g)\n", what, n, a, b, mag);
    FAIL("icia_sums beyond its bound");
  }
}

void check_sums(int n, bool full, bool with_h) {
  for (int i = 0; i < n; ++i) {
    g_used1[i] = next_byte() < 200 ? 1 : 0;
    g_v[i] = g_used1[i] != 0 ? next_float(0.0f, 255.0f) : 0.0f;
    g_t2[i] = next_float(0.0f, 255.0f);
    g_m[i] = next_float(0.0f, 1.0f);
    g_gx[i] = next_float(-120.0f, 120.0f);
    g_gy[i] = next_float(-120.0f, 120.0f);
    g_gs[i] = next_float(-3e4f, 3e4f);
  }
  const float a = 1.07f;
  const float c = -3.5f;
  const k::IciaSums r = k::scalar::icia_sums(g_v, g_used1, g_t2, g_m, g_gx, g_gy, g_gs, n, a, c,
                                             full, with_h);
  const k::IciaSums f = k::icia_sums(g_v, g_used1, g_t2, g_m, g_gx, g_gy, g_gs, n, a, c, full,
                                     with_h);
  double mag[10] = {};
  for (int i = 0; i < n; ++i) {
    if (g_used1[i] == 0) continue;
    const double e = std::fabs(static_cast<double>(a * g_v[i] + c - g_t2[i]));
    const double m = g_m[i];
    const double x = std::fabs(static_cast<double>(g_gx[i]));
    const double y = std::fabs(static_cast<double>(g_gy[i]));
    const double g = std::fabs(static_cast<double>(g_gs[i]));
    const double t[10] = {e, m * e * g, m * e * x, m * e * y, m * g * g,
                          m * g * x, m * g * y, m * x * x, m * x * y, m * y * y};
    for (int q = 0; q < 10; ++q) mag[q] += t[q];
  }
  check_close(f.abs_sum, r.abs_sum, mag[0], "abs_sum", n);
  for (int q = 0; q < 3; ++q) check_close(f.r[q], r.r[q], mag[1 + q], "r", n);
  for (int q = 0; q < 6; ++q) check_close(f.h[q], r.h[q], mag[4 + q], "h", n);
  if (!full) {
    CHECK(f.r[0] == 0.0 && f.h[0] == 0.0 && f.h[1] == 0.0 && f.h[2] == 0.0);
  }
  if (!with_h) {
    for (double v : f.h) CHECK(v == 0.0);
  }
}
}  // namespace

TEST(Kernels, WarpBilinearIsBitExactIncludingBordersAndNan) {
  g_seed = 29;
  const int sizes[][2] = {{2, 2}, {3, 2}, {17, 9}, {64, 61}};
  for (const auto& s : sizes) {
    for (int n = 1; n <= 67; ++n) check_warp(s[0], s[1], n);
    check_warp(s[0], s[1], 5003);
  }
}

TEST(Kernels, IciaSumsAreWithinTheirBoundOfTheReference) {
  g_seed = 31;
  for (int mode = 0; mode < 4; ++mode) {
    const bool full = (mode & 1) != 0;
    const bool with_h = (mode & 2) != 0;
    for (int n = 1; n <= 67; ++n) check_sums(n, full, with_h);
    check_sums(1189, full, with_h);
    check_sums(kMaxN, full, with_h);
  }
}

TEST(Kernels, PhotometricSumsAreWithinTheirBoundOfTheReference) {
  g_seed = 37;
  const auto check = [](int n) {
    for (int i = 0; i < n; ++i) {
      g_used1[i] = next_byte() < 200 ? 1 : 0;
      g_v[i] = next_float(0.0f, 255.0f);  // unused pixels keep a value (the probe mask)
      g_t2[i] = next_float(0.0f, 255.0f);
      g_m[i] = next_float(0.0f, 1.0f);
    }
    const k::PhotometricSums r = k::scalar::photometric_sums(g_v, g_used1, g_t2, g_m, n);
    const k::PhotometricSums f = k::photometric_sums(g_v, g_used1, g_t2, g_m, n);
    // Every term is >= 0 here, so each sum is its own magnitude.
    const double got[5] = {f.sw, f.st, f.si, f.sii, f.sti};
    const double ref[5] = {r.sw, r.st, r.si, r.sii, r.sti};
    for (int q = 0; q < 5; ++q) {
      if (!(std::fabs(got[q] - ref[q]) <= 1e-12 * ref[q] + 1e-300)) {
        std::printf("photometric_sums n=%d q=%d: %.17g vs %.17g\n", n, q, got[q], ref[q]);
        FAIL("photometric_sums beyond its bound");
      }
    }
  };
  for (int n = 1; n <= 67; ++n) check(n);
  check(kMaxN);
}

TEST(Kernels, BlockMeanRowIsBitExactForEveryWidthAndFactor) {
  g_seed = 41;
  static std::uint8_t src[8 * 1024];
  constexpr std::ptrdiff_t kStride = 1024;
  for (int k2 = 0; k2 <= 3; ++k2) {
    const int f = 1 << k2;
    for (int dw = 1; dw <= 67 + 250 * (k2 == 0 ? 1 : 0); ++dw) {
      // The f rows end at the end of src (an over-read is an ASan error).
      std::uint8_t* s0 = src + (8 * 1024 - ((f - 1) * kStride + f * dw));
      for (int r = 0; r < f; ++r)
        for (int x = 0; x < f * dw; ++x) s0[r * kStride + x] = next_pixel();
      float ref[320 + 8];
      float got[320 + 8];
      for (int i = 0; i < dw + 8; ++i) ref[i] = got[i] = -1.0f;
      k::scalar::block_mean_row_u8(s0, kStride, k2, ref, dw);
      k::block_mean_row_u8(s0, kStride, k2, got, dw);
      for (int i = 0; i < dw + 8; ++i) {
        if (std::memcmp(&ref[i], &got[i], sizeof(float)) != 0) {
          std::printf("block_mean_row_u8 k=%d dw=%d x=%d: %.9g != %.9g\n", k2, dw, i,
                      static_cast<double>(got[i]), static_cast<double>(ref[i]));
          FAIL("block_mean_row_u8 differs from the scalar reference");
        }
      }
    }
  }
}
