// TraverseMonitor: the plateau, the position and the travel left, from synthetic velocity and
// position records of a traverse (ramp up, constant feed, reversal).

#include "drivecal/acquire/traverse_monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "drivecal/core/error.hpp"

namespace drivecal::acquire {
namespace {

constexpr double kFs = 10000.0;
constexpr double kLead_mm = 10.0;
constexpr double kFeed_mm_per_s = 1000.0 / 60.0;
const double kOmega = 2.0 * std::numbers::pi * kFeed_mm_per_s / kLead_mm;

TraverseMonitorOptions options() {
  TraverseMonitorOptions o;
  o.sample_rate_hz = kFs;
  o.commanded_motor_speed_rad_per_s = kOmega;
  o.lead_mm = kLead_mm;
  o.low_mm = -100.0;
  o.high_mm = 100.0;
  o.start_mm = 60.0;
  return o;
}

// Velocity of a traverse that starts at rest at t = 0, ramps to +Ω in 0.05 s, runs, and at
// t_reverse ramps to −Ω over 0.1 s; encoder-like noise.
struct Traverse {
  double t_reverse_s = 2.0;
  std::mt19937_64 rng{3};
  std::normal_distribution<double> noise{0.0, 0.05};
  double operator()(double t) {
    double v = t < 0.05 ? kOmega * t / 0.05 : kOmega;
    if (t > t_reverse_s) v = kOmega * (1.0 - 2.0 * std::min(1.0, (t - t_reverse_s) / 0.1));
    return v + noise(rng);
  }
};

TEST(TraverseMonitor, FindsThePlateauAndTheTravelLeftFromTheVelocityAlone) {
  TraverseMonitor m(options());
  Traverse traverse;
  double position = 60.0;
  for (int i = 0; i < static_cast<int>(1.0 * kFs); ++i) {
    const double v = traverse(i / kFs);
    position += v * kLead_mm / (2.0 * std::numbers::pi) / kFs;
    m.add(v, std::nullopt);
    if (i == 200) {
      EXPECT_FALSE(m.on_plateau());  // still accelerating at 20 ms
    }
  }
  ASSERT_TRUE(m.on_plateau());
  EXPECT_NEAR(m.plateau_s(), 1.0 - 0.06, 0.02);
  EXPECT_EQ(m.direction(), 1);
  EXPECT_NEAR(m.position_mm(), position, 1e-6);
  EXPECT_NEAR(m.position_mm(), 60.0 + kFeed_mm_per_s * (1.0 - 0.025), 0.05);
  EXPECT_NEAR(m.remaining_mm(), 100.0 - m.position_mm(), 1e-9);
  EXPECT_NEAR(m.remaining_s(), m.remaining_mm() / kFeed_mm_per_s, 1e-9);
  EXPECT_NEAR(m.time_s(), 1.0 - 1.0 / kFs, 1e-12);
}

TEST(TraverseMonitor, LeavesThePlateauAtAReversalAndFindsTheOtherDirection) {
  TraverseMonitor m(options());
  Traverse traverse;
  traverse.t_reverse_s = 0.5;
  bool left = false;
  for (int i = 0; i < static_cast<int>(1.2 * kFs); ++i) {
    m.add(traverse(i / kFs), std::nullopt);
    if (i / kFs > 0.52 && i / kFs < 0.6) left = left || !m.on_plateau();
  }
  EXPECT_TRUE(left);
  ASSERT_TRUE(m.on_plateau());
  EXPECT_EQ(m.direction(), -1);
  EXPECT_NEAR(m.plateau_s(), 1.2 - 0.6 - 0.01, 0.03);
  EXPECT_NEAR(m.remaining_mm(), m.position_mm() + 100.0, 1e-9);
}

TEST(TraverseMonitor, UsesTheRecordedPositionAndItsDirection) {
  TraverseMonitor m(options());
  Traverse traverse;
  // A motor mounted the other way round: positive motor velocity moves the axis toward negative.
  double position = 20.0;
  for (int i = 0; i < static_cast<int>(0.6 * kFs); ++i) {
    const double v = traverse(i / kFs);
    position -= v * kLead_mm / (2.0 * std::numbers::pi) / kFs;
    m.add(v, position);
  }
  ASSERT_TRUE(m.on_plateau());
  EXPECT_DOUBLE_EQ(m.position_mm(), position);
  EXPECT_EQ(m.direction(), -1);
  EXPECT_NEAR(m.remaining_mm(), position + 100.0, 1e-9);
}

TEST(TraverseMonitor, AtStandstillOrAtAnotherSpeedThereIsNoPlateau) {
  TraverseMonitor m(options());
  for (int i = 0; i < 5000; ++i) m.add(0.0, 10.0);
  EXPECT_FALSE(m.on_plateau());
  EXPECT_EQ(m.direction(), 0);
  EXPECT_EQ(m.remaining_mm(), 0.0);
  for (int i = 0; i < 5000; ++i) m.add(1.1 * kOmega, 10.0);  // 10 % too fast
  EXPECT_FALSE(m.on_plateau());
  for (int i = 0; i < 5000; ++i) m.add(1.01 * kOmega, 10.0);
  EXPECT_TRUE(m.on_plateau());
}

TEST(TraverseMonitor, ALostBlockRestartsThePlateauAndCarriesTheIntegratedPosition) {
  TraverseMonitor m(options());
  for (int i = 0; i < 5000; ++i) m.add(kOmega, std::nullopt);
  ASSERT_TRUE(m.on_plateau());
  const double before = m.position_mm();
  m.skip(1000);  // 0.1 s lost
  EXPECT_FALSE(m.on_plateau());
  EXPECT_NEAR(m.position_mm(), before + 0.1 * kFeed_mm_per_s, 1e-9);
  for (int i = 0; i < 1000; ++i) m.add(kOmega, std::nullopt);
  EXPECT_TRUE(m.on_plateau());
  EXPECT_LT(m.plateau_s(), 0.1);
}

TEST(TraverseMonitor, RejectsBadOptionsNamingTheField) {
  TraverseMonitorOptions o = options();
  o.commanded_motor_speed_rad_per_s = 0.0;
  try {
    TraverseMonitor m(o);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "TraverseMonitorOptions.commanded_motor_speed_rad_per_s");
  }
  o = options();
  o.high_mm = o.low_mm;
  EXPECT_THROW(TraverseMonitor{o}, InputError);
}

}  // namespace
}  // namespace drivecal::acquire
