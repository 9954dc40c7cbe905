#include "plot_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace drivecal::report::detail {
namespace {

TEST(PlotSupport, LogGridIsGeometricWithExactEnds) {
  const std::vector<double> g = log_grid(1.0, 1000.0, 4);
  ASSERT_EQ(g.size(), 4u);
  EXPECT_DOUBLE_EQ(g[0], 1.0);
  EXPECT_NEAR(g[1], 10.0, 1e-12);
  EXPECT_NEAR(g[2], 100.0, 1e-10);
  EXPECT_DOUBLE_EQ(g[3], 1000.0);
}

TEST(PlotSupport, DecadeRangeEnclosesTheValues) {
  const Range r = decade_range(1.5, 480.0);
  EXPECT_DOUBLE_EQ(r.min, 1.0);
  EXPECT_DOUBLE_EQ(r.max, 1000.0);
  const Range one = decade_range(10.0, 10.0);
  EXPECT_DOUBLE_EQ(one.min, 10.0);
  EXPECT_DOUBLE_EQ(one.max, 100.0);
}

TEST(PlotSupport, LogRangeLeavesAMarginAndKeepsADecadeInside) {
  const Range r = log_range(0.01, 10.0);  // 3 decades: 0.15 decade margins
  EXPECT_NEAR(std::log10(r.min), -2.15, 1e-12);
  EXPECT_NEAR(std::log10(r.max), 1.15, 1e-12);
  const Range narrow = log_range(2.0, 3.0);  // no decade tick inside: whole decade
  EXPECT_DOUBLE_EQ(narrow.min, 1.0);
  EXPECT_DOUBLE_EQ(narrow.max, 10.0);
}

TEST(PlotSupport, PhaseWrapIsBrokenByNan) {
  std::vector<double> x, y;
  break_at_jumps({1, 2, 3, 4}, {170, 179, -179, -170}, 180.0, x, y);
  ASSERT_EQ(x.size(), 5u);
  EXPECT_TRUE(std::isnan(x[2]) && std::isnan(y[2]));
  EXPECT_EQ(y[3], -179);
}

TEST(PlotSupport, GapsInATimeSeriesStartNewStrokes) {
  const std::vector<double> t = {0.0, 0.001, 0.002, 0.003, 1.0, 1.001, 1.002};
  const std::vector<bool> s = gap_starts(t);
  const std::vector<bool> expected = {false, false, false, false, true, false, false};
  EXPECT_EQ(s, expected);
  const std::vector<double> v = with_breaks({1, 2, 3, 4, 5, 6, 7}, s);
  ASSERT_EQ(v.size(), 8u);
  EXPECT_TRUE(std::isnan(v[4]));
  EXPECT_EQ(v[5], 5);
}

TEST(PlotSupport, FormatsWithSignificantDigitsAndShortExponents) {
  EXPECT_EQ(fmt(298.7), "299");
  EXPECT_EQ(fmt(9.81), "9.81");
  EXPECT_EQ(fmt(0.00412), "0.00412");
  EXPECT_EQ(fmt(0.000412), "4.12e-4");  // no "e-04"
  EXPECT_EQ(fmt(-2.0e4, 2), "-20000");
  EXPECT_EQ(fmt(12345.0), "12300");
  EXPECT_EQ(fmt(2.5e5), "2.50e5");
  EXPECT_EQ(fmt(9.996e-5), "1.00e-4");  // rounding moves to the next decade
  EXPECT_EQ(fmt(0.0), "0");
  EXPECT_EQ(fmt(identify::Estimate{2.0e4, 3.0e3}), "20000 ± 3000");
  EXPECT_EQ(fmt(identify::Estimate{0.004, 2e-5}), "0.004 ± 2.0e-5");
  EXPECT_EQ(fmt(identify::Estimate{0.41234, 0.0031}), "0.4123 ± 0.0031");
  EXPECT_EQ(fmt(identify::Estimate{1.0, std::numeric_limits<double>::infinity()}), "1 ± ∞");
}

}  // namespace
}  // namespace drivecal::report::detail
