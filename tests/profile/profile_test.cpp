#include "drivecal/profile/profile.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <tuple>

#include "drivecal/core/error.hpp"

namespace drivecal::profile {
namespace {

using Complex = std::complex<double>;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

TEST(AxisProfile, EvaluatesTheModalSumOfEquationFour) {
  AxisProfile a;
  a.modes = {{40.0, 0.05, 6.3e4, 0.0}, {175.0, 0.08, -1.0e5, 25.0}};
  a.direct_term = 0.01;
  const double f = 52.0;
  const Complex s(0.0, kTwoPi * f);
  Complex expected = 0.01;
  for (const Mode& m : a.modes) {
    const double w = kTwoPi * m.frequency_hz;
    expected += (m.residue + m.residue_s * s) / (s * s + 2.0 * m.damping_ratio * w * s + w * w);
  }
  EXPECT_NEAR(std::abs(a.disturbance_frf(f) - expected), 0.0, 1e-15);
  // Static limit: Σ α/ω² + direct term.
  const double static_gain =
      6.3e4 / std::pow(kTwoPi * 40.0, 2) - 1.0e5 / std::pow(kTwoPi * 175.0, 2) + 0.01;
  EXPECT_NEAR(a.disturbance_frf(0.0).real(), static_gain, 1e-14);
  EXPECT_EQ(a.disturbance_frf(0.0).imag(), 0.0);
}

TEST(Compensator, FrequencyResponseIsTheDiscreteTransferFunction) {
  // A first-order section: H(z) = c·b/(z − a) + d.
  Compensator c;
  c.sample_time_s = 1e-3;
  c.A = Eigen::MatrixXd::Constant(1, 1, 0.9);
  c.B = Eigen::MatrixXd::Constant(1, 1, 0.5);
  c.C = Eigen::MatrixXd::Constant(1, 1, 2.0);
  c.D = Eigen::MatrixXd::Constant(1, 1, 0.1);
  for (double f : {0.0, 10.0, 123.0, 499.0}) {
    const Complex z = std::exp(Complex(0.0, kTwoPi * f * 1e-3));
    EXPECT_NEAR(std::abs(c.frequency_response(f) - (1.0 / (z - 0.9) + 0.1)), 0.0, 1e-12) << f;
  }
  EXPECT_NEAR(c.frequency_response(0.0).real(), 10.1, 1e-12);
}

TEST(AxisProfile, FrictionForNegativeVelocityFallsBackToTheCommonSet) {
  AxisProfile a;
  a.friction.coulomb_Nm = 0.6;
  EXPECT_EQ(a.directional_friction().negative.coulomb_Nm, 0.6);
  a.friction_negative = a.friction;
  a.friction_negative->coulomb_Nm = 0.7;
  EXPECT_EQ(a.directional_friction().negative.coulomb_Nm, 0.7);
  EXPECT_EQ(a.directional_friction().positive.coulomb_Nm, 0.6);
}

TEST(Profile, NamesTheAxesPresentWhenAnAxisIsMissing) {
  Profile p;
  p.axes["X"] = AxisProfile{};
  p.axes["Y"] = AxisProfile{};
  try {
    p.axis("Z");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("no axis 'Z'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("X, Y"));
  }
}

TEST(Profile, ValidationNamesTheFirstViolatedFieldOfAStructBuiltInCode) {
  Profile p;
  AxisProfile a;
  a.torque_constant_Nm_per_A = 1.2;
  a.screw_lead_mm = 10.0;
  a.efficiency = 0.9;
  a.inertia_kgm2 = 0.004;
  a.compensator.A = Eigen::MatrixXd::Constant(2, 2, 0.1);
  a.compensator.B = Eigen::MatrixXd::Constant(2, 1, 1.0);
  a.compensator.C = Eigen::MatrixXd::Constant(1, 2, 1.0);
  a.compensator.D = Eigen::MatrixXd::Constant(1, 1, 1.0);
  p.axes["X"] = a;
  EXPECT_NO_THROW(p.validate("built"));
  p.axes["X"].compensator.C = Eigen::MatrixXd::Constant(1, 3, 1.0);
  try {
    p.validate("built");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("built: field 'axes.X.compensator.C'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("expected 1×2"));
  }
  p.axes["X"].compensator.C = Eigen::MatrixXd::Constant(1, 2, 1.0);
  p.axes["X"].modes.push_back({std::nan(""), 0.05, 1.0, 0.0});
  EXPECT_THROW(p.validate("built"), InputError);
  p.axes["X"].modes.clear();
  // The constant load torque (extension): finite, its standard deviation ≥ 0.
  p.axes["X"].load_torque_Nm = -1.5;  // a load toward the positive end: allowed
  p.axes["X"].load_torque_std_Nm = 0.01;
  EXPECT_NO_THROW(p.validate("built"));
  for (const auto& [field, bad] : {std::pair<const char*, double>{"load_torque_Nm", INFINITY},
                                   std::pair<const char*, double>{"load_torque_std_Nm", -0.1}}) {
    AxisProfile& x = p.axes["X"];
    const auto keep = std::pair{x.load_torque_Nm, x.load_torque_std_Nm};
    (std::string(field) == "load_torque_Nm" ? x.load_torque_Nm : x.load_torque_std_Nm) = bad;
    try {
      p.validate("built");
      ADD_FAILURE() << field << " accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(std::string("field 'axes.X.") + field + "'"));
    }
    std::tie(x.load_torque_Nm, x.load_torque_std_Nm) = keep;
  }
}

}  // namespace
}  // namespace drivecal::profile
