// Level-crossing reconstruction of a quantised angle (level_crossing.hpp).
#include "drivecal/identify/level_crossing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace drivecal::identify {
namespace {

constexpr double kCount = 1e-4;  // q, the record's resolution

double quantise(double x) { return std::round(x / kCount) * kCount; }

TEST(LevelCrossing, ReconstructsASlowRampWithinATenthOfACountWhereTheStaircaseIsOffByHalf) {
  // One count per 10.3 samples: the staircase is off by up to q/2, the crossings by at most the
  // half-sample uncertainty of each crossing time (0.05 q).
  std::vector<double> truth, recorded;
  for (int k = 0; k < 400; ++k) {
    truth.push_back(kCount * (0.37 + k / 10.3));
    recorded.push_back(quantise(truth.back()));
  }
  const std::vector<double> r = level_crossing_interpolation(recorded);
  ASSERT_EQ(r.size(), recorded.size());
  double worst_recorded = 0.0, worst_reconstructed = 0.0;
  for (std::size_t k = 20; k + 20 < r.size(); ++k) {
    worst_recorded = std::max(worst_recorded, std::abs(recorded[k] - truth[k]));
    worst_reconstructed = std::max(worst_reconstructed, std::abs(r[k] - truth[k]));
  }
  EXPECT_GT(worst_recorded, 0.4 * kCount);
  EXPECT_LT(worst_reconstructed, 0.1 * kCount);
}

TEST(LevelCrossing, KeepsEverySampleInsideTheCellOfItsRecordedLevel) {
  // Slow sinusoidal reversals of 2.3 counts and a fast ramp with jumps of several counts.
  std::vector<double> recorded;
  for (int k = 0; k < 2000; ++k) {
    recorded.push_back(quantise(2.3 * kCount * std::sin(2.0 * std::numbers::pi * k / 500.0)));
  }
  for (int k = 0; k < 200; ++k) recorded.push_back(quantise(kCount * 3.7 * k));
  const std::vector<double> r = level_crossing_interpolation(recorded);
  for (std::size_t k = 0; k < r.size(); ++k) {
    EXPECT_LE(std::abs(r[k] - recorded[k]), 0.5 * kCount * (1.0 + 1e-9)) << "sample " << k;
  }
}

TEST(LevelCrossing, BulgesIntoTheLevelOfATurningPoint) {
  // Up into level 3 and back out through the same boundary: the reconstruction leaves the
  // boundary (2.5 q) towards the level, as the angle did, instead of resting on it.
  std::vector<double> truth, recorded;
  for (int k = 0; k < 300; ++k) {
    truth.push_back(kCount * (2.9 - 2.5e-4 * (k - 150) * (k - 150)));
    recorded.push_back(quantise(truth.back()));
  }
  const std::vector<double> r = level_crossing_interpolation(recorded);
  EXPECT_GT(r[150], 2.6 * kCount);
  EXPECT_LE(r[150], 3.5 * kCount);
  EXPECT_LT(std::abs(r[150] - truth[150]), 0.3 * kCount);
}

TEST(LevelCrossing, KeepsSamplesOfFastMotionAndRecordsWithoutSteps) {
  std::vector<double> fast;
  for (int k = 0; k < 50; ++k) fast.push_back(quantise(kCount * 2.6 * k));
  EXPECT_EQ(level_crossing_interpolation(fast), fast);
  const std::vector<double> constant(30, 5 * kCount);
  EXPECT_EQ(level_crossing_interpolation(constant), constant);
  EXPECT_TRUE(level_crossing_interpolation(std::vector<double>{}).empty());
}

TEST(LevelCrossing, CountsRepeatedSamplesOnlyInsideTheRanges) {
  const std::vector<double> x = {0, 0, 0, 1, 2, 3, 3, 4, 5, 6};
  const std::vector<SampleRange> all = {{0, 10}};
  EXPECT_DOUBLE_EQ(repeated_sample_fraction(x, all), 3.0 / 9.0);
  const std::vector<SampleRange> moving = {{3, 6}, {7, 10}};
  EXPECT_DOUBLE_EQ(repeated_sample_fraction(x, moving), 0.0);
  EXPECT_DOUBLE_EQ(repeated_sample_fraction(x, {}), 0.0);
}

}  // namespace
}  // namespace drivecal::identify
