#include "drivecal/modal/modal_refinement.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "drivecal/core/error.hpp"
#include "frf_test_support.hpp"

namespace drivecal::modal {
namespace {

ModalModel perturbed(ModalModel m) {
  for (Mode& mode : m.modes) {
    mode.frequency_hz *= 1.01;
    mode.damping_ratio *= 1.1;
  }
  for (Mode& pair : m.damped_pairs) pair.damping_ratio *= 1.1;
  for (RealPole& p : m.real_poles) p.frequency_hz *= 0.95;
  return m;
}

TEST(ModalRefinement, ConvergesToTheTruthFromPerturbedPoles) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const ModalModel truth = g.to_modal();
  const WeightedFrf data = make_weighted_frf(
      test::make_frf([&](auto s) { return g.evaluate_s(s); }, 1.0, 400.0, 1.0), {});
  const ResidueOptions residues;  // G(0) = 1, as the system has
  const ModalModel start = fit_residues(data, perturbed(truth), residues).model;
  const RefinementResult r = refine_modal_model(data, start, residues, {}, 0.3);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(r.final_cost, 1e-12 * r.initial_cost);
  ASSERT_EQ(r.model.modes.size(), truth.modes.size());
  for (std::size_t k = 0; k < truth.modes.size(); ++k) {
    EXPECT_NEAR(r.model.modes[k].frequency_hz, truth.modes[k].frequency_hz, 1e-6);
    EXPECT_NEAR(r.model.modes[k].damping_ratio, truth.modes[k].damping_ratio, 1e-7);
    EXPECT_NEAR(r.model.modes[k].residue, truth.modes[k].residue,
                1e-6 * std::abs(truth.modes[k].residue));
  }
  EXPECT_NEAR(r.model.static_gain(), 1.0, 1e-12);
}

TEST(ModalRefinement, StandardDeviationsCoverTheErrorInNoise) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const ModalModel truth = g.to_modal();
  int covered = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    test::NoiseModel noise;
    noise.output_noise_psd = 5e-4;
    noise.seed = seed;
    const WeightedFrf data = make_weighted_frf(
        test::make_frf([&](auto s) { return g.evaluate_s(s); }, 1.0, 400.0, 1.0, noise), {});
    const ModalModel start = fit_residues(data, truth, {}).model;
    const RefinementResult r = refine_modal_model(data, start, {}, {}, 0.3);
    ASSERT_TRUE(r.covariance_available);
    for (std::size_t k = 0; k < truth.modes.size(); ++k) {
      EXPECT_GT(r.mode_std[k].frequency_hz, 0.0);
      const double ef = std::abs(r.model.modes[k].frequency_hz - truth.modes[k].frequency_hz);
      const double ez = std::abs(r.model.modes[k].damping_ratio - truth.modes[k].damping_ratio);
      // Never beyond 4 σ, mostly within 2 σ.
      EXPECT_LT(ef, 4.0 * r.mode_std[k].frequency_hz) << "mode " << k << " seed " << seed;
      EXPECT_LT(ez, 4.0 * r.mode_std[k].damping_ratio) << "mode " << k << " seed " << seed;
      covered += (ef < 2.0 * r.mode_std[k].frequency_hz) + (ez < 2.0 * r.mode_std[k].damping_ratio);
      total += 2;
    }
  }
  EXPECT_GE(covered, total * 3 / 4);
}

TEST(ModalRefinement, KeepsEveryDampingPositive) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const WeightedFrf data = make_weighted_frf(
      test::make_frf([&](auto s) { return g.evaluate_s(s); }, 1.0, 400.0, 1.0), {});
  ModalModel start = fit_residues(data, g.to_modal(), {}).model;
  start.modes[2].damping_ratio = 0.29;  // far off: the weak mode
  const RefinementResult r = refine_modal_model(data, start, {}, {}, 0.3);
  for (const Mode& m : r.model.modes) {
    EXPECT_GT(m.damping_ratio, 0.0);
    EXPECT_LE(m.damping_ratio, 0.3);
  }
  for (const Mode& m : r.model.damped_pairs) {
    EXPECT_GE(m.damping_ratio, RefinementOptions{}.min_pair_damping);
    EXPECT_LE(m.damping_ratio, RefinementOptions{}.max_pair_damping);
  }
}

TEST(ModalRefinement, KeepsNonModalTermsClearOfTheBandsLowestLinesAndComplex) {
  // Starts at the band's first line and an overdamped pair (whose slow pole would lie far below
  // its ω): the refined terms obey [3·f_min, 10·f_max] and ζ ≤ 1, so both poles of every pair are
  // inside the bounds.
  const test::PoleZeroSystem g = test::seed_paper_system();
  const WeightedFrf data = make_weighted_frf(
      test::make_frf([&](auto s) { return g.evaluate_s(s); }, 1.0, 400.0, 1.0), {});
  ModalModel poles = g.to_modal();
  poles.real_poles.push_back({1.0, 0.0});
  poles.damped_pairs.push_back({2.0, 3.0, 0.0, 0.0});
  const RefinementOptions o;
  const ModalModel start = fit_residues(data, poles, {}).model;
  const RefinementResult r = refine_modal_model(data, start, {}, o, 0.3);
  const double lowest_hz = data.band_min_hz / o.term_band_factor_low;
  for (const Mode& m : r.model.damped_pairs) {
    EXPECT_GE(m.frequency_hz, lowest_hz * (1 - 1e-9));
    EXPECT_LE(m.damping_ratio, 1.0);
  }
  for (const RealPole& p : r.model.real_poles) EXPECT_GE(p.frequency_hz, lowest_hz * (1 - 1e-9));
  EXPECT_NEAR(lowest_hz, 3.0, 1e-12);
}

TEST(ModalRefinement, DisabledReturnsTheStartAndItsCost) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const WeightedFrf data = make_weighted_frf(
      test::make_frf([&](auto s) { return g.evaluate_s(s); }, 1.0, 400.0, 1.0), {});
  const ModalModel start = fit_residues(data, perturbed(g.to_modal()), {}).model;
  RefinementOptions o;
  o.enabled = false;
  const RefinementResult r = refine_modal_model(data, start, {}, o, 0.3);
  EXPECT_EQ(r.model.modes[0].frequency_hz, start.modes[0].frequency_hz);
  EXPECT_DOUBLE_EQ(r.final_cost, weighted_cost(data, start));
}

TEST(ModalRefinement, RejectsInvalidOptionsNamingTheField) {
  RefinementOptions o;
  o.frequency_bound = 1.5;
  try {
    o.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "RefinementOptions.frequency_bound");
  }
}

}  // namespace
}  // namespace drivecal::modal
