#include <CppUTest/TestHarness.h>

#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "aarvis/io/pgm.hpp"
#include "aarvis/io/template_bank.hpp"
#include "alloc_guard.hpp"

using aarvis::io::BankStatus;
using aarvis::io::ErrorText;
using aarvis::io::TemplateBank;

namespace {
TemplateBank g_bank;
aarvis::imaging::FixedImage<std::uint8_t, 600, 64> g_img;

std::string make_dir(const char* name) {
  const std::string d = std::string(AARVIS_TEST_TMP) + "/" + name;
  (void)::mkdir(d.c_str(), 0755);
  // Start empty: remove files a previous run left.
  for (const char* f : {"b.pgm", "a.pgm", "c.PGM", "notes.txt", "big.pgm", "bad.pgm"}) {
    (void)std::remove((d + "/" + f).c_str());
  }
  return d;
}

void write_template(const std::string& path, int w, int h, int value) {
  CHECK(g_img.resize(w, h));
  g_img.fill(static_cast<std::uint8_t>(value));
  ErrorText err;
  CHECK(aarvis::io::write_pgm(path.c_str(), g_img.view(), err) == aarvis::io::PgmStatus::Ok);
}

void write_text(const std::string& path, const char* text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  CHECK(f != nullptr);
  CHECK_EQUAL(std::strlen(text), std::fwrite(text, 1, std::strlen(text), f));
  std::fclose(f);
}
}  // namespace

TEST_GROUP(TemplateBank){};

TEST(TemplateBank, LoadsPgmFilesInSortedOrderAndIgnoresOthers) {
  const std::string d = make_dir("bank_ok");
  write_template(d + "/b.pgm", 40, 30, 20);
  write_template(d + "/a.pgm", 20, 22, 10);
  write_template(d + "/c.PGM", 12, 12, 30);
  write_text(d + "/notes.txt", "not a template");
  ErrorText err;
  aarvis::test::AllocGuard guard;
  CHECK(aarvis::io::load_template_bank(d.c_str(), g_bank, err) == BankStatus::Ok);
  // opendir's DIR and fopen's FILE and its buffer are the only heap use
  // (libc, init time): at most 2 for the directory and 2 per file.
  CHECK(guard.allocations() <= 2 + 2 * 3);
  LONGS_EQUAL(3, g_bank.count());
  STRCMP_EQUAL("a.pgm", g_bank.name(0));
  STRCMP_EQUAL("b.pgm", g_bank.name(1));
  STRCMP_EQUAL("c.PGM", g_bank.name(2));
  LONGS_EQUAL(20, g_bank.image(0).width());
  LONGS_EQUAL(22, g_bank.image(0).height());
  LONGS_EQUAL(10, g_bank.image(0).at(19, 21));
  LONGS_EQUAL(40, g_bank.image(1).width());
  LONGS_EQUAL(20, g_bank.image(1).at(0, 0));
  CHECK(g_bank.image(3).empty());
  STRCMP_EQUAL("", g_bank.name(-1));
}

TEST(TemplateBank, EmptyDirectoryIsRefusedNamingIt) {
  const std::string d = make_dir("bank_empty");
  write_text(d + "/notes.txt", "nothing here");
  ErrorText err;
  CHECK(aarvis::io::load_template_bank(d.c_str(), g_bank, err) == BankStatus::Empty);
  LONGS_EQUAL(0, g_bank.count());
  CHECK(std::strstr(err.c_str(), "bank_empty") != nullptr);
}

TEST(TemplateBank, MissingDirectoryIsRefused) {
  ErrorText err;
  const std::string d = std::string(AARVIS_TEST_TMP) + "/no_such_bank_dir";
  CHECK(aarvis::io::load_template_bank(d.c_str(), g_bank, err) == BankStatus::OpenDirFailed);
  CHECK(std::strstr(err.c_str(), "no_such_bank_dir") != nullptr);
}

TEST(TemplateBank, OversizedTemplateIsRefusedNamingTheFile) {
  const std::string d = make_dir("bank_big");
  write_template(d + "/a.pgm", 20, 20, 10);
  write_template(d + "/big.pgm", aarvis::io::kMaxBankTemplateSide + 1, 8, 10);
  ErrorText err;
  CHECK(aarvis::io::load_template_bank(d.c_str(), g_bank, err) == BankStatus::TooLarge);
  LONGS_EQUAL(0, g_bank.count());
  CHECK(std::strstr(err.c_str(), "big.pgm") != nullptr);
  // The limit in sides, and why (issue 19 item 19).
  CHECK_TEXT(std::strstr(err.c_str(), "at most 512x512 px: the detector's fixed template storage") !=
                 nullptr,
             err.c_str());
}

TEST(TemplateBank, MalformedPgmIsRefusedNamingTheFile) {
  const std::string d = make_dir("bank_bad");
  write_template(d + "/a.pgm", 20, 20, 10);
  write_text(d + "/bad.pgm", "P2\n2 2\n255\n1 2 3 4\n");  // ASCII PGM: not P5
  ErrorText err;
  CHECK(aarvis::io::load_template_bank(d.c_str(), g_bank, err) == BankStatus::Unreadable);
  LONGS_EQUAL(0, g_bank.count());
  CHECK(std::strstr(err.c_str(), "bad.pgm") != nullptr);
}

TEST(TemplateBank, MoreTemplatesThanTheCapacityAreRefused) {
  const std::string d = make_dir("bank_many");
  for (int i = 0; i <= aarvis::io::kMaxBankTemplates; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/t%02d.pgm", i);
    write_template(d + name, 10, 10, i);
  }
  ErrorText err;
  CHECK(aarvis::io::load_template_bank(d.c_str(), g_bank, err) == BankStatus::TooMany);
  CHECK(std::strstr(err.c_str(), "bank_many") != nullptr);
}
