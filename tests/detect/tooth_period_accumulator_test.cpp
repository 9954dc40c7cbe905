// Tooth periods cut by the measured spindle angle (docs/detection.md, "Tooth periods").
#include "drivecal/detect/tooth_period_accumulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "drivecal/core/error.hpp"

namespace drivecal::detect {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;

// A load that is 10 for the first quarter of every tooth period after angle `start` and 0
// elsewhere: with 4 teeth, one narrow pass per period.
DetectorSample sample_at(double t, double angle, int flutes, double pass_start, double load) {
  DetectorSample s;
  s.t_s = t;
  s.flutes = flutes;
  s.tool = 1;
  s.spindle_angle_rad = angle;
  s.spindle_speed_rad_per_s = 100.0;
  const double pitch = kTwoPi / flutes;
  double u = std::fmod(angle - pass_start, pitch);
  if (u < 0.0) u += pitch;
  s.torque_valid = true;
  s.torque_Nm = u < 0.25 * pitch ? load : 0.0;
  s.reference.located = true;
  s.reference.engaged = true;
  s.reference.mean_torque_Nm = load / 4.0;
  return s;
}

TEST(ToothPeriodAccumulator, PutsEachToothPassWhollyIntoOnePeriod) {
  for (double pass_start : {0.1, 0.7, 1.3, 2.9}) {
    ToothPeriodAccumulator acc;
    const int flutes = 4;
    const double dt = 1e-4, omega = 100.0;
    int boundaries = 0;
    for (int k = 0; k < 20000; ++k) {
      const double angle = omega * k * dt + 0.3;
      if (acc.push(sample_at(k * dt, angle, flutes, pass_start, 10.0), 0.0)) {
        ++boundaries;
        if (acc.available() >= 4) {
          for (int i = 0; i < 4; ++i) {
            // Every period holds a whole pass: its mean is a quarter of the pass's load.
            EXPECT_NEAR(acc.period(i).measured_torque_Nm, 2.5, 0.35)
                << "pass_start " << pass_start << " period " << i << " k " << k;
            EXPECT_TRUE(acc.period(i).all_engaged);
            EXPECT_NEAR(acc.period(i).virtual_torque_Nm, 2.5, 1e-12);
          }
        }
      }
    }
    // 20000 samples at 100 rad/s: 200 rad, 4 periods per 2π: about 127 boundaries.
    EXPECT_NEAR(boundaries, 200.0 / (kTwoPi / 4.0), 3.0);
  }
}

TEST(ToothPeriodAccumulator, UnwrapsAWrappedAngleLikeAContinuousOne) {
  ToothPeriodAccumulator a, b;
  const double dt = 1e-4, omega = 150.0;
  int ba = 0, bb = 0;
  for (int k = 0; k < 10000; ++k) {
    const double angle = omega * k * dt + 2.0;
    const double wrapped = std::fmod(angle, kTwoPi);
    const bool x = a.push(sample_at(k * dt, angle, 3, 0.5, 4.0), 0.0);
    const bool y = b.push(sample_at(k * dt, wrapped, 3, 0.5, 4.0), 0.0);
    EXPECT_EQ(x, y);
    ba += x;
    bb += y;
    if (x && a.available() > 0) {
      EXPECT_DOUBLE_EQ(a.period(0).measured_torque_Nm, b.period(0).measured_torque_Nm);
      EXPECT_EQ(a.period(0).tooth, b.period(0).tooth);
    }
  }
  EXPECT_EQ(ba, bb);
  EXPECT_GT(ba, 60);
}

TEST(ToothPeriodAccumulator, RestartsAfterAGapInTime) {
  ToothPeriodAccumulator acc;
  const double dt = 1e-4, omega = 100.0;
  for (int k = 0; k < 5000; ++k) acc.push(sample_at(k * dt, omega * k * dt, 2, 0.0, 1.0), 0.0);
  EXPECT_GT(acc.period_count(), 10);
  const auto restarts = acc.restarts();
  acc.push(sample_at(5000 * dt + 0.1, 1.0, 2, 0.0, 1.0), 0.0);  // 0.1 s later
  EXPECT_EQ(acc.restarts(), restarts + 1);
  EXPECT_EQ(acc.available(), 0);
  EXPECT_EQ(acc.period_count(), 0);
}

TEST(ToothPeriodAccumulator, SubtractsTheTorqueOffsetAndScalesTheReferenceToTheOverride) {
  ToothPeriodAccumulator acc;
  const double dt = 1e-4, omega = 100.0;
  bool seen = false;
  for (int k = 0; k < 5000; ++k) {
    DetectorSample s = sample_at(k * dt, omega * k * dt, 2, 0.0, 0.0);
    s.torque_Nm = 3.0;
    s.reference.mean_torque_Nm = 2.0;
    s.reference.torque_gain_Nm_per_m = 5000.0;  // N·m per m of f_t
    s.reference.feed_per_tooth_m = 1e-4;
    s.feed_override = 0.5;  // 2 + 5000·(−0.5)·1e-4 = 1.75
    if (acc.push(s, 0.5) && acc.available() > 0) {
      EXPECT_NEAR(acc.period(0).measured_torque_Nm, 2.5, 1e-12);
      EXPECT_NEAR(acc.period(0).virtual_torque_Nm, 1.75, 1e-12);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
}

TEST(ToothPeriodAccumulatorOptions, RejectsBinsOutsideTheRangeNamingTheField) {
  ToothPeriodAccumulatorOptions o;
  o.bins_per_tooth = 0;
  try {
    ToothPeriodAccumulator acc(o);
    FAIL() << "accepted 0 bins";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "periods.bins_per_tooth");
  }
}

}  // namespace
}  // namespace drivecal::detect
