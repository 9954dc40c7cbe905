#include "drivecal/modal/weighted_frf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "drivecal/core/error.hpp"
#include "frf_test_support.hpp"

namespace drivecal::modal {
namespace {

frf::FrfData ramp_data() {
  frf::FrfData d;
  for (int i = 1; i <= 100; ++i) {
    d.frequency_hz.push_back(i);
    d.h1.push_back({2.0, 0.0});
    d.h2.push_back({2.0, 0.0});
    d.coherence.push_back(i <= 60 ? 0.95 : 0.1);  // coherence lost above 60 Hz
  }
  return d;
}

TEST(WeightedFrf, EndsTheAutomaticBandWhereTheCoherenceIsLost) {
  const WeightedFrf w = make_weighted_frf(ramp_data(), {});
  EXPECT_EQ(w.band_min_hz, 1.0);
  // The median over f/1.1 … 1.1 f is 0.525 at 60 Hz (6 lines of 0.95, 6 of 0.1), 0.1 at 61 Hz.
  EXPECT_EQ(w.band_max_hz, 60.0);
}

TEST(WeightedFrf, ChanceLinesOfHighCoherenceInTheNoiseDoNotExtendTheBand) {
  // Above the lost band a few lines of pure noise reach γ² ≥ 0.5 by chance (few averages): a
  // short average there is not data. The band ends where the coherence is lost first.
  frf::FrfData d = ramp_data();
  for (int i = 100; i <= 400; ++i) {
    d.frequency_hz.push_back(i + 1);
    d.h1.push_back({0.01, 0.0});
    d.h2.push_back({0.01, 0.0});
    d.coherence.push_back(i >= 200 && i < 206 ? 0.9 : 0.1);
  }
  const WeightedFrf w = make_weighted_frf(d, {});
  EXPECT_EQ(w.band_max_hz, 60.0);
}

TEST(WeightedFrf, AnAntiResonanceDipOfLowCoherenceDoesNotEndTheBand) {
  // Where |G| dips the noise takes over the coherence over a few lines only: the median over ±10 %
  // of the frequency stays high.
  frf::FrfData d = ramp_data();
  for (int i = 39; i <= 42; ++i) d.coherence[static_cast<std::size_t>(i)] = 0.2;  // 40–43 Hz
  const WeightedFrf w = make_weighted_frf(d, {});
  EXPECT_EQ(w.band_max_hz, 60.0);
  EXPECT_EQ(w.band_min_hz, 1.0);
}

TEST(WeightedFrf, HonoursAnExplicitBand) {
  WeightingOptions o;
  o.band_min_hz = 10.0;
  o.band_max_hz = 80.0;
  const WeightedFrf w = make_weighted_frf(ramp_data(), o);
  EXPECT_EQ(w.band_min_hz, 10.0);
  EXPECT_EQ(w.band_max_hz, 80.0);
  EXPECT_EQ(w.size(), 71u);
}

TEST(WeightedFrf, WeightsAreTheCoherenceFactorOverTheMagnitude) {
  WeightingOptions o;
  o.band_max_hz = 100.0;
  const WeightedFrf w = make_weighted_frf(ramp_data(), o);
  const double expected = std::sqrt(0.95 / (1.0 - 0.95 + o.coherence_epsilon)) / 2.0;
  EXPECT_NEAR(w.weight[0], expected, 1e-12);
}

TEST(WeightedFrf, ReweightingUsesTheModelMagnitude) {
  WeightingOptions o;
  o.band_max_hz = 100.0;
  WeightedFrf w = make_weighted_frf(ramp_data(), o);
  ModalModel constant;
  constant.direct_term = 4.0;
  reweight_with_model(w, constant, o);
  EXPECT_NEAR(w.weight[0], std::sqrt(0.95 / (1.0 - 0.95 + o.coherence_epsilon)) / 4.0, 1e-12);
}

TEST(WeightedFrf, CarriesTheWindowDecayRate) {
  frf::FrfData d = ramp_data();
  d.exponential_window_tau_s = 0.25;
  EXPECT_DOUBLE_EQ(make_weighted_frf(d, {}).window_decay_rate_per_s, 4.0);
}

TEST(WeightedFrf, RejectsBadDataNamingTheField) {
  frf::FrfData d = ramp_data();
  d.h1.pop_back();
  try {
    make_weighted_frf(d, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "FrfData.h1");
  }
  d = ramp_data();
  d.frequency_hz[5] = d.frequency_hz[4];
  try {
    make_weighted_frf(d, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "FrfData.frequency_hz[5]");
  }
  d = ramp_data();
  d.coherence[3] = 1.5;
  EXPECT_THROW(make_weighted_frf(d, {}), InputError);
}

TEST(WeightedFrf, RejectsInvalidOptionsNamingTheField) {
  WeightingOptions o;
  o.coherence_epsilon = 0.0;
  try {
    o.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "WeightingOptions.coherence_epsilon");
  }
  o = {};
  o.band_min_hz = 50.0;
  o.band_max_hz = 40.0;
  EXPECT_THROW(o.validate(), InputError);
}

TEST(WeightedFrf, RejectsATooNarrowBand) {
  WeightingOptions o;
  o.band_min_hz = 10.0;
  o.band_max_hz = 15.0;
  EXPECT_THROW(make_weighted_frf(ramp_data(), o), InputError);
}

// κ (eq. E3 of docs/modal-fit.md) against a Monte-Carlo estimate: white noise windowed by
// e^{−t/τ}, the variance of the sum of K consecutive lines of its spectrum over K times the
// variance of one line.
TEST(WeightedFrf, LineCorrelationMatchesTheVarianceOfASumOfWindowedNoiseLines) {
  constexpr double kTau_s = 0.217, kSpacing_hz = 0.61;
  constexpr std::size_t kSamples = 2048, kLines = 120, kRealisations = 1000;
  const double dt_s = 1.0 / (kSpacing_hz * static_cast<double>(kSamples));
  std::mt19937 random(7);
  std::normal_distribution<double> normal;
  std::vector<std::complex<double>> phasor(kSamples * kLines);
  for (std::size_t t = 0; t < kSamples; ++t) {
    const double w = std::exp(-static_cast<double>(t) * dt_s / kTau_s);
    for (std::size_t k = 0; k < kLines; ++k) {
      const double angle = -2.0 * std::numbers::pi * static_cast<double>((k + 200) * t) /
                           static_cast<double>(kSamples);
      phasor[t * kLines + k] = w * std::polar(1.0, angle);
    }
  }
  double sum_variance = 0, line_variance = 0;
  std::vector<std::complex<double>> lines(kLines);
  for (std::size_t r = 0; r < kRealisations; ++r) {
    std::fill(lines.begin(), lines.end(), std::complex<double>{});
    for (std::size_t t = 0; t < kSamples; ++t) {
      const double n = normal(random);
      for (std::size_t k = 0; k < kLines; ++k) lines[k] += n * phasor[t * kLines + k];
    }
    std::complex<double> sum{};
    for (const auto& l : lines) {
      sum += l;
      line_variance += std::norm(l);
    }
    sum_variance += std::norm(sum);
  }
  line_variance /= static_cast<double>(kRealisations * kLines);
  sum_variance /= static_cast<double>(kRealisations);
  const double measured = sum_variance / (static_cast<double>(kLines) * line_variance);
  const double kappa = line_correlation(kTau_s, kSpacing_hz);
  EXPECT_NEAR(kappa, 7.55, 0.05);
  // A sum of K lines sees the correlation of its ends only from one side:
  // Var(S)/(K·Var(N_k)) = Σ_{|m|<K} (1 − |m|/K)·Re ρ_m, which tends to κ as K grows.
  const double a = std::numbers::pi * kTau_s * kSpacing_hz;
  double expected = 0;
  for (int m = 1 - static_cast<int>(kLines); m < static_cast<int>(kLines); ++m) {
    expected += (1.0 - std::abs(m) / static_cast<double>(kLines)) / (1.0 + a * a * m * m);
  }
  EXPECT_NEAR(measured, expected, 0.1 * expected);  // 1000 realisations: ±3 % (1σ)
  EXPECT_GT(expected, 0.9 * kappa);
}

TEST(WeightedFrf, LinesAreIndependentWithoutAWindowAndBadArgumentsAreRefused) {
  EXPECT_DOUBLE_EQ(line_correlation(0.0, 0.61), 1.0);
  EXPECT_NEAR(line_correlation(1e3, 1.0), 1.0, 1e-6);  // a window far longer than 1/Δf
  EXPECT_THROW(line_correlation(-1.0, 0.61), InputError);
  EXPECT_THROW(line_correlation(0.2, 0.0), InputError);
}

}  // namespace
}  // namespace drivecal::modal
