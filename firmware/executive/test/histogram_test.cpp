#include "aarvis/executive/histogram.hpp"

#include <CppUTest/TestHarness.h>

using aarvis::executive::DurationHistogram;

TEST_GROUP(Histogram){};

TEST(Histogram, QuantilesToTheBinEdgeAndExactMax) {
  DurationHistogram h(10);
  for (int i = 1; i <= 100; ++i) h.add(i * 10 - 5);  // 5, 15, ..., 995: one per bin
  LONGS_EQUAL(100, h.count());
  LONGS_EQUAL(995, h.max());
  LONGS_EQUAL(500, h.quantile(0.5));
  LONGS_EQUAL(990, h.quantile(0.99));
  LONGS_EQUAL(995, h.quantile(1.0));  // capped at the exact max
}

TEST(Histogram, OverflowBinKeepsTheMax) {
  DurationHistogram h(1);
  h.add(3);
  h.add(DurationHistogram::kBins * 5);
  LONGS_EQUAL(1, h.overflow());
  LONGS_EQUAL(DurationHistogram::kBins * 5, h.max());
  LONGS_EQUAL(DurationHistogram::kBins * 5, h.quantile(1.0));
  LONGS_EQUAL(4, h.quantile(0.5));
}

TEST(Histogram, NegativeValuesCountInTheFirstBin) {
  DurationHistogram h(100);
  h.add(-50);
  LONGS_EQUAL(1, h.bin(0));
  LONGS_EQUAL(0, h.quantile(0.5));  // clamped to 0, never negative
}
