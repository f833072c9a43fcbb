#include "aarvis/sim/truth_table.hpp"

#include <cmath>
#include <fstream>
#include <string>

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis;

TEST_GROUP(Truth){};

TEST(Truth, ReadsColumnsByHeaderNameAndInterpolates) {
  const std::string p = std::string(AARVIS_TEST_TMP) + "/truth.csv";
  {
    std::ofstream o(p);
    o << "frame,t,x_cam,x_probe,y_probe,z_probe,visible\n"
      << "0,0.0,9,6.0,0.1,-0.2,1\n"
      << "1,0.5,9,5.0,0.3,-0.2,1\n";
  }
  sim::TruthTable t;
  io::ErrorText err;
  CHECK_TEXT(t.load(p.c_str(), err), err.c_str());
  LONGS_EQUAL(2, t.rows());
  STRCMP_EQUAL("t,x_probe,y_probe,z_probe", t.columns());
  double xyz[3];
  CHECK_TRUE(t.row(1, xyz));
  DOUBLES_EQUAL(5.0, xyz[0], 1e-12);
  CHECK_TRUE(t.at_time(0.25, xyz));
  DOUBLES_EQUAL(5.5, xyz[0], 1e-12);
  DOUBLES_EQUAL(0.2, xyz[1], 1e-12);
  CHECK_FALSE(t.at_time(0.75, xyz));
  CHECK_FALSE(t.row(2, xyz));
}

TEST(Truth, MissingColumnsAndBadNumbersAreErrors) {
  const std::string p = std::string(AARVIS_TEST_TMP) + "/truth_bad.csv";
  {
    std::ofstream o(p);
    o << "t,a,b\n0,1,2\n";
  }
  sim::TruthTable t;
  io::ErrorText err;
  CHECK_FALSE(t.load(p.c_str(), err));
  STRCMP_CONTAINS("truth_bad.csv", err.c_str());
  {
    std::ofstream o(p);
    o << "t,x,y,z\n0,1,2,3\n0.1,1,zz,3\n";
  }
  sim::TruthTable t2;
  CHECK_FALSE(t2.load(p.c_str(), err));
  STRCMP_CONTAINS(":3:", err.c_str());
}

TEST(Truth, FrameColumnAndExtraColumnsByName) {
  const std::string p = std::string(AARVIS_TEST_TMP) + "/truth_extra.csv";
  {
    std::ofstream o(p);
    o << "frame,t_s,x_probe_m,y_probe_m,z_probe_m,u_px,frac_inside\n"
      << "# a comment line\n"
      << "5,0.0,6.0,0.1,-0.2,320.5,1.0\n"
      << "\n"
      << "7,0.5,5.0,0.3,-0.2,300.25,0.75\n";
  }
  sim::TruthTable t;
  io::ErrorText err;
  CHECK_TEXT(t.read(p.c_str(), err, {"u_px", "frac_inside", "v_px"}) == sim::TruthLoad::Ok,
             err.c_str());
  LONGS_EQUAL(2, t.rows());
  CHECK_TRUE(t.has_frames());
  std::uint32_t k = 99;
  CHECK_TRUE(t.find_frame(7, k));
  LONGS_EQUAL(1, k);
  CHECK_FALSE(t.find_frame(6, k));
  CHECK_TRUE(t.has_column("u_px"));
  CHECK_FALSE(t.has_column("v_px"));       // named, not in the header
  CHECK_FALSE(t.has_column("x_probe_m"));  // not named at load
  DOUBLES_EQUAL(300.25, t.value(1, "u_px"), 0.0);
  DOUBLES_EQUAL(0.75, t.value(1, "frac_inside"), 0.0);
  CHECK_TRUE(std::isnan(t.value(1, "v_px")));
  CHECK_TRUE(std::isnan(t.value(2, "u_px")));
}

TEST(Truth, RowsOfAnotherWidthBadFramesAndNoRowsAreNamed) {
  const std::string p = std::string(AARVIS_TEST_TMP) + "/truth_rows.csv";
  io::ErrorText err;
  {
    std::ofstream o(p);
    o << "frame,t_s,x_probe_m,y_probe_m,z_probe_m\n0,0,1,2,3\n1,0.016,1,2\n";
  }
  sim::TruthTable t;
  CHECK_TRUE(t.read(p.c_str(), err) == sim::TruthLoad::Error);
  STRCMP_CONTAINS("truth_rows.csv:3: 4 fields, the header has 5", err.c_str());
  {
    std::ofstream o(p);
    o << "frame,t_s,x_probe_m,y_probe_m,z_probe_m\n0,0,1,2,abc\n";
  }
  CHECK_TRUE(t.read(p.c_str(), err) == sim::TruthLoad::Error);
  STRCMP_CONTAINS(":2: column 'z_probe_m': 'abc' is not a number", err.c_str());
  {
    std::ofstream o(p);
    o << "frame,t_s,x_probe_m,y_probe_m,z_probe_m\n1.5,0,1,2,3\n";
  }
  CHECK_TRUE(t.read(p.c_str(), err) == sim::TruthLoad::Error);
  STRCMP_CONTAINS(":2: frame '1.5' is not a frame index", err.c_str());
  {
    std::ofstream o(p);
    o << "frame,t_s,x_probe_m,y_probe_m,z_probe_m\n";
  }
  CHECK_TRUE(t.read(p.c_str(), err) == sim::TruthLoad::NoRows);
  CHECK_FALSE(t.load(p.c_str(), err));
  STRCMP_CONTAINS("no rows", err.c_str());
  LONGS_EQUAL(0, t.rows());
}

// Issue 19 item 10: a repeated frame used to replace the first row's truth
// silently, and every cell went through bare strtod (hex, underflow to 0).
TEST(Truth, RepeatedFramesOutOfRangeFramesAndNumbersAreNamed) {
  const std::string p = std::string(AARVIS_TEST_TMP) + "/truth_range.csv";
  const char* header = "frame,t_s,x_probe_m,y_probe_m,z_probe_m\n";
  const auto refuses = [&](const char* rows, const char* message) {
    {
      std::ofstream o(p);
      o << header << rows;
    }
    sim::TruthTable t;
    io::ErrorText err;
    CHECK_TEXT(t.read(p.c_str(), err) == sim::TruthLoad::Error, rows);
    STRCMP_CONTAINS("truth_range.csv:", err.c_str());
    STRCMP_CONTAINS(message, err.c_str());
  };
  refuses("0,0,1,2,3\n1,0.016,1,2,3\n1,0.033,9,9,9\n", ":4: frame 1 repeats (first on line 3)");
  refuses("4294967296,0,1,2,3\n", ":2: frame '4294967296' is not a frame index");
  refuses("99999999999999999999,0,1,2,3\n", ":2: frame '99999999999999999999' is not");
  refuses("-1,0,1,2,3\n", ":2: frame '-1' is not a frame index");
  refuses("0x10,0,1,2,3\n", ":2: frame '0x10' is not a frame index");
  refuses("1e3,0,1,2,3\n", ":2: frame '1e3' is not a frame index");
  refuses("0,0,0x1p3,2,3\n", ":2: column 'x_probe_m': '0x1p3' is not a number");
  refuses("0,0,1,1e-400,3\n", ":2: column 'y_probe_m': '1e-400' is not a number");
  refuses("0,0,1,2,1e400\n", ":2: column 'z_probe_m': '1e400' is not a number");
  refuses("0,0,1,2,inf\n", ":2: column 'z_probe_m': 'inf' is not a number");
  refuses("0,0.5,1,2,3\n1,0.25,1,2,3\n", ":3: column 't_s': time 0.25 is before the previous");

  // The largest frame index is still a frame.
  {
    std::ofstream o(p);
    o << header << "4294967295,0,1,2,3\n";
  }
  sim::TruthTable t;
  io::ErrorText err;
  CHECK_TEXT(t.load(p.c_str(), err), err.c_str());
  std::uint32_t k = 9;
  CHECK_TRUE(t.find_frame(4294967295U, k));
  LONGS_EQUAL(0, k);
}
