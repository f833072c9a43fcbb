// Protection levels and reason codes (docs/integrity.md).
#include <cmath>
#include <cstring>

#include "aarvis/integrity/faults.hpp"
#include "aarvis/integrity/protection.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis::integrity;

TEST_GROUP(Protection){};

TEST(Protection, FloorAddsInQuadratureAndBiasLinearly) {
  IntegrityConfig c;
  c.k = 5.0;
  c.floor_m[0] = 0.03;
  c.floor_m[1] = 0.0;
  c.floor_m[2] = 0.0;
  const Eigen::Vector3d sigma(0.04, 0.01, 0.02);
  const Eigen::Vector3d pl = protection_level(sigma, Eigen::Vector3d(0.1, -0.2, 0.0), c);
  DOUBLES_EQUAL(5.0 * 0.05 + 0.1, pl[0], 1e-12);  // sqrt(0.04^2 + 0.03^2) = 0.05
  DOUBLES_EQUAL(5.0 * 0.01 + 0.2, pl[1], 1e-12);  // |bias|
  DOUBLES_EQUAL(5.0 * 0.02, pl[2], 1e-12);
}

TEST(Protection, AlertLimitOnEveryAxisAndNanFails) {
  IntegrityConfig c;
  c.alert_limit_m = 0.25;
  CHECK_TRUE(within_alert_limit(Eigen::Vector3d(0.25, 0.1, 0.0), c));
  CHECK_FALSE(within_alert_limit(Eigen::Vector3d(0.1, 0.1, 0.2501), c));
  CHECK_FALSE(within_alert_limit(Eigen::Vector3d(0.1, std::nan(""), 0.1), c));
}

TEST(Protection, ScaleBiasFollowsTheExtrinsic) {
  Eigen::Matrix3d r;
  r << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // probe x = camera z
  const Eigen::Vector3d b = scale_bias(-0.1, Eigen::Vector3d(0.5, -0.2, 7.0), r);
  DOUBLES_EQUAL(0.7, b[0], 1e-12);
  DOUBLES_EQUAL(0.05, b[1], 1e-12);
  DOUBLES_EQUAL(0.02, b[2], 1e-12);
}

TEST(Protection, ConfigRangesAreChecked) {
  IntegrityConfig c;
  CHECK_TRUE(valid_config(c));
  c.alert_limit_m = 0.0;
  CHECK_FALSE(valid_config(c));
  c = IntegrityConfig{};
  c.floor_m[1] = -0.1;
  CHECK_FALSE(valid_config(c));
  c = IntegrityConfig{};
  c.confirm_measurements = 0;
  CHECK_FALSE(valid_config(c));
}

TEST_GROUP(Faults){};

TEST(Faults, DescribeNamesEverySetBit) {
  char text[96];
  STRCMP_EQUAL("none", describe(0, text, sizeof text));
  STRCMP_EQUAL("appearance+innovation",
               describe(kFaultAppearance | kFaultInnovation, text, sizeof text));
  STRCMP_EQUAL("rim-unmonitored", describe(kInfoRimUnmonitored, text, sizeof text));
  CHECK_TRUE(has_fault(kFaultProtection));
  CHECK_FALSE(has_fault(kInfoRimUnmonitored | kInfoAppearanceUnmonitored));
}

TEST(Faults, DescribeTruncatesSafely) {
  char small[8];
  describe(kFaultAppearance | kFaultRimMismatch, small, sizeof small);
  CHECK(std::strlen(small) < sizeof small);
}
