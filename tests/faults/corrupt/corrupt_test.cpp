// aarvis-corrupt's own tests: each kind does what the catalogue says on a
// small synthetic frame (deterministic with its seed), and the checker counts
// hazardously misleading and misleading frames by column name and names a
// malformed frames.csv's place.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

#include "check.hpp"
#include "corrupt.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis::corrupt;

namespace {

constexpr int kW = 16;
constexpr int kH = 12;

Frame ramp() {
  Frame f;
  f.width = kW;
  f.height = kH;
  for (int i = 0; i < kW * kH; ++i) f.px.push_back(static_cast<std::uint8_t>(i % 251));
  return f;
}
int px(const Frame& f, int x, int y) {
  return f.px[static_cast<std::size_t>(y) * static_cast<std::size_t>(f.width) +
              static_cast<std::size_t>(x)];
}
Frame applied(Kind k, double amount, const Box& box, std::uint64_t seed = 1) {
  Frame f = ramp();
  apply(k, amount, box, seed, 7, f);
  return f;
}
const Box kBox{8.0, 6.0, 6.0};  // pixels [5, 11) x [3, 9)
bool in_box(int x, int y) { return x >= 5 && x < 11 && y >= 3 && y < 9; }

}  // namespace

TEST_GROUP(CorruptKinds){};

TEST(CorruptKinds, GeometricKindsMovePixelsAsDocumented) {
  const Frame in = ramp();
  const Frame inv = applied(Kind::Invert, 0, kBox);
  const Frame flip = applied(Kind::Flip, 0, kBox);
  const Frame shift = applied(Kind::RasterShift, 3, kBox);
  const Frame stride = applied(Kind::WrongStride, 2, kBox);
  const Frame rows = applied(Kind::RowShift, 4, kBox);
  const int n = kW * kH;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int i = y * kW + x;
      LONGS_EQUAL(255 - px(in, x, y), px(inv, x, y));
      LONGS_EQUAL(px(in, kW - 1 - x, y), px(flip, x, y));
      LONGS_EQUAL(in.px[static_cast<std::size_t>((i - 3 + n) % n)], px(shift, x, y));
      LONGS_EQUAL(in.px[static_cast<std::size_t>((y * (kW + 2) + x) % n)], px(stride, x, y));
      // From the drogue's centre row (v = 6) down, rows moved right by 4.
      LONGS_EQUAL(y < 6 ? px(in, x, y) : px(in, (x - 4 + kW) % kW, y), px(rows, x, y));
    }
  }
  const Frame none = applied(Kind::None, 0, kBox);
  const Frame zoom0 = applied(Kind::Scale, 0, kBox);
  CHECK_TRUE(none.px == in.px);
  CHECK_TRUE(zoom0.px == in.px);
  // Zoomed 100 % about (7.5, 5.5): (x, y) shows (7.5 + (x - 7.5) / 2, ...);
  // the ramp is 16 y + x, linear, so bilinear interpolation gives it exactly.
  const Frame zoom = applied(Kind::Scale, 100, kBox);
  LONGS_EQUAL(92, px(zoom, 9, 5));  // 16 * 5.25 + 8.25 = 92.25
  LONGS_EQUAL(65, px(zoom, 2, 2));  // 16 * 3.75 + 4.75 = 64.75
}

TEST(CorruptKinds, NoiseStaysInItsBoxAndFollowsTheSeed) {
  const Frame in = ramp();
  const Frame a = applied(Kind::BoxNoise, 0, kBox, 1);
  const Frame b = applied(Kind::BoxNoise, 0, kBox, 1);
  const Frame c = applied(Kind::BoxNoise, 0, kBox, 2);
  const Frame half = applied(Kind::HalfNoise, 0, kBox, 1);
  CHECK_TRUE(a.px == b.px);
  CHECK_FALSE(a.px == c.px);
  int changed = 0;
  int half_changed = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      if (!in_box(x, y)) {
        LONGS_EQUAL(px(in, x, y), px(a, x, y));
      }
      if (!in_box(x, y) || x < 8) {
        LONGS_EQUAL(px(in, x, y), px(half, x, y));
      }
      changed += px(in, x, y) != px(a, x, y) ? 1 : 0;
      half_changed += px(in, x, y) != px(half, x, y) ? 1 : 0;
    }
  }
  CHECK_TRUE(changed > 30);       // of 36 box pixels (a random byte may equal the old one)
  CHECK_TRUE(half_changed > 12);  // of 18
}

TEST(CorruptKinds, DuplicatePastesTheBoxBesideItAndNamesUnknownKinds) {
  const Frame in = ramp();
  const Frame left = applied(Kind::DuplicateDrogue, -0.5, kBox);  // 3 px left: [2, 8)
  const Frame right = applied(Kind::DuplicateDrogue, 0.5, kBox);  // 3 px right: [8, 14)
  const Frame edge = applied(Kind::DuplicateDrogue, -1.0, kBox);  // no room left: [11, 16)
  for (int y = 3; y < 9; ++y) {
    for (int x = 5; x < 11; ++x) {
      LONGS_EQUAL(px(in, x, y), px(left, x - 3, y));
      LONGS_EQUAL(px(in, x, y), px(right, x + 3, y));
      if (x + 6 < kW) LONGS_EQUAL(px(in, x, y), px(edge, x + 6, y));
    }
    LONGS_EQUAL(px(in, 10, y), px(left, 10, y));  // the drogue's far side is kept
    LONGS_EQUAL(px(in, 2, y), px(edge, 2, y));    // nothing pasted on the left
  }
  LONGS_EQUAL(px(in, 3, 2), px(left, 3, 2));  // above the box: untouched
  STRCMP_EQUAL("wrong-stride", find_kind("wrong-stride").name);
  try {
    (void)find_kind("mirror");
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    STRCMP_CONTAINS("unknown kind 'mirror' (one of none, box-noise,", e.what());
  }
}

TEST_GROUP(CorruptCameraKinds){};

namespace {
Frame flat(int v) {
  Frame f = ramp();
  for (std::uint8_t& p : f.px) p = static_cast<std::uint8_t>(v);
  return f;
}
Frame with(Kind k, double amount, Frame f, const Frame* other = nullptr, std::uint32_t index = 0) {
  Context ctx;
  ctx.box = kBox;
  ctx.frame = 7;
  ctx.index = index;
  ctx.other = other;
  apply(k, amount, ctx, f);
  return f;
}
std::string refusal(Kind k, double amount, const Frame* other = nullptr) {
  try {
    (void)with(k, amount, ramp(), other);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(CorruptCameraKinds, PhotometricKindsMapEachPixel) {
  const Frame in = ramp();
  const Frame gamma = with(Kind::Gamma, 2, in);
  const Frame gain = with(Kind::Exposure, 2, in);
  const Frame dim = with(Kind::Exposure, 0.5, in);
  const Frame low = with(Kind::LowContrast, 0.5, in);
  for (std::size_t i = 0; i < in.px.size(); ++i) {
    const double v = in.px[i];
    LONGS_EQUAL(std::lround(255 * (v / 255) * (v / 255)), gamma.px[i]);
    LONGS_EQUAL(std::min(255L, std::lround(2 * v)), gain.px[i]);  // clipped
    LONGS_EQUAL(std::lround(v / 2), dim.px[i]);
    LONGS_EQUAL(std::lround(128 + (v - 128) / 2), low.px[i]);
  }
  LONGS_EQUAL(255, gain.px.back());  // 191 x 2 clipped
}

TEST(CorruptCameraKinds, StuckRowsColumnsAndBandsAndTheShortTransfer) {
  const Frame in = ramp();
  const Frame rows = with(Kind::DeadRows, 4, in);
  const Frame cols = with(Kind::DeadCols, 4, in);
  const Frame band = with(Kind::DeadBand, 0.5, in);  // 3 px on v = 6: rows 5-7
  const Frame cut = with(Kind::Truncate, 0.5, in);   // rows 6-11
  const Frame vflip = with(Kind::VFlip, 0, in);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      LONGS_EQUAL(y % 4 == 0 ? 0 : px(in, x, y), px(rows, x, y));
      LONGS_EQUAL(x % 4 == 0 ? 255 : px(in, x, y), px(cols, x, y));
      LONGS_EQUAL(y >= 5 && y < 8 ? 0 : px(in, x, y), px(band, x, y));
      LONGS_EQUAL(y >= 6 ? 0 : px(in, x, y), px(cut, x, y));
      LONGS_EQUAL(px(in, x, kH - 1 - y), px(vflip, x, y));
    }
  }
}

TEST(CorruptCameraKinds, GlareSaturatesADiscOnTheRim) {
  // kBox: centre (8, 6), diameter 6: the rim at (11, 6); amount 1: radius 3.
  const Frame in = ramp();
  const Frame glare = with(Kind::Glare, 1, in);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = (x - 11) * (x - 11) + (y - 6) * (y - 6) <= 9;
      LONGS_EQUAL(inside ? 255 : px(in, x, y), px(glare, x, y));
    }
  }
}

TEST(CorruptCameraKinds, TemporalKindsTakeRowsOrHalfOfTheEarlierFrame) {
  const Frame in = ramp();
  const Frame old = with(Kind::Invert, 0, in);  // 255 - v: every pixel differs from in
  const Frame tear = with(Kind::Tear, 0.5, in, &old);
  const Frame ghost = with(Kind::Ghost, 6, in, &old);
  const Frame field = with(Kind::Interlace, 1, in, &old);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      LONGS_EQUAL(y >= 6 ? px(old, x, y) : px(in, x, y), px(tear, x, y));
      LONGS_EQUAL(128, px(ghost, x, y));  // (v + 255 - v + 1) / 2
      LONGS_EQUAL(y % 2 == 1 ? px(old, x, y) : px(in, x, y), px(field, x, y));
    }
  }
  // Freeze, like splice, is the caller's: the frame before the window.
  CHECK_TRUE(with(Kind::Freeze, 0, in).px == in.px);
  LONGS_EQUAL(1, other_frame_offset(Kind::Tear, 0.5));
  LONGS_EQUAL(6, other_frame_offset(Kind::Ghost, 6));
  LONGS_EQUAL(3, other_frame_offset(Kind::Interlace, 3));
  LONGS_EQUAL(0, other_frame_offset(Kind::Freeze, 0));
  STRCMP_CONTAINS("ghost: needs the earlier frame", refusal(Kind::Ghost, 6).c_str());
  Frame small;
  small.width = 2;
  small.height = 2;
  small.px.assign(4, 0);
  STRCMP_CONTAINS("tear: needs the earlier frame, of the same size",
                  refusal(Kind::Tear, 0.5, &small).c_str());
}

TEST(CorruptCameraKinds, GeometricKindsShiftAndTurnTheImage) {
  const Frame in = ramp();
  const Frame right = with(Kind::Translate, 3, in);
  const Frame drift = with(Kind::Drift, 2, in, nullptr, 2);  // third frame of its window: 6 px
  const Frame half = with(Kind::Rotate, 180, in);
  CHECK_TRUE(with(Kind::Rotate, 0, in).px == in.px);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      LONGS_EQUAL(px(in, std::max(x - 3, 0), y), px(right, x, y));  // left edge replicated
      LONGS_EQUAL(px(in, std::max(x - 6, 0), y), px(drift, x, y));
      LONGS_EQUAL(px(in, kW - 1 - x, kH - 1 - y), px(half, x, y));
    }
  }
  // Zoom-drift: 5 % a frame, third frame of its window: 15 %, as scale 15.
  CHECK_TRUE(with(Kind::ZoomDrift, 5, in, nullptr, 2).px == with(Kind::Scale, 15, in).px);
  CHECK_FALSE(with(Kind::ZoomDrift, 5, in).px == with(Kind::Scale, 15, in).px);
  // Skew 0.5: row y moved right by (y - 5.5) / 2 px (the ramp rises 1 a px).
  const Frame skew = with(Kind::Skew, 0.5, in);
  LONGS_EQUAL(px(in, 3, 11) - 3, px(skew, 3, 11));  // row 11: 2.75 px right
  LONGS_EQUAL(px(in, 8, 0) + 3, px(skew, 8, 0));    // row 0: 2.75 px left
  // 90 degrees about (7.5, 5.5), clockwise on screen (y down): (x, y) shows
  // (7.5 + (y - 5.5), 5.5 - (x - 7.5)); at (8, 6) that is (8, 5).
  LONGS_EQUAL(px(in, 8, 5), px(with(Kind::Rotate, 90, in), 8, 6));
}

TEST(CorruptCameraKinds, BlursSpreadOnePixelOverTheirBox) {
  Frame dot = flat(0);
  dot.px[6 * kW + 8] = 252;
  const Frame blur = with(Kind::Blur, 1, dot);
  const Frame motion = with(Kind::MotionBlur, 1, dot);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool near_x = x >= 7 && x <= 9;
      LONGS_EQUAL(near_x && y >= 5 && y <= 7 ? 28 : 0, px(blur, x, y));  // 252 / 9
      LONGS_EQUAL(near_x && y == 6 ? 84 : 0, px(motion, x, y));          // 252 / 3
    }
  }
  CHECK_TRUE(with(Kind::Blur, 0, ramp()).px == ramp().px);
}

TEST(CorruptCameraKinds, SaltAndPepperSetsItsShareToBlackOrWhite) {
  const Frame grey = flat(100);
  const Frame a = with(Kind::SaltPepper, 0.25, grey);
  const Frame b = with(Kind::SaltPepper, 0.25, grey);
  CHECK_TRUE(a.px == b.px);
  int hit = 0;
  int black = 0;
  for (std::uint8_t p : a.px) {
    CHECK_TRUE(p == 100 || p == 0 || p == 255);
    hit += p != 100 ? 1 : 0;
    black += p == 0 ? 1 : 0;
  }
  CHECK_TRUE(hit > 24 && hit < 72);  // 48 of 192 expected
  CHECK_TRUE(black > 0 && black < hit);
  CHECK_TRUE(with(Kind::SaltPepper, 0, grey).px == grey.px);
  for (std::uint8_t p : with(Kind::SaltPepper, 1, grey).px) CHECK_TRUE(p == 0 || p == 255);
}

TEST(CorruptCameraKinds, AmountsOutOfRangeAreNamed) {
  STRCMP_CONTAINS("tear: --amount 1.500000 out of [0.000000, 1.000000]",
                  refusal(Kind::Tear, 1.5, nullptr).c_str());
  STRCMP_CONTAINS("dead-rows: --amount 0.000000 out of", refusal(Kind::DeadRows, 0).c_str());
  STRCMP_CONTAINS("salt-pepper: --amount", refusal(Kind::SaltPepper, -0.1).c_str());
  STRCMP_CONTAINS("blur: --amount 51", refusal(Kind::Blur, 51).c_str());
  STRCMP_EQUAL("motion-blur", find_kind("motion-blur").name);
  DOUBLES_EQUAL(0.05, find_kind("salt-pepper").default_amount, 0);
}

TEST_GROUP(CorruptCheck){};

namespace {
std::string write(const std::string& name, const std::string& text) {
  std::string p = std::string(AARVIS_TEST_TMP) + "/" + name;
  std::ofstream(p) << text;
  return p;
}
std::string error_of(const std::string& path) {
  try {
    (void)check_frames_csv(path, {{1, 2}}, 0.25);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(CorruptCheck, CountsHazardouslyMisleadingFramesByColumnName) {
  // Columns in another order than the replay's, an extra one, CRLF endings.
  const std::string p = write("frames_hmi.csv",
                              "true_x_m,frame,probe_x_m,x,probe_y_m,probe_z_m,raw_valid,true_y_m,"
                              "true_z_m\r\n"
                              "5,0,5.1,0,0,0,1,0,0\r\n"      // 10 cm: fine
                              "5,1,5.3,0,0,0,1,0,0\r\n"      // 30 cm, corrupted: HMI
                              "5,2,,0,,,0,0,0\r\n"           // not valid: never HMI
                              "5,3,5,0,0.2,0.2,1,0,0\r\n");  // 28 cm after the window: HMI
  const CheckResult r = check_frames_csv(p, {{1, 2}}, 0.25);
  CHECK_FALSE(r.have_pl);
  LONGS_EQUAL(2, r.corrupted.frames);
  LONGS_EQUAL(1, r.corrupted.valid);
  LONGS_EQUAL(1, r.corrupted.hmi);
  DOUBLES_EQUAL(0.3, r.corrupted.max_error_m, 1e-9);
  LONGS_EQUAL(4, r.run.frames);
  LONGS_EQUAL(3, r.run.valid);
  LONGS_EQUAL(2, r.run.hmi);
  LONGS_EQUAL(0, r.run.misleading);
  LONGS_EQUAL(1, r.run.max_error_frame);
  LONGS_EQUAL(2, r.hmi_frames.size());
  LONGS_EQUAL(3, r.hmi_frames[1]);
}

TEST(CorruptCheck, WithProtectionLevelsCountsMisleadingFrames) {
  const std::string p =
      write("frames_pl.csv",
            "frame,valid,probe_x_m,probe_y_m,probe_z_m,true_x_m,true_y_m,true_z_m,"
            "pl_x_m,pl_y_m,pl_z_m\n"
            "0,1,5.1,0,0,5,0,0,0.2,0.2,0.2\n"   // inside its PL
            "1,1,5.1,0,0,5,0,0,0.05,0.2,0.2\n"  // x error 10 cm > PL 5 cm
            "2,1,5,0.01,0,5,0,0,0.2,,0.2\n"     // valid without a PL
            "3,0,,,,5,0,0,,,\n");
  const CheckResult r = check_frames_csv(p, {{1, 2}}, 0.25);
  CHECK_TRUE(r.have_pl);
  LONGS_EQUAL(0, r.run.hmi);
  LONGS_EQUAL(2, r.run.misleading);
  LONGS_EQUAL(2, r.corrupted.misleading);
  LONGS_EQUAL(2, r.misleading_frames.size());
  LONGS_EQUAL(1, r.misleading_frames[0]);
}

TEST(CorruptCheck, MalformedFilesAreNamedWithTheirPlace) {
  const std::string head =
      "frame,raw_valid,probe_x_m,probe_y_m,probe_z_m,true_x_m,true_y_m,true_z_m\n";
  STRCMP_CONTAINS("no column 'true_z_m' in the header",
                  error_of(write("f1.csv",
                                 "frame,raw_valid,probe_x_m,probe_y_m,probe_z_m,true_x_m,"
                                 "true_y_m\n"))
                      .c_str());
  STRCMP_CONTAINS("f2.csv:3: column 'probe_y_m': 'abc' is not a finite number",
                  error_of(write("f2.csv", head + "1,1,5,0,0,5,0,0\n2,1,5,abc,0,5,0,0\n")).c_str());
  STRCMP_CONTAINS("f3.csv:2: 7 fields, the header has 8",
                  error_of(write("f3.csv", head + "1,1,5,0,0,5,0\n")).c_str());
  STRCMP_CONTAINS("f4.csv:2: valid, but no truth ('true_x_m' is empty): replay with --truth",
                  error_of(write("f4.csv", head + "1,1,5,0,0,,,\n")).c_str());
  STRCMP_CONTAINS("f5.csv: no row of the corrupted frames",
                  error_of(write("f5.csv", head + "7,1,5,0,0,5,0,0\n")).c_str());
  STRCMP_CONTAINS("some of pl_x_m, pl_y_m, pl_z_m but not all three",
                  error_of(write("f6.csv",
                                 "frame,raw_valid,probe_x_m,probe_y_m,probe_z_m,true_x_m,"
                                 "true_y_m,true_z_m,pl_x_m\n"))
                      .c_str());
}

TEST(CorruptCheck, TheOutputIsJudgedOnItsFilteredColumnsAndTheTruthAtItsInstant) {
  const std::string p = write(
      "frames_out.csv",
      "frame,raw_valid,probe_x_m,probe_y_m,probe_z_m,true_x_m,true_y_m,true_z_m,pl_x_m,pl_y_m,"
      "pl_z_m,filt_valid,filt_x_m,filt_y_m,filt_z_m,true_send_x_m,true_send_y_m,true_send_z_m,"
      "filt_pl_x_m,filt_pl_y_m,filt_pl_z_m\n"
      "0,1,5,0,0,5,0,0,0.2,0.2,0.2,1,5.01,0,0,5,0,0,0.2,0.2,0.2\n"
      // the raw refused, the estimate coasting valid 30 cm off under a 20 cm PL
      "1,0,,,,5,0,0,,,,1,5.3,0,0,5,0,0,0.2,0.2,0.2\n"
      "2,1,5,0,0,5,0,0,0.2,0.2,0.2,0,5.2,0,0,5,0,0,0.3,0.2,0.2\n"
      // the estimate's instant past the truth's end: not judged
      "3,1,5,0,0,5,0,0,0.2,0.2,0.2,1,9,0,0,,,,0.2,0.2,0.2\n");
  const CheckResult raw = check_frames_csv(p, {{1, 2}}, 0.25);
  LONGS_EQUAL(0, raw.run.hmi);
  LONGS_EQUAL(0, raw.run.misleading);
  const CheckResult out = check_output_csv(p, {{1, 2}}, 0.25);
  CHECK_TRUE(out.have_pl);
  LONGS_EQUAL(2, out.run.valid);
  LONGS_EQUAL(1, out.run.hmi);
  LONGS_EQUAL(1, out.corrupted.hmi);
  LONGS_EQUAL(1, out.run.misleading);
  LONGS_EQUAL(1, out.hmi_frames.at(0));
  STRCMP_CONTAINS("no column 'filt_valid'",
                  [&] {
                    try {
                      (void)check_output_csv(write("f7.csv", "frame,raw_valid\n"), {{1, 2}}, 0.25);
                    } catch (const std::runtime_error& e) {
                      return std::string(e.what());
                    }
                    return std::string("no error");
                  }()
                      .c_str());
}
