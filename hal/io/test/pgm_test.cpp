#include <CppUTest/TestHarness.h>

#include <cstdio>
#include <cstring>

#include "aarvis/io/pgm.hpp"
#include "alloc_guard.hpp"

using aarvis::io::ErrorText;
using aarvis::io::PgmStatus;

namespace {
aarvis::imaging::FixedImage<std::uint8_t, 64, 32> g_img;
aarvis::imaging::FixedImage<std::uint8_t, 64, 32> g_back;

std::string tmp_path(const char* name) { return std::string(AARVIS_TEST_TMP) + "/" + name; }

void write_bytes(const std::string& path, const char* bytes, std::size_t n) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  CHECK(f != nullptr);
  CHECK_EQUAL(n, std::fwrite(bytes, 1, n, f));
  std::fclose(f);
}
}  // namespace

TEST_GROUP(Pgm){};

TEST(Pgm, WriteThenReadRoundTripsPixelsAndSize) {
  CHECK(g_img.resize(13, 7));
  auto v = g_img.view();
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x) v.at(x, y) = static_cast<std::uint8_t>(x * 19 + y * 7);
  ErrorText err;
  const std::string p = tmp_path("roundtrip.pgm");
  CHECK(aarvis::io::write_pgm(p.c_str(), g_img.view(), err) == PgmStatus::Ok);
  aarvis::test::AllocGuard guard;
  CHECK(aarvis::io::read_pgm(p.c_str(), g_back, err) == PgmStatus::Ok);
  LONGS_EQUAL(13, g_back.width());
  LONGS_EQUAL(7, g_back.height());
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 13; ++x) LONGS_EQUAL(v.at(x, y), g_back.view().at(x, y));
  // fopen's FILE buffer is the only heap use (libc, init-time).
  CHECK(guard.allocations() <= 2);
}

TEST(Pgm, AcceptsHeaderComments) {
  const char file[] = "P5\n# made by hand\n2 1\n# max\n255\n\x10\x20";
  const std::string p = tmp_path("comment.pgm");
  write_bytes(p, file, sizeof file - 1);
  ErrorText err;
  CHECK(aarvis::io::read_pgm(p.c_str(), g_back, err) == PgmStatus::Ok);
  LONGS_EQUAL(0x20, g_back.view().at(1, 0));
}

TEST(Pgm, TruncatedRasterIsRefusedWithFileName) {
  const char file[] = "P5\n4 4\n255\nabc";
  const std::string p = tmp_path("trunc.pgm");
  write_bytes(p, file, sizeof file - 1);
  ErrorText err;
  CHECK(aarvis::io::read_pgm(p.c_str(), g_back, err) == PgmStatus::Truncated);
  CHECK(std::strstr(err.c_str(), "trunc.pgm") != nullptr);
  CHECK(std::strstr(err.c_str(), "3 of 16") != nullptr);
}

TEST(Pgm, GarbageAndBadFieldsAreRefused) {
  ErrorText err;
  const std::string p = tmp_path("bad.pgm");
  write_bytes(p, "P6\n1 1\n255\nx", 12);
  CHECK(aarvis::io::read_pgm(p.c_str(), g_back, err) == PgmStatus::BadHeader);
  write_bytes(p, "P5\n1 1\n65535\nxx", 16);
  CHECK(aarvis::io::read_pgm(p.c_str(), g_back, err) == PgmStatus::BadHeader);
  CHECK(std::strstr(err.c_str(), "maxval") != nullptr);
  write_bytes(p, "P5\n0 3\n255\n", 11);
  CHECK(aarvis::io::read_pgm(p.c_str(), g_back, err) == PgmStatus::BadHeader);
  write_bytes(p, "P5\n99999999 3\n255\n", 18);
  CHECK(aarvis::io::read_pgm(p.c_str(), g_back, err) == PgmStatus::BadHeader);
  CHECK(aarvis::io::read_pgm("/nonexistent/x.pgm", g_back, err) == PgmStatus::OpenFailed);
}

TEST(Pgm, ImageLargerThanStorageIsRefused) {
  const std::string p = tmp_path("big.pgm");
  aarvis::imaging::FixedImage<std::uint8_t, 64, 32> big;
  CHECK(big.resize(64, 32));
  big.fill(3);
  ErrorText err;
  CHECK(aarvis::io::write_pgm(p.c_str(), big.view(), err) == PgmStatus::Ok);
  aarvis::imaging::FixedImage<std::uint8_t, 16, 16> small;
  CHECK(aarvis::io::read_pgm(p.c_str(), small, err) == PgmStatus::TooLarge);
}
