#include "aarvis/sim/truth_table.hpp"

#include <CppUTest/TestHarness.h>

#include <fstream>
#include <string>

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
