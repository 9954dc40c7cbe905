// The data preparation of the run plots: path length, interpolation, the min/max envelope.
#include "run_series.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace drivecal::runreport::detail {
namespace {

TEST(RunSeries, PathLengthAddsStraightSegmentsAndHoldsOverGaps) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> x = {0.0, 3.0, nan, 3.0, 3.0};
  const std::vector<double> y = {0.0, 4.0, nan, 4.0, 4.0};
  const std::vector<double> z = {0.0, 0.0, nan, 0.0, 2.0};
  const std::vector<double> s = path_length(x, y, z);
  ASSERT_EQ(s.size(), 5U);
  EXPECT_DOUBLE_EQ(s[1], 5.0);
  EXPECT_DOUBLE_EQ(s[2], 5.0);
  EXPECT_DOUBLE_EQ(s[3], 5.0);
  EXPECT_DOUBLE_EQ(s[4], 7.0);
}

TEST(RunSeries, InterpolatesLinearlyAndClampsAtTheEnds) {
  const std::vector<double> t = {0.0, 1.0, 2.0};
  const std::vector<double> v = {0.0, 10.0, 30.0};
  EXPECT_DOUBLE_EQ(interpolate(t, v, 0.5), 5.0);
  EXPECT_DOUBLE_EQ(interpolate(t, v, 1.5), 20.0);
  EXPECT_DOUBLE_EQ(interpolate(t, v, -1.0), 0.0);
  EXPECT_DOUBLE_EQ(interpolate(t, v, 9.0), 30.0);
  EXPECT_TRUE(std::isnan(interpolate({}, {}, 1.0)));
}

TEST(RunSeries, EnvelopeKeepsThePeaksOfALongSeries) {
  std::vector<double> x(100000), y(100000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = static_cast<double>(i);
    y[i] = std::sin(0.01 * static_cast<double>(i));
  }
  y[54321] = 7.0;  // one spike
  const auto [ex, ey] = envelope(x, y, 1000);
  EXPECT_LE(ex.size(), 1000U);
  double peak = 0.0;
  for (double v : ey) peak = std::max(peak, v);
  EXPECT_EQ(peak, 7.0);
  for (std::size_t i = 1; i < ex.size(); ++i) ASSERT_LE(ex[i - 1], ex[i]);
  const auto [sx, sy] = envelope({1.0, 2.0}, {3.0, 4.0}, 1000);
  EXPECT_EQ(sx.size(), 2U);
}

}  // namespace
}  // namespace drivecal::runreport::detail
