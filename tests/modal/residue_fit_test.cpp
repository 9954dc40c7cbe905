#include "drivecal/modal/residue_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "drivecal/core/error.hpp"
#include "frf_test_support.hpp"

namespace drivecal::modal {
namespace {

ModalModel truth() {
  ModalModel m;
  m.modes.push_back({40.0, 0.06, 1.5e4, -8.0});
  m.modes.push_back({175.0, 0.08, 2.8e5, -135.0});
  m.damped_pairs.push_back({22.0, 0.95, -9.0e3, 40.0});
  m.real_poles.push_back({60.0, 30.0});
  m.direct_term = 0.02;
  return m;
}

WeightedFrf data_of(const ModalModel& m, double tau_s = 0) {
  return make_weighted_frf(
      test::make_frf([&](auto s) { return m.evaluate_s(s); }, 1.0, 400.0, 1.0, {}, tau_s), {});
}

void expect_same_residues(const ModalModel& a, const ModalModel& b, double tolerance) {
  ASSERT_EQ(a.modes.size(), b.modes.size());
  for (std::size_t k = 0; k < a.modes.size(); ++k) {
    EXPECT_NEAR(a.modes[k].residue, b.modes[k].residue, tolerance * std::abs(b.modes[k].residue));
    EXPECT_NEAR(a.modes[k].residue_s, b.modes[k].residue_s,
                tolerance * std::abs(b.modes[k].residue_s));
  }
  EXPECT_NEAR(a.damped_pairs[0].residue, b.damped_pairs[0].residue,
              tolerance * std::abs(b.damped_pairs[0].residue));
  EXPECT_NEAR(a.real_poles[0].residue, b.real_poles[0].residue,
              tolerance * std::abs(b.real_poles[0].residue));
  EXPECT_NEAR(a.direct_term, b.direct_term, tolerance);
}

TEST(ResidueFit, RecoversTheResiduesOfKnownPolesExactly) {
  const ModalModel m = truth();
  ResidueOptions free;
  free.constrain_static_gain = false;
  const ResidueFitResult r = fit_residues(data_of(m), m, free);
  expect_same_residues(r.model, m, 1e-8);
  EXPECT_LT(r.cost, 1e-15);
}

TEST(ResidueFit, TheImposedStaticGainLeavesAnExactFitExact) {
  const ModalModel m = truth();
  ResidueOptions o;
  o.static_gain = m.static_gain();
  expect_same_residues(fit_residues(data_of(m), m, o).model, m, 1e-8);
}

TEST(ResidueFit, ImposesTheStaticGainExactlyForWrongPoles) {
  const ModalModel m = truth();
  ModalModel poles = m;
  poles.modes[0].frequency_hz *= 1.01;
  poles.modes[1].damping_ratio *= 1.1;
  ResidueOptions o;
  o.static_gain = 1.0;
  const ResidueFitResult r = fit_residues(data_of(m), poles, o);
  EXPECT_NEAR(r.model.static_gain(), 1.0, 1e-12);
  EXPECT_GT(r.cost, 1e-6);  // the poles are wrong: no exact fit
  o.constrain_static_gain = false;
  EXPECT_GT(std::abs(fit_residues(data_of(m), poles, o).model.static_gain() - 1.0), 1e-4);
}

TEST(ResidueFit, WindowedDataGivesTheUnwindowedResidues) {
  const ModalModel m = truth();
  ResidueOptions free;
  free.constrain_static_gain = false;
  // The data is G(s + 1/τ); the fit knows 1/τ and returns G's residues.
  expect_same_residues(fit_residues(data_of(m, 0.1), m, free).model, m, 1e-8);
}

TEST(ResidueFit, WeightedCostOfTheTruthIsZero) {
  const ModalModel m = truth();
  EXPECT_LT(weighted_cost(data_of(m), m), 1e-20);
  ModalModel off = m;
  off.direct_term += 0.1;
  EXPECT_GT(weighted_cost(data_of(m), off), 1.0);
}

TEST(ResidueFit, ThePriorCostsTheSquaredNormalisedResidues) {
  const ModalModel m = truth();
  WeightedFrf data = data_of(m);
  EXPECT_EQ(prior_cost(data, m), 0.0);
  data.residue_prior_weight = 0.5;
  data.direct_term_prior_weight = 2.0;
  double sum = 0;
  for (const Mode& k : m.modes) {
    const double w = k.omega_rad_per_s();
    sum += std::pow(k.residue / (w * w), 2) + std::pow(k.residue_s / w, 2);
  }
  const double w = m.damped_pairs[0].omega_rad_per_s();
  sum += std::pow(m.damped_pairs[0].residue / (w * w), 2) +
         std::pow(m.damped_pairs[0].residue_s / w, 2);
  sum += std::pow(m.real_poles[0].residue / m.real_poles[0].rate_rad_per_s(), 2);
  const double expected = 0.5 * (0.25 * sum + 4.0 * m.direct_term * m.direct_term);
  EXPECT_NEAR(prior_cost(data, m), expected, 1e-12 * expected);
  EXPECT_NEAR(weighted_cost(data, m), expected, 1e-9 * expected);  // the data part is exact
}

TEST(ResidueFit, ThePriorTamesACancellingCoupleOfNearEqualPoles) {
  // Noisy data of one damped pair fitted with two near-equal ones: the data hardly distinguish
  // them, so least squares alone lets their residues grow huge with opposite signs (the
  // ill-conditioned fits of noise that extrapolate wildly); the prior bounds them.
  const ModalModel m = truth();
  test::NoiseModel noise;
  noise.output_noise_psd = 1e-3;
  WeightedFrf data = make_weighted_frf(
      test::make_frf([&](auto s) { return m.evaluate_s(s); }, 1.0, 400.0, 1.0, noise), {});
  ModalModel poles = m;
  poles.damped_pairs.push_back({22.05, 0.95, 0.0, 0.0});
  const auto couple = [](const ModalModel& fit) {
    double size = 0;
    for (const Mode& p : fit.damped_pairs) {
      const double w = p.omega_rad_per_s();
      size = std::max({size, std::abs(p.residue) / (w * w), std::abs(p.residue_s) / w});
    }
    return size;
  };
  const double without = couple(fit_residues(data, poles, {}).model);
  const double s = std::sqrt(2.0 * fit_residues(data, poles, {}).cost / (2.0 * data.size()));
  data.residue_prior_weight = data.direct_term_prior_weight =
      s / ResidueOptions{}.residue_prior_std;
  const double with = couple(fit_residues(data, poles, {}).model);
  std::cout << "largest normalised residue of the couple: " << without << " without the prior, "
            << with << " with it\n";
  EXPECT_GT(without, 200.0);
  EXPECT_LT(with, 0.1 * without);
}

TEST(ResidueFit, RejectsTwoEqualPoles) {
  ModalModel m = truth();
  m.modes.push_back(m.modes[0]);
  EXPECT_THROW(fit_residues(data_of(truth()), m, {}), InputError);
}

}  // namespace
}  // namespace drivecal::modal
