#include "drivecal/compensator/compensator_design.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <iostream>

#include "drivecal/compensator/frequency_response.hpp"
#include "drivecal/compensator/modal_realisation.hpp"
#include "drivecal/compensator/noise_gain.hpp"
#include "drivecal/compensator/profile_terms.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "test_models.hpp"

namespace drivecal::compensator {
namespace {

// One-sided PSD of 0.012 N·m RMS white noise at 10 kHz: (0.012)²/5000 (N·m)²/Hz.
constexpr double kNoisePsd = 0.012 * 0.012 / 5000.0;

const CompensatorResult& seed_like_result() {
  static const CompensatorResult result = design_compensator(testing::seed_like_model(), kNoisePsd);
  return result;
}

TEST(DesignCompensator, SeedLikeAxisReachesTwoHundredFiftyHertzFromAboutTen) {
  const CompensatorResult& r = seed_like_result();
  std::cout << r.brief_report() << "\n";
  EXPECT_GE(r.bandwidth_hz, 250.0);
  EXPECT_GT(r.uncompensated_bandwidth_hz, 7.0);
  EXPECT_LT(r.uncompensated_bandwidth_hz, 14.0);
  EXPECT_TRUE(r.design.dare.converged) << r.design.dare.brief_report();
}

TEST(DesignCompensator, ReportedBandwidthIsTheContractCriterionOnTheFittedModel) {
  const CompensatorResult& r = seed_like_result();
  const modal::ModalModel model = testing::seed_like_model();
  const TransferEvaluator c(r.compensator);
  // Inside: every grid point up to the bandwidth within ±10 %; just above it: outside.
  for (double f = 0.1; f < r.bandwidth_hz; f *= 1.01) {
    ASSERT_LE(std::abs(std::abs(c.frequency_response(f) * model.evaluate(f)) - 1.0), 0.1) << f;
  }
  const double above = r.bandwidth_hz * 1.0005;
  EXPECT_GT(std::abs(std::abs(c.frequency_response(above) * model.evaluate(above)) - 1.0), 0.1);
}

TEST(DesignCompensator, RespectsTheNoiseLimit) {
  const CompensatorResult& r = seed_like_result();
  EXPECT_LE(r.noise_rms_gain, CompensatorOptions{}.max_noise_rms_gain);
  EXPECT_NEAR(noise_rms_gain(r.compensator), r.noise_rms_gain, 1e-12 * r.noise_rms_gain);
  for (const TuningPoint& p : r.trace) {
    if (p.feasible) {
      EXPECT_LE(p.noise_rms_gain, CompensatorOptions{}.max_noise_rms_gain);
    }
  }
  CompensatorOptions tight;
  tight.max_noise_rms_gain = 1.5;
  const CompensatorResult t = design_compensator(testing::seed_like_model(), kNoisePsd, tight);
  EXPECT_LE(t.noise_rms_gain, 1.5);
  EXPECT_LT(t.bandwidth_hz, r.bandwidth_hz);
  EXPECT_LT(t.process_noise_Nm2, r.process_noise_Nm2);
}

TEST(DesignCompensator, TheNoiseLimitBindsAtTheOptimum) {
  // Bandwidth grows with the process noise almost up to the limit here, so the best design sits
  // at it or just below (where more process noise would lift |C·G| out of the design band).
  const CompensatorResult& r = seed_like_result();
  EXPECT_GT(r.noise_rms_gain, 0.95 * CompensatorOptions{}.max_noise_rms_gain);
}

TEST(DesignCompensator, TheBandLimitOfTheEstimateBuysBandwidthAtTheSameNoise) {
  // Without (F1) the random-walk estimate spends most of its noise above the bandwidth.
  CompensatorOptions plain;
  plain.output_filter.enabled = false;
  const CompensatorResult k = design_compensator(testing::seed_like_model(), kNoisePsd, plain);
  const CompensatorResult& r = seed_like_result();
  std::cout << "seed-like axis: " << k.bandwidth_hz << " Hz without the band limit, "
            << r.bandwidth_hz << " Hz with it (f_c " << r.output_filter_corner_hz << " Hz, Q "
            << r.output_filter_quality << ")\n";
  EXPECT_EQ(k.output_filter_corner_hz, 0.0);
  EXPECT_EQ(k.compensator.states(), k.design.compensator.states());
  EXPECT_LE(k.noise_rms_gain, plain.max_noise_rms_gain);
  EXPECT_GT(r.bandwidth_hz, k.bandwidth_hz + 20.0);
  EXPECT_EQ(r.compensator.states(), r.design.compensator.states() + 4);
  EXPECT_GT(r.output_filter_corner_hz, r.bandwidth_hz);
}

TEST(DesignCompensator, KeepsTheDesignMarginInsideTheBand) {
  const CompensatorResult& r = seed_like_result();
  const modal::ModalModel model = testing::seed_like_model();
  const TransferEvaluator c(r.compensator);
  const double inner =
      CompensatorOptions{}.bandwidth.tolerance - CompensatorOptions{}.design_margin;
  for (double f = 0.1; f < r.design_bandwidth_hz; f *= 1.01) {
    ASSERT_LE(std::abs(std::abs(c.frequency_response(f) * model.evaluate(f)) - 1.0), inner) << f;
  }
  EXPECT_GE(r.bandwidth_hz, r.design_bandwidth_hz);
}

TEST(DesignCompensator, ClaimsBandwidthOnlyUpToTheModelsBand) {
  CompensatorOptions options;
  options.model_band_max_hz = 200.0;
  const CompensatorResult r = design_compensator(testing::seed_like_model(), kNoisePsd, options);
  EXPECT_EQ(r.bandwidth_limit_hz, 200.0);
  EXPECT_EQ(r.bandwidth_hz, 200.0);
  EXPECT_TRUE(r.bandwidth_at_limit);
  EXPECT_NE(r.brief_report().find("not claimed beyond"), std::string::npos) << r.brief_report();
  // The claim is limited, the design is not: the same compensator as without the limit.
  const CompensatorResult& free = seed_like_result();
  EXPECT_EQ(r.process_noise_Nm2, free.process_noise_Nm2);
  EXPECT_EQ(r.output_filter_corner_hz, free.output_filter_corner_hz);
  EXPECT_EQ(r.extrapolated_bandwidth_hz, free.bandwidth_hz);
  EXPECT_FALSE(free.bandwidth_at_limit);
  EXPECT_EQ(free.bandwidth_limit_hz, 5000.0);
  EXPECT_EQ(free.extrapolated_bandwidth_hz, free.bandwidth_hz);
  // A modal fit's band is the limit of the overload for fits.
  modal::ModalFitResult fit;
  fit.model = testing::seed_like_model();
  fit.summary.band_max_hz = 220.0;
  const CompensatorResult f = design_compensator(fit, kNoisePsd);
  EXPECT_EQ(f.bandwidth_limit_hz, 220.0);
  EXPECT_EQ(f.bandwidth_hz, 220.0);
  EXPECT_EQ(design_compensator(fit, kNoisePsd, options).bandwidth_limit_hz, 200.0);
}

TEST(DesignCompensator, MeasurementNoiseIsThePsdTimesTheNyquistBand) {
  const CompensatorResult& r = seed_like_result();
  EXPECT_DOUBLE_EQ(r.measurement_noise_Nm2, kNoisePsd * 5000.0);
  // Only q/r shapes the gain: ten times the noise gives the same compensator, up to the tuning's
  // convergence (the bandwidth criterion jumps where a ripple of |C·G| touches the band's edge, so
  // rounding-level differences can steer the local search to a neighbouring point).
  const CompensatorResult louder = design_compensator(testing::seed_like_model(), 10.0 * kNoisePsd);
  EXPECT_NEAR(louder.process_noise_Nm2 / louder.measurement_noise_Nm2,
              r.process_noise_Nm2 / r.measurement_noise_Nm2,
              0.05 * r.process_noise_Nm2 / r.measurement_noise_Nm2);
  EXPECT_NEAR(louder.bandwidth_hz, r.bandwidth_hz, 5e-3 * r.bandwidth_hz);
  EXPECT_NEAR(louder.output_filter_corner_hz, r.output_filter_corner_hz,
              0.05 * r.output_filter_corner_hz);
}

TEST(DesignCompensator, IsDeterministic) {
  const CompensatorResult& a = seed_like_result();
  const CompensatorResult b = design_compensator(testing::seed_like_model(), kNoisePsd);
  EXPECT_EQ(a.compensator.A, b.compensator.A);
  EXPECT_EQ(a.compensator.B, b.compensator.B);
  EXPECT_EQ(a.compensator.C, b.compensator.C);
  EXPECT_EQ(a.compensator.D, b.compensator.D);
  EXPECT_EQ(a.bandwidth_hz, b.bandwidth_hz);
  EXPECT_EQ(a.trace.size(), b.trace.size());
}

TEST(DesignCompensator, StoresAValidProfileEntryThatReadsBack) {
  const CompensatorResult& r = seed_like_result();
  profile::Profile p;
  p.sample_rate_hz = 10000.0;
  profile::AxisProfile& x = p.axes["X"];
  x.torque_constant_Nm_per_A = 1.2;
  x.screw_lead_mm = 10.0;
  x.efficiency = 0.9;
  x.inertia_kgm2 = 0.004;
  store_modal_model(testing::seed_like_model(), x);
  store_compensator(r, x);
  const profile::Profile back = profile::parse_profile(profile::profile_to_text(p), "written");
  const profile::AxisProfile& y = back.axis("X");
  EXPECT_EQ(y.validation.bandwidth_hz, r.bandwidth_hz);
  EXPECT_EQ(*y.validation.uncompensated_bandwidth_hz, r.uncompensated_bandwidth_hz);
  EXPECT_EQ(*y.validation.noise_rms_gain, r.noise_rms_gain);
  EXPECT_EQ(*y.compensator.process_noise_Nm2, r.process_noise_Nm2);
  // The profile's own evaluation of the compensator and the fitted FRF agree with ours.
  const TransferEvaluator c(r.compensator);
  const modal::ModalModel model = modal_model_from_profile(y);
  for (double f : {1.0, 40.0, 175.0, 300.0}) {
    EXPECT_NEAR(std::abs(y.compensator.frequency_response(f) - c.frequency_response(f)), 0.0,
                1e-9 * std::abs(c.frequency_response(f)));
    EXPECT_NEAR(std::abs(y.disturbance_frf(f) - model.evaluate(f)), 0.0, 1e-12);
  }
}

TEST(ContractExampleProfile, StoresTheBandwidthOfItsOwnCompensatorAndMode) {
  // tests/profile/data/contract_example.json: the contract's example with the Kalman compensator
  // of its single mode (q/r = 1) filled in.
  const profile::Profile p = profile::read_profile_file(
      std::string(DRIVECAL_SOURCE_DIR) + "/tests/profile/data/contract_example.json");
  const profile::AxisProfile& x = p.axis("X");
  const modal::ModalModel model = modal_model_from_profile(x);
  const double b = compensated_bandwidth_hz(from_profile_compensator(x.compensator),
                                            [&](double f) { return model.evaluate(f); });
  EXPECT_NEAR(b, x.validation.bandwidth_hz, 0.5);
  const AugmentedModel augmented = augment_and_discretise(realise(model), 1e-4);
  const KalmanDesign design = design_kalman(augmented, {1.0, 1.0});
  EXPECT_LT((design.compensator.A - x.compensator.A).norm(), 1e-9);
  EXPECT_LT((design.compensator.B - x.compensator.B).norm(), 1e-9);
}

TEST(DesignCompensator, ToleratesAFitWithCancellingTerms) {
  // Two equal damped pairs with huge opposite residues (as a modal fit over-modelling a weak
  // high-frequency mode may return): they cancel to nothing, but make the realisation ill
  // conditioned (C entries ±1.6e3 in a model whose gain is 1).
  modal::ModalModel model = testing::seed_like_model();
  for (double sign : {1.0, -1.0}) {
    modal::Mode pair;
    pair.frequency_hz = 1098.31;
    pair.damping_ratio = 0.3;
    pair.residue = sign * 7.40801e10;
    pair.residue_s = -sign * 1.24265e7;
    model.damped_pairs.push_back(pair);
  }
  const CompensatorResult r = design_compensator(model, kNoisePsd);
  EXPECT_TRUE(r.design.dare.converged) << r.design.dare.brief_report();
  EXPECT_NEAR(r.bandwidth_hz, seed_like_result().bandwidth_hz,
              0.01 * seed_like_result().bandwidth_hz);
  EXPECT_LE(r.noise_rms_gain, CompensatorOptions{}.max_noise_rms_gain);
}

TEST(DesignCompensator, RejectsAModelThatCannotSeeTheLoad) {
  modal::ModalModel model = testing::seed_like_model();
  model.modes[0].residue = -model.modes[1].residue * std::pow(40.0 / 64.0, 2) -
                           model.modes[2].residue * std::pow(40.0 / 175.0, 2);  // G(0) = 0
  EXPECT_THROW(design_compensator(model, kNoisePsd), InputError);
  EXPECT_THROW(design_compensator(testing::seed_like_model(), 0.0), InputError);
}

TEST(CompensatorOptions, ValidationNamesTheViolatedField) {
  CompensatorOptions options;
  options.max_noise_rms_gain = -1.0;
  try {
    options.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "CompensatorOptions.max_noise_rms_gain");
  }
  options = {};
  options.sample_time_s = 0.0;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.global_evaluations = 2;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.bandwidth.tolerance = 2.0;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.design_margin = 0.1;  // no band left
  try {
    options.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "CompensatorOptions.design_margin");
  }
  options = {};
  options.model_band_max_hz = 0.0;
  EXPECT_THROW(options.validate(), InputError);
  options = {};
  options.output_filter.qualities = {5.0};
  EXPECT_THROW(options.validate(), InputError);
}

}  // namespace
}  // namespace drivecal::compensator
