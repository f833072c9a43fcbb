#include <CppUTest/TestHarness.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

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

namespace {
// What read_pgm makes of `bytes`, and its message.
PgmStatus read_bytes(const char* name, const std::string& bytes, ErrorText& err) {
  const std::string p = tmp_path(name);
  write_bytes(p, bytes.data(), bytes.size());
  return aarvis::io::read_pgm(p.c_str(), g_back, err);
}
}  // namespace

// One strict reader: what the replay's check accepts is what the firmware
// reads, so forms that readers disagree on are refused by name.
TEST(Pgm, SignLeadingZeroCrLfAndBytesAfterTheRasterAreRefused) {
  ErrorText err;
  CHECK(read_bytes("sign.pgm", std::string("P5\n+2 1\n255\nab"), err) == PgmStatus::BadHeader);
  STRCMP_CONTAINS("field width", err.c_str());
  CHECK(read_bytes("zero.pgm", std::string("P5\n02 1\n255\nab"), err) == PgmStatus::BadHeader);
  STRCMP_CONTAINS("leading zero", err.c_str());
  // A CR LF header: the LF would be read as the first pixel.
  CHECK(read_bytes("crlf.pgm", std::string("P5\r\n2 1\r\n255\r\nab"), err) ==
        PgmStatus::BadHeader);
  STRCMP_CONTAINS("CR", err.c_str());
  CHECK(read_bytes("extra.pgm", std::string("P5\n2 1\n255\nabc"), err) == PgmStatus::ExtraData);
  STRCMP_CONTAINS("1 bytes after the 2x1 raster", err.c_str());
  CHECK(read_bytes("glued.pgm", std::string("P52 1\n255\nab"), err) == PgmStatus::BadHeader);
  // CR between fields is white space like any other.
  CHECK(read_bytes("cr_inside.pgm", std::string("P5\r\n2 1\r\n255\nab"), err) == PgmStatus::Ok);
  LONGS_EQUAL('a', g_back.view().at(0, 0));
}

TEST(Pgm, MaxvalOtherThan255IsRefused) {
  ErrorText err;
  CHECK(read_bytes("max1.pgm", std::string("P5\n2 1\n1\n\x01\x00", 11), err) ==
        PgmStatus::BadHeader);
  STRCMP_CONTAINS("maxval is 1", err.c_str());
  CHECK(read_bytes("max100.pgm", std::string("P5\n2 1\n100\n\xc8\x00", 13), err) ==
        PgmStatus::BadHeader);
  STRCMP_CONTAINS("maxval is 100", err.c_str());
}

TEST(Pgm, FifoAndDirectoryAreRefusedWithoutBlocking) {
  const std::string fifo = tmp_path("frame.fifo");
  (void)::unlink(fifo.c_str());
  CHECK(::mkfifo(fifo.c_str(), 0600) == 0);
  ErrorText err;
  aarvis::io::PgmHeader hd;
  CHECK(aarvis::io::read_pgm(fifo.c_str(), g_back, err) == PgmStatus::OpenFailed);
  STRCMP_CONTAINS("the PGM file is a FIFO, not a regular file", err.c_str());
  CHECK(aarvis::io::read_pgm_header(fifo.c_str(), hd, err) == PgmStatus::OpenFailed);
  CHECK(aarvis::io::read_pgm(AARVIS_TEST_TMP, g_back, err) == PgmStatus::OpenFailed);
  STRCMP_CONTAINS("is a directory, not a regular file", err.c_str());
  (void)::unlink(fifo.c_str());
}

TEST(Pgm, HeaderCheckGivesTheSizeAndRefusesWhatTheReaderRefuses) {
  ErrorText err;
  aarvis::io::PgmHeader hd;
  const std::string ok = tmp_path("hdr_ok.pgm");
  write_bytes(ok, "P5\n# c\n3 2\n255\nabcdef", 21);
  CHECK(aarvis::io::read_pgm_header(ok.c_str(), hd, err) == PgmStatus::Ok);
  LONGS_EQUAL(3, hd.width);
  LONGS_EQUAL(2, hd.height);
  LONGS_EQUAL(15, hd.raster_offset);
  const std::string cut = tmp_path("hdr_cut.pgm");
  write_bytes(cut, "P5\n3 2\n255\nabc", 14);
  CHECK(aarvis::io::read_pgm_header(cut.c_str(), hd, err) == PgmStatus::Truncated);
  STRCMP_CONTAINS("3 of 6 bytes", err.c_str());
}
