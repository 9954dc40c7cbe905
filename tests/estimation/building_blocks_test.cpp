// The differentiator (A1)–(A3) and the compensator filter (K5) on their own.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>

#include "drivecal/core/error.hpp"
#include "drivecal/estimation/acceleration_differentiator.hpp"
#include "drivecal/estimation/compensator_filter.hpp"
#include "estimation/estimation_fixture.hpp"

namespace drivecal::estimation {
namespace {

namespace fx = drivecal::estimation::testing;
constexpr double kRate = 10000.0, kT = 1.0 / kRate;
constexpr double kPi = std::numbers::pi;

TEST(AccelerationDifferentiator, GivesTheAccelerationOfARampExactlyOnceSettled) {
  AccelerationDifferentiator d(kRate);
  double a = 0.0;
  for (int k = 0; k < 20000; ++k) a = d.step(3.0 + 250.0 * k * kT);
  EXPECT_NEAR(a, 250.0, 1e-9 * 250.0);
}

TEST(AccelerationDifferentiator, LagsAConstantJerkByItsGroupDelay) {
  AccelerationDifferentiator d(kRate);
  const double jerk = 5000.0;  // rad/s³
  double a = 0.0, t = 0.0;
  for (int k = 0; k < 20000; ++k) {
    t = k * kT;
    a = d.step(0.5 * jerk * t * t);
  }
  // Exact for a quadratic once the transient has gone: â = j·(t − τ).
  EXPECT_NEAR(a, jerk * (t - d.group_delay_s()), 1e-6 * jerk * t);
  EXPECT_NEAR(d.group_delay_s(), 1.0 / (kPi * 10.0), 0.02 / (kPi * 10.0));  // ≈ 1/(π f_a)
}

TEST(AccelerationDifferentiator, MatchesItsFrequencyResponseOnSines) {
  for (const double f : {1.0, 10.0, 40.0, 200.0}) {
    AccelerationDifferentiator d(kRate);
    std::vector<double> out;
    for (int k = 0; k < 30000; ++k) out.push_back(d.step(std::sin(2.0 * kPi * f * k * kT)));
    const auto fit = fx::fit_sine(out, kRate, f, 10000, 30000);
    const std::complex<double> h = d.frequency_response(f);
    // Input sin = cos(ωt − π/2): the output is |H| cos(ωt − π/2 + arg H).
    EXPECT_NEAR(fit.amplitude, std::abs(h), 1e-6 * std::abs(h)) << f;
    EXPECT_NEAR(std::remainder(fit.phase_rad - (std::arg(h) - kPi / 2), 2 * kPi), 0.0, 1e-6) << f;
  }
  // At 0 Hz it is the ideal differentiator j2πf; at the corner two poles give half the magnitude.
  AccelerationDifferentiator d(kRate);
  EXPECT_NEAR(std::abs(d.frequency_response(0.01)) / (2 * kPi * 0.01), 1.0, 1e-6);
  EXPECT_NEAR(std::abs(d.frequency_response(10.0)) / (2 * kPi * 10.0), 0.5, 0.01);
}

TEST(AccelerationDifferentiator, RejectsACornerAtOrAboveHalfTheSampleRate) {
  AccelerationDifferentiatorOptions o;
  o.filter_hz = 5000.0;
  try {
    AccelerationDifferentiator d(kRate, o, "axis.acceleration");
    FAIL() << "accepted a corner at the Nyquist frequency";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "axis.acceleration.filter_hz");
  }
}

profile::Compensator random_stable(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = g(rng);
  const double radius = Eigen::EigenSolver<Eigen::MatrixXd>(A).eigenvalues().cwiseAbs().maxCoeff();
  profile::Compensator c;
  c.A = A * (0.95 / radius);
  c.B.resize(n, 1);
  c.C.resize(1, n);
  for (int i = 0; i < n; ++i) {
    c.B(i, 0) = g(rng);
    c.C(0, i) = g(rng);
  }
  c.D = Eigen::MatrixXd::Constant(1, 1, 0.3);
  return c;
}

TEST(CompensatorFilter, StepsTheContractsStateSpaceEquations) {
  const profile::Compensator c = random_stable(9, 7);
  CompensatorFilter filter(c, "test", "compensator");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(9);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const double u = g(rng);
    const double y = (c.C * x)(0) + c.D(0, 0) * u;  // y[k] = C x[k] + D u[k]
    x = c.A * x + c.B * u;                          // x[k+1] = A x[k] + B u[k]
    ASSERT_NEAR(filter.step(u), y, 1e-12 * (1.0 + std::abs(y))) << k;
  }
}

TEST(CompensatorFilter, SteadyStateStartGivesTheGainAtZeroHertz) {
  const profile::Compensator c = random_stable(6, 11);
  CompensatorFilter filter(c, "test", "compensator");
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(6, 6);
  const double dc = (c.C * (I - c.A).inverse() * c.B)(0, 0) + c.D(0, 0);
  EXPECT_NEAR(filter.dc_gain(), dc, 1e-12 * std::abs(dc));
  filter.set_steady_state(2.5);
  for (int k = 0; k < 100; ++k) ASSERT_NEAR(filter.step(2.5), 2.5 * dc, 1e-12 * std::abs(dc));
}

}  // namespace
}  // namespace drivecal::estimation
