// The strict TOML subset checked before toml++ (src/toml_subset.hpp): the
// inputs on which Debian's toml++ 3.3 asserts are refused with a named line,
// and both board files are accepted.
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "aarvis/config/config.hpp"
#include "toml_subset.hpp"

#include <CppUTest/TestHarness.h>

using aarvis::io::ErrorText;

namespace {
bool subset(const std::string& text, ErrorText& e) {
  return aarvis::config::check_toml_subset("t.toml", text.data(), text.size(), e);
}
void refused(const std::string& text, const char* line, const char* what) {
  ErrorText e;
  CHECK_FALSE_TEXT(subset(text, e), text.c_str());
  STRCMP_CONTAINS(line, e.c_str());
  STRCMP_CONTAINS("TOML syntax error", e.c_str());
  STRCMP_CONTAINS(what, e.c_str());
  // And through the full parser: refused before toml++ sees it.
  aarvis::config::Config c;
  ErrorText e2;
  CHECK_FALSE(aarvis::config::parse(text.c_str(), "t.toml", "/b", "/s", c, e2));
  STRCMP_CONTAINS("TOML syntax error", e2.c_str());
}
std::string file_text(const char* rel) {
  std::ifstream in(std::string(AARVIS_SOURCE_DIR) + rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_GROUP(TomlSubset){};

TEST(TomlSubset, BothBoardFilesAreInTheSubset) {
  ErrorText e;
  CHECK_TEXT(subset(file_text("/bsp/host-sim/config.toml"), e), e.c_str());
  CHECK_TEXT(subset(file_text("/bsp/arm64-mc/config.toml"), e), e.c_str());
}

TEST(TomlSubset, ValuesOfEveryKindAreAccepted) {
  ErrorText e;
  const char* ok =
      "# comment\r\n[t]\na = 1\nb = -2_000\nc = 0x7F8\nd = 1.5e-3\ne = +inf\nf = nan\n"
      "g = \"s \\\"q\\\" \\\\ \\t\"\nh = 'lit'\ni = true\nj = [1, 2, 0x3,]\nk = []\n  l=0 # c";
  CHECK_TEXT(subset(ok, e), e.c_str());
}

TEST(TomlSubset, InputsThatTripTomlpp33AreRefusedWithTheirLine) {
  refused("[t]\nx=0f%--2---x 5\n", "t.toml:2:", "malformed value");  // parse_value assertion
  refused("[!\n", "t.toml:1:", "bare key");                          // parse_key assertion
  refused("\xEF\xBB\xBF[t]\n", "t.toml:1:", "ASCII");                // BOM before a header
  refused("x = [\n}\n", "t.toml:1:", "missing value");               // unbalanced brackets
  refused("x = \"\xD0\x8B\"\n", "t.toml:1:", "non-ASCII");           // non-ASCII in a string
  refused("[5]\xD0\x8B\n", "t.toml:1:", "ASCII");
}

TEST(TomlSubset, WhatTheBoardFilesDoNotUseIsRefused) {
  refused("a = 01\n", ":1:", "leading zeros");
  refused("a = 1__0\n", ":1:", "malformed");
  refused("a = 1.\n", ":1:", "digits must follow");
  refused("a = 1979-05-27\n", ":1:", "malformed");
  refused("a.b = 1\n", ":1:", "not dotted");
  refused("[[t]]\n", ":1:", "arrays of tables");
  refused("a = [[1]]\n", ":1:", "nested arrays");
  refused("a = \"\"\"x\"\"\"\n", ":1:", "multi-line");
  refused("a = \"\\u0041\"\n", ":1:", "escape");
  refused("a = {b = 1}\n", ":1:", "expected a value");
  refused("a = 1 b = 2\n", ":1:", "after the value");
  refused("a = \"x\n", ":1:", "unterminated");
  refused("a = 1\rb = 2\n", ":1:", "ASCII");
  refused("a = 123456789012345678901234567890123\n", ":1:", "longer than 32");
}

TEST(TomlSubset, NulBytesAreRefused) {
  ErrorText e;
  const std::string t("a = 1\n\0b = 2\n", 13);
  CHECK_FALSE(subset(t, e));
  STRCMP_CONTAINS("t.toml:2:", e.c_str());
}
