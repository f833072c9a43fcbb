// The replay's integrity counts (docs/integrity.md): each region of the
// Stanford plot is counted from hand-made rows.
#include "integrity_report.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace aarvis::replay;

namespace {
FrameRow row(bool valid, double err_x, double pl_x, bool pl = true) {
  FrameRow r;
  r.measured = true;
  r.truth_valid = true;
  r.frac_inside = 1.0;
  r.centre_visible = 1;
  r.raw_valid = valid;
  r.pl_valid = pl;
  r.truth_m[0] = 5.0;
  r.raw_m[0] = 5.0 + err_x;
  r.pl_m[0] = pl_x;
  r.pl_m[1] = 0.02;
  r.pl_m[2] = 0.02;
  return r;
}
}  // namespace

TEST_GROUP(IntegrityReport){};

TEST(IntegrityReport, EveryRegionIsCounted) {
  std::vector<FrameRow> rows;
  rows.push_back(row(true, 0.01, 0.10));   // nominal
  rows.push_back(row(true, -0.12, 0.10));  // misleading
  rows.push_back(row(true, 0.30, 0.40));   // hazardous, within its (large) PL
  rows.push_back(row(false, 0.01, 0.30));  // unavailable
  rows.push_back(row(false, 0.60, 0.0, false));  // refused by a check, and rightly
  FrameRow no_truth = row(true, 0.0, 0.1);
  no_truth.truth_valid = false;
  rows.push_back(no_truth);
  const IntegrityCounts c = count_integrity(rows, 0.25);
  LONGS_EQUAL(5, c.with_truth);
  LONGS_EQUAL(3, c.valid);
  LONGS_EQUAL(2, c.nominal);  // the hazardous one is within its PL
  LONGS_EQUAL(1, c.misleading);
  LONGS_EQUAL(1, c.misleading_axis[0]);
  LONGS_EQUAL(1, c.hazardous);
  LONGS_EQUAL(1, c.unavailable);
  LONGS_EQUAL(1, c.refused);
  LONGS_EQUAL(1, c.refused_over_alert);
  LONGS_EQUAL(5, c.in_view);
  LONGS_EQUAL(3, c.available);
  DOUBLES_EQUAL(0.6, c.availability(), 1e-12);
  CHECK(format_integrity(c).find("hazardously misleading 1") != std::string::npos);
  CHECK(integrity_markdown(c).find("| valid, error above PL (misleading) | 1 ") !=
        std::string::npos);
}

namespace {
// A cycle's published estimate: DROGUE_POS at its instant against the truth
// there; the raw measurement is valid and exact, so only the output can fail.
FrameRow output_row(bool valid, double err_x, double pl_x) {
  FrameRow r = row(true, 0.0, 0.10);
  r.have_filt_pl = true;
  r.filtered_valid = valid;
  r.truth_send_valid = true;
  r.truth_send_m[0] = 5.2;
  r.filt_m[0] = 5.2 + err_x;
  r.filt_pl_m[0] = pl_x;
  r.filt_pl_m[1] = 0.02;
  r.filt_pl_m[2] = 0.02;
  return r;
}
}  // namespace

TEST(IntegrityReport, TheOutputIsJudgedOnItsOwnEstimatePlAndFlag) {
  std::vector<FrameRow> rows;
  rows.push_back(output_row(true, 0.01, 0.10));   // nominal
  rows.push_back(output_row(true, 0.27, 0.23));   // hazardous and misleading
  rows.push_back(output_row(false, 0.01, 0.30));  // not valid, PL above the limit
  FrameRow no_estimate = row(true, 0.0, 0.1);     // no filter yet: not an output cycle
  rows.push_back(no_estimate);
  const IntegrityCounts raw = count_integrity(rows, 0.25);
  LONGS_EQUAL(0, raw.misleading);  // the measurements are exact
  const IntegrityCounts out = count_output_integrity(rows, 0.25);
  LONGS_EQUAL(3, out.with_truth);
  LONGS_EQUAL(2, out.valid);
  LONGS_EQUAL(1, out.nominal);
  LONGS_EQUAL(1, out.misleading);
  LONGS_EQUAL(1, out.hazardous);
  LONGS_EQUAL(1, out.unavailable);
  LONGS_EQUAL(4, out.in_view);
  LONGS_EQUAL(2, out.available);
  CHECK(format_output_integrity(out).find("hazardously misleading 1") != std::string::npos);
  CHECK(output_integrity_markdown(out).find("(misleading) | 1 ") != std::string::npos);
}
