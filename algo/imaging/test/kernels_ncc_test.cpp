// The detector's NCC kernels (kernels_ncc.cpp) against their scalar
// references and against the kernels they replace: the pair-image dot rows
// equal ncc_dot_row on the same pixels, ncc_dot_sums equals ncc_dot plus the
// window's sums, the box row equals four integral lookups and the score row
// equals the detector's former per-position expression bit for bit. On
// x86-64 every check runs with the AVX2 paths (where the CPU has them) and
// with SSE2 only. Inputs end at the end of their buffers and outputs carry a
// sentinel past their range, so an over-read is an ASan error and an
// over-write fails here.
#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "aarvis/imaging/kernels.hpp"

namespace k = aarvis::imaging::kernels;

namespace {
constexpr int kTpl = 256;
constexpr int kMaxNx = 320;
constexpr int kStride = kMaxNx + kTpl;
std::uint8_t g_t[kTpl * kTpl];
std::uint8_t g_e[kTpl * kStride];
std::uint32_t g_p[kTpl * kStride];
std::uint32_t g_acc[kMaxNx + 8];
std::uint32_t g_ref[kMaxNx + 8];

std::uint32_t g_seed = 1;
std::uint32_t next_u32() {
  g_seed = g_seed * 1664525U + 1013904223U;
  return g_seed;
}
// Random pixels with runs of 0 (skipped template pairs) and 255 (the largest sums).
std::uint8_t next_pixel() {
  const std::uint32_t r = next_u32();
  const std::uint32_t sel = (r >> 8) & 0xFF;
  if (sel < 40) return 0;
  if (sel > 215) return 255;
  return static_cast<std::uint8_t>(r >> 24);
}

// Both x86-64 paths (AVX2 where the CPU has it, then SSE2 only); one pass elsewhere.
template <typename F>
void on_every_path(F f) {
  const bool has = k::use_avx2(true);
  f();
  if (has) {
    (void)k::use_avx2(false);
    f();
    (void)k::use_avx2(true);
  }
}

// A tw x th template and th image rows of nx + tw - 1 pixels, their pair
// rows ending at the end of g_p; ncc_dot_row_pairs (both paths) and its
// scalar reference against ncc_dot_row's scalar reference on the pixels.
void check_pairs(int tw, int th, int nx, bool all_max) {
  for (int i = 0; i < tw * th; ++i) g_t[i] = all_max ? 255 : next_pixel();
  const int row = nx + tw - 1;
  const std::ptrdiff_t last = static_cast<std::ptrdiff_t>(th - 1) * kStride + row;
  std::uint8_t* e = g_e + (kTpl * kStride - last);
  std::uint32_t* p = g_p + (kTpl * kStride - last);
  for (int r = 0; r < th; ++r) {
    for (int x = 0; x < row; ++x) e[r * kStride + x] = all_max ? 255 : next_pixel();
    k::scalar::pair_row_u8(e + r * kStride, p + r * kStride, row);
  }
  for (int i = 0; i < nx + 8; ++i) g_ref[i] = 0xDEADBEEFU;
  k::scalar::ncc_dot_row(g_ref, e, kStride, g_t, tw, th, nx);
  const auto compare = [&](const char* what) {
    for (int x = 0; x < nx + 8; ++x) {
      if (g_acc[x] != g_ref[x]) {
        std::printf("%s tw=%d th=%d nx=%d x=%d avx2=%d: %u != %u\n", what, tw, th, nx, x,
                    k::avx2() ? 1 : 0, g_acc[x], g_ref[x]);
        FAIL("the pair-image dot row differs from ncc_dot_row");
      }
    }
  };
  for (int i = 0; i < nx + 8; ++i) g_acc[i] = 0xDEADBEEFU;
  k::scalar::ncc_dot_row_pairs(g_acc, p, kStride, g_t, tw, th, nx);
  compare("scalar::ncc_dot_row_pairs");
  on_every_path([&] {
    for (int i = 0; i < nx + 8; ++i) g_acc[i] = 0xDEADBEEFU;
    k::ncc_dot_row_pairs(g_acc, p, kStride, g_t, tw, th, nx);
    compare("ncc_dot_row_pairs");
  });
}

// One tw x th window ending at the end of g_e.
k::NccWindow check_dot_sums(int tw, int th, bool all_max) {
  for (int i = 0; i < tw * th; ++i) g_t[i] = all_max ? 255 : next_pixel();
  std::uint8_t* e = g_e + (kTpl * kStride - (static_cast<std::ptrdiff_t>(th - 1) * kStride + tw));
  std::uint32_t sum = 0;
  std::uint32_t sq = 0;
  for (int r = 0; r < th; ++r) {
    for (int x = 0; x < tw; ++x) {
      const std::uint8_t v = all_max ? 255 : next_pixel();
      e[r * kStride + x] = v;
      sum += v;
      sq += static_cast<std::uint32_t>(v) * v;
    }
  }
  const k::NccWindow ref = k::scalar::ncc_dot_sums(e, kStride, g_t, tw, th);
  if (ref.dot != k::scalar::ncc_dot(e, kStride, g_t, tw, th) || ref.sum != sum ||
      ref.sum_sq != sq) {
    FAIL("scalar::ncc_dot_sums is not ncc_dot plus the window sums");
  }
  k::NccWindow got;
  on_every_path([&] {
    got = k::ncc_dot_sums(e, kStride, g_t, tw, th);
    if (got.dot != ref.dot || got.sum != ref.sum || got.sum_sq != ref.sum_sq) {
      std::printf("ncc_dot_sums tw=%d th=%d avx2=%d: %u %u %u != %u %u %u\n", tw, th,
                  k::avx2() ? 1 : 0, got.dot, got.sum, got.sum_sq, ref.dot, ref.sum, ref.sum_sq);
      FAIL("ncc_dot_sums differs from the scalar reference");
    }
  });
  return got;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

std::uint32_t g_s1[kMaxNx + 8];
std::uint32_t g_s2[kMaxNx + 8];
float g_out[kMaxNx + 8];
float g_out_ref[kMaxNx + 8];
int g_pruned = 0;  // positions written as kNotAbove by the checks with a floor

// Scores of nx positions: both paths against the scalar reference and the
// reference against the detector's former per-position expression.
void check_scores(const k::NccScore& ks, int nx) {
  for (int i = 0; i < nx + 8; ++i) g_out[i] = g_out_ref[i] = -7.0F;
  k::scalar::ncc_score_row(g_acc, g_s1, g_s2, ks, g_out_ref, nx);
  for (int x = 0; x < nx; ++x) {
    const std::int64_t s1 = g_s1[x];
    const double var_i = static_cast<double>(ks.n * static_cast<std::int64_t>(g_s2[x]) - s1 * s1);
    float s = 0.0F;
    if (var_i >= ks.min_var && ks.var_t >= ks.min_var) {
      const double num =
          static_cast<double>(ks.n * static_cast<std::int64_t>(g_acc[x]) - ks.sum_t * s1);
      double v = num / std::sqrt(var_i * ks.var_t);
      v = v > 1.0 ? 1.0 : (v < -1.0 ? -1.0 : v);
      s = static_cast<float>(v);
    }
    if (!same_bits(s, g_out_ref[x])) FAIL("scalar::ncc_score_row is not the detector's score");
  }
  if (ks.above >= 0.0F) {
    // Only the scores above `above` are needed: each output is the exact
    // score or kNotAbove for a score <= above.
    int pruned = 0;
    on_every_path([&] {
      for (int i = 0; i < nx + 8; ++i) g_out[i] = -7.0F;
      k::ncc_score_row(g_acc, g_s1, g_s2, ks, g_out, nx);
      for (int x = 0; x < nx + 8; ++x) {
        if (x < nx && same_bits(g_out[x], k::kNotAbove) && g_out_ref[x] <= ks.above) {
          ++pruned;
        } else if (!same_bits(g_out[x], g_out_ref[x])) {
          std::printf("ncc_score_row above %a nx=%d x=%d: %a != %a\n",
                      static_cast<double>(ks.above), nx, x, static_cast<double>(g_out[x]),
                      static_cast<double>(g_out_ref[x]));
          FAIL("ncc_score_row with a floor is neither the score nor a proven kNotAbove");
        }
      }
    });
    g_pruned += pruned;
    return;
  }
  on_every_path([&] {
    k::ncc_score_row(g_acc, g_s1, g_s2, ks, g_out, nx);
    for (int x = 0; x < nx + 8; ++x) {
      if (!same_bits(g_out[x], g_out_ref[x])) {
        std::printf("ncc_score_row nx=%d x=%d: %a != %a\n", nx, x, static_cast<double>(g_out[x]),
                    static_cast<double>(g_out_ref[x]));
        FAIL("ncc_score_row differs from the scalar reference");
      }
    }
  });
}

// Sums of random tw x th windows of 8-bit pixels and a template's, as the
// detector forms them.
k::NccScore random_windows(int tw, int th, int nx, int flat_every) {
  const std::int64_t n = static_cast<std::int64_t>(tw) * th;
  std::int64_t st = 0;
  std::int64_t stt = 0;
  for (int i = 0; i < tw * th; ++i) {
    g_t[i] = next_pixel();
    st += g_t[i];
    stt += static_cast<std::int64_t>(g_t[i]) * g_t[i];
  }
  for (int x = 0; x < nx; ++x) {
    std::uint32_t a = 0;
    std::uint32_t s = 0;
    std::uint32_t q = 0;
    const bool flat = flat_every > 0 && x % flat_every == 0;
    const std::uint8_t c = next_pixel();
    for (int i = 0; i < tw * th; ++i) {
      const std::uint8_t v = flat ? c : next_pixel();
      a += static_cast<std::uint32_t>(g_t[i]) * v;
      s += v;
      q += static_cast<std::uint32_t>(v) * v;
    }
    g_acc[x] = a;
    g_s1[x] = s;
    g_s2[x] = q;
  }
  k::NccScore ks;
  ks.n = n;
  ks.sum_t = st;
  ks.var_t = static_cast<double>(n * stt - st * st);
  ks.min_var = static_cast<double>(n) * static_cast<double>(n);  // min_edge_stddev 1
  return ks;
}
}  // namespace

TEST_GROUP(KernelsNcc){};

TEST(KernelsNcc, PairRowIsBitExactForEveryWidth) {
  g_seed = 3;
  static std::uint8_t e[1300];
  static std::uint32_t ref[1300 + 8];
  static std::uint32_t got[1300 + 8];
  for (int w = 1; w <= 67 || w == 1280; w = w == 67 ? 1280 : w + 1) {
    std::uint8_t* row = e + (1300 - w);
    for (int x = 0; x < w; ++x) row[x] = next_pixel();
    for (int i = 0; i < w + 8; ++i) ref[i] = got[i] = 0xDEADBEEFU;
    k::scalar::pair_row_u8(row, ref, w);
    k::pair_row_u8(row, got, w);
    for (int x = 0; x < w + 8; ++x) {
      const std::uint32_t want = x + 1 < w ? row[x] | (static_cast<std::uint32_t>(row[x + 1]) << 16)
                                           : (x + 1 == w ? row[x] : 0xDEADBEEFU);
      if (ref[x] != want || got[x] != want) {
        std::printf("pair_row_u8 w=%d x=%d: %08x / %08x, want %08x\n", w, x, got[x], ref[x], want);
        FAIL("pair_row_u8 is not the pixel pairs");
      }
    }
    if (w == 1280) break;
  }
}

TEST(KernelsNcc, PairDotRowEqualsNccDotRowForEveryWidthAndTemplateShape) {
  g_seed = 5;
  const int shapes[][2] = {{1, 1}, {2, 1}, {1, 3},   {3, 3},   {5, 4},   {6, 6}, {7, 7},
                           {7, 9}, {8, 8}, {10, 10}, {11, 11}, {12, 10}, {15, 6}};
  for (const auto& s : shapes)
    for (int nx = 1; nx <= 75; ++nx) check_pairs(s[0], s[1], nx, false);
  check_pairs(7, 7, 154, false);    // the 30 px template at level 1 of 640x480
  check_pairs(10, 10, 151, false);  // the 40 px one
  check_pairs(13, 11, 307, false);
}

TEST(KernelsNcc, PairDotRowIsExactUpToTheLargestTemplate) {
  // 256 x 256 pixels of 255 against 255: 4 261 478 400, above 2^31.
  check_pairs(kTpl, kTpl, 9, true);
  CHECK_EQUAL(4261478400U, g_acc[0]);
  CHECK_EQUAL(4261478400U, g_acc[8]);
  g_seed = 7;
  check_pairs(kTpl, kTpl, 33, false);
  check_pairs(kTpl - 1, 5, 40, false);
}

TEST(KernelsNcc, DotSumsAreNccDotAndTheWindowSumsForEveryShape) {
  g_seed = 11;
  for (int tw = 1; tw <= 67; ++tw)
    for (const int th : {1, 2, 5, 17}) (void)check_dot_sums(tw, th, false);
  (void)check_dot_sums(64, 64, false);
  const k::NccWindow w = check_dot_sums(kTpl, kTpl, true);
  CHECK_EQUAL(4261478400U, w.dot);
  CHECK_EQUAL(16711680U, w.sum);  // 65536 x 255
  CHECK_EQUAL(4261478400U, w.sum_sq);
}

TEST(KernelsNcc, BoxRowIsTheFourLookupsModuloTwoToThe32) {
  g_seed = 13;
  static std::uint32_t top[1400];
  static std::uint32_t bot[1400];
  static std::uint32_t got[1300 + 8];
  static std::uint32_t ref[1300 + 8];
  for (const int w : {1, 6, 7, 40, 256}) {
    for (int nx = 1; nx <= 67 || nx == 1024; nx = nx == 67 ? 1024 : nx + 1) {
      // Rows of nx + w + 1 entries ending at the end of the buffers.
      std::uint32_t* t = top + (1400 - (nx + w + 1));
      std::uint32_t* b = bot + (1400 - (nx + w + 1));
      for (int i = 0; i <= nx + w; ++i) {
        t[i] = next_u32();
        b[i] = next_u32();
      }
      for (int i = 0; i < nx + 8; ++i) got[i] = ref[i] = 0xDEADBEEFU;
      k::scalar::box_row_u32(t, b, w, ref, nx);
      k::box_row_u32(t, b, w, got, nx);
      for (int x = 0; x < nx + 8; ++x) {
        const std::uint32_t want = x < nx ? b[x + w] - b[x] - t[x + w] + t[x] : 0xDEADBEEFU;
        if (ref[x] != want || got[x] != want) FAIL("box_row_u32 is not the window sums");
      }
      if (nx == 1024) break;
    }
  }
}

TEST(KernelsNcc, ScoreRowIsBitExactWithTheDetectorsScore) {
  g_seed = 17;
  for (int nx = 1; nx <= 67; ++nx) check_scores(random_windows(7, 7, nx, 5), nx);
  check_scores(random_windows(10, 10, 151, 9), 151);
  check_scores(random_windows(64, 3, 40, 0), 40);
  // The largest windows of the contract: 256 x 256 pixels.
  check_scores(random_windows(kTpl, kTpl, 9, 4), 9);
}

TEST(KernelsNcc, ScoreRowWithAFloorWritesEveryScoreAboveItExactly) {
  g_seed = 19;
  g_pruned = 0;
  for (const float above : {0.0F, 0.05F, 0.2F, 0.5F, 1.0F}) {
    for (int nx = 1; nx <= 67; ++nx) {
      k::NccScore ks = random_windows(7, 7, nx, 5);
      ks.above = above;
      check_scores(ks, nx);
    }
  }
  CHECK(g_pruned > 1000);  // the floor does skip positions
  // Scores at a floor of exactly their own value: the exact ones are kept
  // (a score equal to the floor is not above it, but is never written as
  // kNotAbove unless proven <= it, which the check accepts either way).
  k::NccScore ks = random_windows(10, 10, 151, 9);
  k::scalar::ncc_score_row(g_acc, g_s1, g_s2, ks, g_out_ref, 151);
  for (int x = 0; x < 151; x += 10) {
    if (!(g_out_ref[x] >= 0.0F)) continue;
    ks.above = g_out_ref[x];
    check_scores(ks, 151);
  }
  // A negative floor (or NaN) prunes nothing.
  ks.above = -0.5F;
  check_scores(ks, 151);
}

TEST(KernelsNcc, ScoreRowKeepsTheReferencesClampFlatWindowsAndNan) {
  k::NccScore ks;
  ks.n = 49;
  ks.sum_t = 49 * 100;
  ks.var_t = 49.0 * 49.0 * 400.0;
  ks.min_var = 49.0 * 49.0;
  // Sums no window has (the clamp is reachable by rounding only), a flat
  // window, the two clamps, an anti-correlated and an ordinary one.
  const std::uint32_t acc[6] = {100000, 4000000, 0, 490000, 10000, 500000};
  const std::uint32_t s1[6] = {4900, 4900, 4900, 4900, 4900, 4900};
  const std::uint32_t s2[6] = {490000, 500000, 500000, 500000, 500000, 500000};
  for (int i = 0; i < 6; ++i) {
    g_acc[i] = acc[i];
    g_s1[i] = s1[i];
    g_s2[i] = s2[i];
  }
  check_scores(ks, 6);
  CHECK(same_bits(0.0F, g_out[0]));  // var_i = 0: flat
  CHECK(same_bits(1.0F, g_out[1]));
  CHECK(same_bits(-1.0F, g_out[2]));
  // A flat template scores 0 everywhere; with min_var 0 a flat window is
  // 0 / 0, a NaN on every path as in the reference.
  ks.var_t = 0.0;
  check_scores(ks, 6);
  for (int i = 0; i < 6; ++i) CHECK(same_bits(0.0F, g_out[i]));
  ks.var_t = 49.0 * 49.0 * 400.0;
  ks.min_var = 0.0;
  g_acc[0] = 490000;
  check_scores(ks, 6);
  CHECK(std::isnan(g_out[0]));
}
