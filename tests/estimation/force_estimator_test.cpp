// ForceEstimator: three feed axes, the spindle and the kinematic mapping.
#include "drivecal/estimation/force_estimator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "drivecal/core/error.hpp"
#include "drivecal/physics/lugre.hpp"
#include "estimation/estimation_fixture.hpp"

namespace drivecal::estimation {
namespace {

namespace fx = drivecal::estimation::testing;
constexpr double kRate = 10000.0, kT = 1.0 / kRate;
constexpr double kPi = std::numbers::pi;

std::string where_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.where();
  }
  return "(no InputError)";
}

// Each axis simulated with its own load and motion: the tool-tip force has one axis per
// component, and the estimate of each axis is that of its AxisForceEstimator.
TEST(ForceEstimator, GivesTheCartesianForceOnTheWorkpieceOneAxisPerComponent) {
  const profile::Profile p = fx::three_axis_profile(kRate);
  const char* names[] = {"X", "Y", "Z"};
  const double level_Nm[] = {0.8, -1.2, 2.0}, velocity[] = {20.0, -10.0, 0.0};
  std::vector<fx::PlantRecord> records;
  for (int k = 0; k < 3; ++k) {
    fx::PlantInputs in;
    const double level = level_Nm[k], v = velocity[k];
    in.load_torque_Nm = [level](double t) { return t < 0.05 ? 0.0 : level; };
    in.velocity_rad_per_s = [v](double) { return v; };
    in.acceleration_rad_per_s2 = [](double) { return 0.0; };
    records.push_back(fx::simulate_axis(p.axis(names[k]), kRate, 4000, in));
  }
  ForceEstimatorOptions o;
  ForceEstimator estimator(p, o);
  ForceEstimator flipped(p, o, std::make_unique<CartesianKinematics>(std::array{1.0, -1.0, 1.0}));
  for (std::size_t i = 0; i < 4000; ++i) {
    ScopeSample s;
    for (int k = 0; k < 3; ++k) {
      s.axes[k] = {records[k].current_A[i], records[k].velocity_rad_per_s[i], {}};
    }
    const ForceEstimate& e = estimator.step(s);
    const ForceEstimate& f = flipped.step(s);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(e.tool_tip_force_N(k), e.axes[k].force_N);
      ASSERT_EQ(e.tool_tip_uncompensated_force_N(k), e.axes[k].uncompensated_force_N);
      ASSERT_EQ(f.tool_tip_force_N(k), (k == 1 ? -1.0 : 1.0) * e.axes[k].force_N);
    }
    if (i == 3999) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(e.tool_tip_force_N(k), records[k].load_force_N[i],
                    1e-4 * std::abs(records[k].load_force_N[i]))
            << names[k];
      }
    }
  }
  EXPECT_FALSE(estimator.step(ScopeSample{}).has_spindle);
}

// The spindle from its current: T_s = K_t·i − J·dω/dt − T_f at 2000 rev/min in both directions,
// with load steps and a speed change (nominal acceleration given).
TEST(ForceEstimator, EstimatesTheSpindleTorqueFromItsCurrent) {
  SpindleParameters sp;
  sp.torque_constant_Nm_per_A = 0.9;
  sp.inertia_kgm2 = 0.012;
  physics::LuGreParameters bearing;
  bearing.coulomb_Nm = 0.4;
  bearing.static_Nm = 0.5;
  bearing.stribeck_velocity_rad_s = 2.0;
  bearing.viscous_Nms_per_rad = 0.004;
  sp.friction = bearing;
  for (const double direction : {1.0, -1.0}) {
    SpindleTorqueEstimator estimator(sp, kRate);
    double worst = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const double t = k * kT;
      // 2000 rev/min, then a ramp to 2500 over 0.5 s.
      const double accel = (t > 1.0 && t < 1.5) ? 500.0 * 2 * kPi / 60.0 / 0.5 : 0.0;
      const double omega =
          direction * (2000.0 + 500.0 * std::clamp((t - 1.0) / 0.5, 0.0, 1.0)) * 2 * kPi / 60.0;
      const double cutting = direction * (t < 0.4 ? 0.0 : (t < 1.2 ? 12.0 : 4.0));
      const double friction = physics::steady_state_friction(bearing, omega);
      const double current =
          (cutting + *sp.inertia_kgm2 * direction * accel + friction) / sp.torque_constant_Nm_per_A;
      const SpindleEstimate e = estimator.step({current, omega, direction * accel});
      if (k > 0) worst = std::max(worst, std::abs(e.load_torque_Nm - cutting));
      ASSERT_NEAR(e.resisting_torque_Nm, std::abs(cutting), 1e-6) << t;
    }
    EXPECT_LT(worst, 1e-6) << direction;
  }
  // Without inertia and friction: the plain K_t·i.
  SpindleParameters plain;
  plain.torque_constant_Nm_per_A = 0.9;
  SpindleTorqueEstimator simple(plain, kRate);
  const SpindleEstimate e = simple.step({10.0, 200.0, std::nullopt});
  EXPECT_DOUBLE_EQ(e.load_torque_Nm, 9.0);
  EXPECT_DOUBLE_EQ(e.friction_torque_Nm, 0.0);
}

TEST(ForceEstimator, RefusesAStreamAtAnotherRateThanTheProfile) {
  const profile::Profile p = fx::three_axis_profile(kRate);
  ForceEstimatorOptions o;
  o.sample_rate_hz = 5000.0;
  EXPECT_EQ(where_of([&] { ForceEstimator(p, o, nullptr, "machine.json"); }),
            "machine.json: field 'sample_rate_hz'");
}

TEST(ForceEstimator, RefusesAnAxisTheProfileDoesNotHave) {
  const profile::Profile p = fx::three_axis_profile(kRate);
  ForceEstimatorOptions o;
  o.axis_names = {"X", "Y", "W"};
  EXPECT_EQ(where_of([&] { ForceEstimator(p, o); }), "profile: field 'axes.W'");
}

TEST(ForceEstimator, RefusesKinematicsForAnotherNumberOfAxes) {
  const profile::Profile p = fx::three_axis_profile(kRate);
  ForceEstimatorOptions o;
  o.axis_names = {"X", "Y"};
  EXPECT_EQ(where_of([&] { ForceEstimator(p, o); }), "kinematics");
  EXPECT_EQ(where_of([] { CartesianKinematics k({1.0, 0.0, 1.0}); }), "kinematics.signs[1]");
}

TEST(ForceEstimator, RefusesInvalidSpindleParametersNamingTheField) {
  const profile::Profile p = fx::three_axis_profile(kRate);
  ForceEstimatorOptions o;
  o.spindle = SpindleParameters{};
  EXPECT_EQ(where_of([&] { ForceEstimator(p, o); }), "options.spindle.torque_constant_Nm_per_A");
}

}  // namespace
}  // namespace drivecal::estimation
