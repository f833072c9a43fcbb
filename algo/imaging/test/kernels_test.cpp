// The SIMD kernels (kernels.hpp) against their scalar references: bit-exact
// on random rows of every width 1..67 (every vector tail), on wide rows and on
// whole random images of odd and even sizes. Inputs sit at the end of their
// buffers, so a SIMD read past the stated range is an ASan error, and the
// outputs carry a sentinel past the range, so a write past it fails here.
#include <CppUTest/TestHarness.h>

#include <cstdint>
#include <cstdio>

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
