#include "drivecal/compensator/measured_validation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <iostream>
#include <random>
#include <vector>

#include "drivecal/compensator/bandwidth.hpp"
#include "drivecal/compensator/compensator_design.hpp"
#include "drivecal/compensator/frequency_response.hpp"
#include "drivecal/core/error.hpp"
#include "test_models.hpp"

namespace drivecal::compensator {
namespace {

using testing::kTwoPi;

constexpr double kNoisePsd = 0.012 * 0.012 / 5000.0;

// The compensator designed on the seed-like model (the fit), shared.
const CompensatorResult& design() {
  static const CompensatorResult r = design_compensator(testing::seed_like_model(), kNoisePsd);
  return r;
}

// A measured FRF of `plant` (s → G) on 1 Hz lines up to f_max with the given coherence per line
// and n_d averages, H1 = G(j2πf + 1/τ) (the exponential window; τ = 0: none), and complex noise of
// the relative size (V2) of each line's coherence (fixed seed).
frf::FrfData measure(const std::function<std::complex<double>(std::complex<double>)>& plant,
                     double f_max, const std::function<double(double)>& coherence,
                     std::size_t averages = 10, double tau_s = 0.0, bool noise = true) {
  std::mt19937_64 random(7);
  std::normal_distribution<double> normal;
  frf::FrfData d;
  d.averages = averages;
  d.exponential_window_tau_s = tau_s;
  const double sigma_w = tau_s > 0 ? 1.0 / tau_s : 0.0;
  for (double f = 1.0; f <= f_max; f += 1.0) {
    const double g2 = coherence(f);
    const std::complex<double> h = plant({sigma_w, kTwoPi * f});
    const double e = std::sqrt((1.0 - g2) / (2.0 * static_cast<double>(averages) * g2));
    const std::complex<double> n =
        noise ? std::complex<double>(normal(random), normal(random)) * e * std::abs(h) : 0.0;
    d.frequency_hz.push_back(f);
    d.h1.push_back(h + n);
    d.h2.push_back(h + n);
    d.coherence.push_back(g2);
  }
  return d;
}

std::complex<double> seed_like(std::complex<double> s) {
  return testing::seed_like_model().evaluate_s(s);
}

TEST(MeasuredValidation, AgreesWithTheModelWhenTheMeasurementIsTheModel) {
  const CompensatorResult& r = design();
  const frf::FrfData d = measure(seed_like, 1000.0, [](double) { return 0.99; });
  const MeasuredValidation v =
      validate_on_measured_frf(r.compensator, d, testing::seed_like_model());
  EXPECT_TRUE(v.left_band) << v.brief_report();
  EXPECT_NEAR(v.bandwidth_hz, r.bandwidth_hz, 0.02 * r.bandwidth_hz) << v.brief_report();
  EXPECT_EQ(v.reliable_max_hz, 1000.0);
  EXPECT_GT(v.lines_checked, 200u);
}

TEST(MeasuredValidation, FindsTheTrueBandwidthWhenTheFitErrs) {
  // The machine's middle mode has 15 % less residue than the fit: |C·G_true| dips out of the band
  // near 64 Hz, which the fitted model cannot see.
  modal::ModalModel truth = testing::seed_like_model();
  truth.modes[1].residue *= 0.85;
  truth.modes[0].residue += 0.15 * testing::seed_like_model().modes[1].residue *
                            std::pow(40.0 / 64.0, 2);  // G(0) = 1 kept
  const auto g = [&](std::complex<double> s) { return truth.evaluate_s(s); };
  const CompensatorResult& r = design();
  const double true_hz =
      compensated_bandwidth_hz(r.compensator, [&](double f) { return truth.evaluate(f); });
  ASSERT_LT(true_hz, 0.5 * r.bandwidth_hz) << "the test's fit error must matter";
  const frf::FrfData d = measure(g, 1000.0, [](double) { return 0.99; });
  const MeasuredValidation v =
      validate_on_measured_frf(r.compensator, d, testing::seed_like_model());
  EXPECT_TRUE(v.left_band);
  EXPECT_NEAR(v.bandwidth_hz, true_hz, 0.05 * true_hz + 1.0) << v.brief_report();
}

TEST(MeasuredValidation, RemovesTheExponentialWindowWithTheFit) {
  const CompensatorResult& r = design();
  const frf::FrfData plain = measure(
      seed_like, 1000.0, [](double) { return 0.99; }, 10, 0.0);
  const frf::FrfData windowed = measure(
      seed_like, 1000.0, [](double) { return 0.99; }, 10, 0.2);
  const modal::ModalModel fit = testing::seed_like_model();
  // measure() draws the noise of every line independently, also for τ > 0 (a real windowed record
  // correlates it, V3): both checks count the lines as independent, so that they average alike.
  MeasuredValidationOptions independent;
  independent.correlated_lines = false;
  const MeasuredValidation a = validate_on_measured_frf(r.compensator, plain, fit, independent);
  const MeasuredValidation b = validate_on_measured_frf(r.compensator, windowed, fit, independent);
  EXPECT_NEAR(b.bandwidth_hz, a.bandwidth_hz, 1.0);
  // Without the correction the window's extra damping (5 1/s) flattens the 40 Hz peak of H1 and
  // the compensated response sags below the band there.
  MeasuredValidationOptions raw = independent;
  raw.correct_exponential_window = false;
  const MeasuredValidation c = validate_on_measured_frf(r.compensator, windowed, fit, raw);
  EXPECT_LT(c.bandwidth_hz, 60.0) << c.brief_report();
}

// The fit's channel delay (docs/modal-fit.md §8a) is removed from H1 as from the fit's data (V1'):
// an H1 that leads by 55 µs checks exactly like the delay-free one; without the correction only
// |e^{σ_w τ_d}| = 1 − 2.75·10⁻⁴ differs (|C·H1| = |C|·|H1|).
TEST(MeasuredValidation, RemovesTheFitsChannelDelayFromH1) {
  const CompensatorResult& r = design();
  constexpr double kDelay_s = -55e-6;
  const auto coherence = [](double) { return 0.99; };
  const frf::FrfData plain = measure(seed_like, 1000.0, coherence, 10, 0.2, false);
  const frf::FrfData delayed =
      measure([&](std::complex<double> s) { return std::exp(-s * kDelay_s) * seed_like(s); },
              1000.0, coherence, 10, 0.2, false);
  const modal::ModalModel fit = testing::seed_like_model();
  const MeasuredValidation a = validate_on_measured_frf(r.compensator, plain, fit);
  MeasuredValidationOptions with_delay;
  with_delay.channel_delay_s = kDelay_s;
  const MeasuredValidation b = validate_on_measured_frf(r.compensator, delayed, fit, with_delay);
  EXPECT_NEAR(b.bandwidth_hz, a.bandwidth_hz, 1e-9);
  EXPECT_NEAR(b.worst_deviation, a.worst_deviation, 1e-12);
  const MeasuredValidation c = validate_on_measured_frf(r.compensator, delayed, fit);
  EXPECT_NEAR(c.worst_deviation, a.worst_deviation, 1e-3);
  MeasuredValidationOptions bad;
  bad.channel_delay_s = std::nan("");
  EXPECT_THROW(validate_on_measured_frf(r.compensator, delayed, fit, bad), InputError);
}

// (V3): the noise of an exponentially windowed record correlates neighbouring lines
// (docs/modal-fit.md eq. E3). White output noise windowed by e^{−t/τ} and transformed on 1 Hz lines
// (τ = 0.2 s: κ ≈ 5) gives H1 = G(s_w)·(1 + n_k) with that correlation; the error the check reports
// for its averaged points must then describe their actual scatter about the true response, which it
// understates by ≈ √κ when the lines count as independent.
TEST(MeasuredValidation, CountsTheWindowsLineCorrelationInTheError) {
  constexpr double kTau_s = 0.2, kRate_hz = 4000.0;
  constexpr std::size_t kSamples = 4000, kAverages = 10;  // 1 s record: 1 Hz lines
  // γ² 0.98 (e = 3.2 %), and 0.999 below 30 Hz so that the check can start at its first lines.
  const auto coherence = [](double f) { return f < 30.0 ? 0.999 : 0.98; };
  std::mt19937_64 random(11);
  std::normal_distribution<double> normal;
  std::vector<std::complex<double>> x(kSamples);
  double energy = 0.0;  // Σ w² per sample variance of each component
  for (std::size_t n = 0; n < kSamples; ++n) {
    const double w = std::exp(-static_cast<double>(n) / kRate_hz / kTau_s);
    x[n] = w * std::complex<double>(normal(random), normal(random));
    energy += w * w;
  }
  frf::FrfData d;
  d.averages = kAverages;
  d.exponential_window_tau_s = kTau_s;
  for (std::size_t k = 1; k <= 600; ++k) {
    std::complex<double> noise = 0.0;
    for (std::size_t n = 0; n < kSamples; ++n) {
      noise += x[n] * std::polar(1.0, -kTwoPi * static_cast<double>(k * n) / kSamples);
    }
    const double f = static_cast<double>(k);
    const double g2 = coherence(f);
    const double e = std::sqrt((1.0 - g2) / (2.0 * kAverages * g2));  // (V2)
    noise *= e / std::sqrt(energy);  // each component of relative std e, as (V2) says
    d.frequency_hz.push_back(f);
    d.h1.push_back(seed_like({1.0 / kTau_s, kTwoPi * f}) * (1.0 + noise));
    d.h2.push_back(d.h1.back());
    d.coherence.push_back(g2);
  }
  const CompensatorResult& r = design();
  const TransferEvaluator c(r.compensator);
  const modal::ModalModel fit = testing::seed_like_model();
  const auto scatter = [&](const MeasuredValidationOptions& o) {
    const MeasuredValidation v = validate_on_measured_frf(r.compensator, d, fit, o);
    double sum = 0.0;
    for (std::size_t i = 0; i < v.frequency_hz.size(); ++i) {
      const double f = v.frequency_hz[i];
      const double truth = std::abs(c.frequency_response(f) * fit.evaluate(f));
      sum += std::pow((v.magnitude[i] / truth - 1.0) / v.relative_error[i], 2);
    }
    EXPECT_GT(v.frequency_hz.size(), 300u) << v.brief_report();
    return std::sqrt(sum / static_cast<double>(v.frequency_hz.size()));
  };
  MeasuredValidationOptions independent;
  independent.correlated_lines = false;
  const double correlated_rms = scatter({}), independent_rms = scatter(independent);
  std::cout << "[ measured ] RMS of (|R|/|C·G| − 1)/ε: " << correlated_rms << " with (V3), "
            << independent_rms << " with the lines counted as independent\n";
  EXPECT_GT(correlated_rms, 0.6);
  EXPECT_LT(correlated_rms, 1.4);
  EXPECT_GT(independent_rms, 1.6);
}

TEST(MeasuredValidation, StopsWhereTheCoherenceIsLost) {
  const CompensatorResult& r = design();
  const frf::FrfData d =
      measure(seed_like, 1000.0, [](double f) { return f <= 200.0 ? 0.99 : 0.05; });
  const MeasuredValidation v =
      validate_on_measured_frf(r.compensator, d, testing::seed_like_model());
  EXPECT_FALSE(v.left_band) << v.brief_report();
  EXPECT_NEAR(v.reliable_max_hz, 200.0, 8.0);
  EXPECT_EQ(v.bandwidth_hz, v.reliable_max_hz);
}

TEST(MeasuredValidation, AFewLinesOfLowCoherenceAtAnAntiResonanceDoNotStopIt) {
  const CompensatorResult& r = design();
  const frf::FrfData d =
      measure(seed_like, 1000.0, [](double f) { return f >= 48.0 && f <= 50.0 ? 0.2 : 0.99; });
  const MeasuredValidation v =
      validate_on_measured_frf(r.compensator, d, testing::seed_like_model());
  EXPECT_GT(v.reliable_max_hz, 900.0) << v.brief_report();
  EXPECT_NEAR(v.bandwidth_hz, r.bandwidth_hz, 0.02 * r.bandwidth_hz) << v.brief_report();
}

TEST(MeasuredValidation, VerifiesNothingFromASingleAverage) {
  const CompensatorResult& r = design();
  const frf::FrfData d = measure(
      seed_like, 1000.0, [](double) { return 1.0; }, 1, 0.0, false);
  const MeasuredValidation v =
      validate_on_measured_frf(r.compensator, d, testing::seed_like_model());
  EXPECT_EQ(v.bandwidth_hz, 0.0);
  EXPECT_EQ(v.reliable_max_hz, 0.0);
  EXPECT_EQ(v.lines_checked, 0u);
}

TEST(MeasuredValidation, OptionsNameTheViolatedField) {
  MeasuredValidationOptions o;
  o.max_relative_error = 0.0;
  try {
    o.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "MeasuredValidationOptions.max_relative_error");
  }
  o = {};
  o.smoothing_relative_width = 0.7;
  EXPECT_THROW(o.validate(), InputError);
  o = {};
  o.min_lines = 0;
  EXPECT_THROW(o.validate(), InputError);
  o = {};
  o.significance = -1.0;
  EXPECT_THROW(o.validate(), InputError);
  CompensatorOptions c;
  c.measured_tuning_significance = std::nan("");
  try {
    c.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "CompensatorOptions.measured_tuning_significance");
  }
}

// With the measured FRF the tuning maximises min(bandwidth on the fit, on the measured FRF): on a
// machine the fit misses, the verified bandwidth is at least that of the design on the fit alone,
// and the result carries the check.
TEST(DesignCompensatorOnMeasuredFrf, TunesAgainstTheMeasurementWhereTheFitErrs) {
  modal::ModalModel truth = testing::seed_like_model();
  truth.modes[2].residue *= 1.12;  // the 175 Hz mode 12 % stronger than fitted
  truth.modes[0].residue -=
      0.12 * testing::seed_like_model().modes[2].residue * std::pow(40.0 / 175.0, 2);
  const frf::FrfData d = measure([&](std::complex<double> s) { return truth.evaluate_s(s); },
                                 1000.0, [](double) { return 0.995; });
  modal::ModalFitResult fit;
  fit.model = testing::seed_like_model();
  const CompensatorResult blind = design_compensator(fit, kNoisePsd);
  const CompensatorResult tuned = design_compensator(fit, d, kNoisePsd);
  ASSERT_TRUE(tuned.measured);
  EXPECT_FALSE(blind.measured);
  const auto on_truth = [&](const CompensatorResult& r) {
    return compensated_bandwidth_hz(r.compensator, [&](double f) { return truth.evaluate(f); });
  };
  const double blind_measured =
      validate_on_measured_frf(blind.compensator, d, fit.model).bandwidth_hz;
  std::cout << "[ measured ] fit-only design: " << blind.bandwidth_hz << " Hz on the fit, "
            << blind_measured << " Hz measured, " << on_truth(blind)
            << " Hz true; tuned on the measurement: " << tuned.bandwidth_hz << " Hz on the fit, "
            << tuned.measured->bandwidth_hz << " Hz measured, " << on_truth(tuned) << " Hz true\n";
  EXPECT_GE(tuned.verified_bandwidth_hz(), std::min(blind.bandwidth_hz, blind_measured) - 1.0);
  EXPECT_LE(tuned.noise_rms_gain, CompensatorOptions{}.max_noise_rms_gain * (1 + 1e-9));
  // The verified figure describes the machine within the criterion's 10 %.
  EXPECT_LE(tuned.verified_bandwidth_hz(), 1.10 * on_truth(tuned) + 1.0);
}

}  // namespace
}  // namespace drivecal::compensator
