// The drogue model file: paths.drogue_model names it or "templates"; the
// file round-trips through the writer, and every bad field is refused with
// the file, the line and the key named.
#include "aarvis/config/drogue_model_file.hpp"

#include <cstdio>
#include <fstream>
#include <string>

#include "aarvis/config/config.hpp"

#include <CppUTest/TestHarness.h>

namespace {
aarvis::config::ConfigText g_text;
const std::string kDir = AARVIS_TEST_TMP;

const char* const kGood =
    "[drogue_model]\n"
    "outer_diameter_m = 0.66\n"
    "centre_diameter_m = 0.104\n"
    "edge_radius_m = [0.300, 0.082, 0.052]\n"
    "edge_polarity = [\"brighter-outward\", \"darker-outward\", \"brighter-outward\"]\n"
    "source = \"test\"\n";

std::string put(const std::string& name, const std::string& text) {
  const std::string path = kDir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// The good file with `from` replaced by `to`; load must fail naming `want`.
void expect_refused(const std::string& from, const std::string& to, const char* want) {
  std::string t = kGood;
  const auto at = t.find(from);
  CHECK_TEXT(at != std::string::npos, from.c_str());
  t.replace(at, from.size(), to);
  const std::string path = put("bad_model.toml", t);
  aarvis::config::DrogueModelFile m;
  aarvis::io::ErrorText e;
  CHECK_FALSE_TEXT(aarvis::config::load_drogue_model(path.c_str(), g_text, m, e), want);
  STRCMP_CONTAINS("bad_model.toml", e.c_str());
  STRCMP_CONTAINS(want, e.c_str());
}
}  // namespace

TEST_GROUP(DrogueModelFile){};

TEST(DrogueModelFile, AGoodFileLoadsAndRoundTripsThroughTheWriter) {
  const std::string path = put("model.toml", kGood);
  aarvis::config::DrogueModelFile m;
  aarvis::io::ErrorText e;
  CHECK_TEXT(aarvis::config::load_drogue_model(path.c_str(), g_text, m, e), e.c_str());
  DOUBLES_EQUAL(0.66, m.outer_diameter_m, 0.0);
  LONGS_EQUAL(3, m.edge_count);
  DOUBLES_EQUAL(0.082, m.edge_radius_m[1], 0.0);
  CHECK(m.edge_polarity[1] == aarvis::config::EdgeStep::DarkerOutward);
  const std::string again = kDir + "/model_again.toml";
  CHECK_TEXT(aarvis::config::write_drogue_model(again.c_str(), m, e), e.c_str());
  aarvis::config::DrogueModelFile back;
  CHECK_TEXT(aarvis::config::load_drogue_model(again.c_str(), g_text, back, e), e.c_str());
  LONGS_EQUAL(m.edge_count, back.edge_count);
  for (int i = 0; i < m.edge_count; ++i) {
    DOUBLES_EQUAL(m.edge_radius_m[i], back.edge_radius_m[i], 1e-4);
    CHECK(m.edge_polarity[i] == back.edge_polarity[i]);
  }
}

TEST(DrogueModelFile, BadFieldsAreRefusedByName) {
  expect_refused("outer_diameter_m = 0.66\n", "", "missing key 'outer_diameter_m'");
  expect_refused("source = \"test\"\n", "source = \"test\"\nspare = 1\n", "unknown key");
  expect_refused("0.300, 0.082", "0.082, 0.300", "fall from the rim inward");
  expect_refused("[0.300, 0.082, 0.052]", "[0.400, 0.082, 0.052]", "not inside the outer radius");
  expect_refused("\"darker-outward\", ", "", "one polarity per edge");
  expect_refused("\"darker-outward\"", "\"darker\"", "edge_polarity' element 1");
  expect_refused("centre_diameter_m = 0.104", "centre_diameter_m = 0.9", "centre_diameter_m");
  expect_refused("[drogue_model]", "[drogue]", "unknown table");
}

TEST(DrogueModelFile, TheWriterRefusesWhatTheReaderWould) {
  aarvis::config::DrogueModelFile m;
  m.outer_diameter_m = 0.61;
  m.centre_diameter_m = 0.2;
  m.edge_count = 2;
  m.edge_radius_m[0] = 0.1;
  m.edge_radius_m[1] = 0.2;  // ascending
  m.edge_polarity[0] = m.edge_polarity[1] = aarvis::config::EdgeStep::BrighterOutward;
  aarvis::io::ErrorText e;
  const std::string path = kDir + "/never_written.toml";
  std::remove(path.c_str());
  CHECK_FALSE(aarvis::config::write_drogue_model(path.c_str(), m, e));
  STRCMP_CONTAINS("fall from the rim inward", e.c_str());
  CHECK(std::fopen(path.c_str(), "r") == nullptr);
}

TEST(DrogueModelFile, TheBoardFileNamesAModelFileOrTheTemplates) {
  aarvis::config::Config c;
  aarvis::io::ErrorText e;
  const std::string board = std::string(AARVIS_SOURCE_DIR) + "/bsp/host-sim/config.toml";
  CHECK_TEXT(aarvis::config::load(board.c_str(), "/tmp/scn", g_text, c, e), e.c_str());
  CHECK(c.paths.drogue_model_from_templates);
  std::ifstream in(board);
  std::string t((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "drogue_model = \"templates\"";
  t.replace(t.find(from), from.size(), "drogue_model = \"{scenario}/drogue_model.toml\"");
  CHECK_TEXT(aarvis::config::parse(t.c_str(), "board.toml", "/etc", "/scn", c, e), e.c_str());
  CHECK_FALSE(c.paths.drogue_model_from_templates);
  STRCMP_EQUAL("/scn/drogue_model.toml", c.paths.drogue_model);
}
