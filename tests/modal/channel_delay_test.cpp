// The measurement channel's delay τ_d (docs/modal-fit.md §8a): data e^{−s τ_d} G(s) of the seed
// paper's system with known modes and a known delay, by the refinement alone (noise-free, both
// signs) and by the whole automatic fit (noise, fixed seeds), and the delay-free case.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <iostream>
#include <numbers>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/modal/modal_fit.hpp"
#include "drivecal/modal/modal_refinement.hpp"
#include "drivecal/modal/residue_fit.hpp"
#include "drivecal/modal/weighted_frf.hpp"
#include "drivecal/sim/disturbance_frf.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "frf_test_support.hpp"

namespace drivecal::modal {
namespace {

// The automatic fit with the channel delay (off by default, modal_refinement.hpp).
ModalFitOptions with_delay() {
  ModalFitOptions o;
  o.refinement.fit_channel_delay = true;
  return o;
}

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Line spacing and window of an impulse record (as modal_fit_test.cpp): Δf = 2.44 Hz, τ = 0.089 s.
constexpr double kLineSpacing_hz = 10000.0 / 4096.0;
constexpr double kWindowTau_s = 0.4096 / 4.60517;
// The lead of virtual-tnc's hammer channel (a 5 kHz anti-alias filter and its sampling).
constexpr double kLead_s = -55e-6;

// FrfData of e^{−s τ_d} G(s), s = 1/τ + jω (make_frf evaluates g on the windowed axis).
frf::FrfData delayed_data(double delay_s, const test::NoiseModel& noise, double df_hz,
                          double window_tau_s) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  return test::make_frf([&](auto s) { return std::exp(-s * delay_s) * g.evaluate_s(s); }, df_hz,
                        500.0, df_hz, noise, window_tau_s);
}

// Every true mode within 1 % / 10 % (issue 3's targets) and no other mode.
void expect_modes(const ModalModel& fit, const ModalModel& truth, const std::string& what) {
  EXPECT_EQ(fit.modes.size(), truth.modes.size()) << what;
  for (const Mode& t : truth.modes) {
    const Mode* m = test::nearest_mode(fit, t.frequency_hz);
    ASSERT_NE(m, nullptr) << what;
    EXPECT_NEAR(m->frequency_hz, t.frequency_hz, 0.01 * t.frequency_hz)
        << what << ": mode at " << t.frequency_hz << " Hz";
    EXPECT_NEAR(m->damping_ratio, t.damping_ratio, 0.10 * t.damping_ratio)
        << what << ": mode at " << t.frequency_hz << " Hz";
  }
}

TEST(ChannelDelay, TheRefinementRecoversALeadAndALagFromNoiseFreeData) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const ModalModel truth = g.to_modal();
  for (double delay_s : {kLead_s, -kLead_s}) {
    const WeightedFrf data = make_weighted_frf(delayed_data(delay_s, {}, 1.0, 0.0), {});
    RefinementOptions options;
    options.fit_channel_delay = true;
    options.max_channel_delay_s = 0.5e-3;  // a lag too (the default admits a lead only)
    const ResidueOptions residues;
    const ModalModel start = fit_residues(data, truth, residues).model;
    const RefinementResult r = refine_modal_model(data, start, residues, options, 0.3);
    ASSERT_TRUE(r.channel_delay_fitted);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_LT(r.final_cost, 1e-12 * r.initial_cost) << r.message << " " << r.iterations;
    EXPECT_NEAR(r.channel_delay_s, delay_s, 1e-7) << delay_s;  // 0.2 %: 3e-5 rad at 400 Hz
    EXPECT_FALSE(r.channel_delay_at_bound);
    for (std::size_t k = 0; k < truth.modes.size(); ++k) {
      EXPECT_NEAR(r.model.modes[k].frequency_hz, truth.modes[k].frequency_hz, 1e-6);
      EXPECT_NEAR(r.model.modes[k].damping_ratio, truth.modes[k].damping_ratio, 1e-7);
    }
    // The model is the delay-free G.
    for (double f = 5.0; f <= 400.0; f += 15.0) {
      const std::complex<double> h = g.evaluate_s({0.0, kTwoPi * f});
      EXPECT_LT(std::abs(r.model.evaluate(f) - h), 1e-4 * std::abs(h)) << f << " Hz";
    }
  }
}

TEST(ChannelDelay, WithoutTheDelayFitTheLeadIsLeftInTheResidual) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const WeightedFrf data = make_weighted_frf(delayed_data(kLead_s, {}, 1.0, 0.0), {});
  const ResidueOptions residues;
  const ModalModel start = fit_residues(data, g.to_modal(), residues).model;
  RefinementOptions with;
  with.fit_channel_delay = true;
  const RefinementResult a = refine_modal_model(data, start, residues, {}, 0.3);  // off: default
  const RefinementResult b = refine_modal_model(data, start, residues, with, 0.3);
  EXPECT_FALSE(a.channel_delay_fitted);
  EXPECT_EQ(a.channel_delay_s, 0.0);
  EXPECT_GT(a.final_cost, 1e6 * b.final_cost);
}

// To first order a delay is in the model class itself: sτ(α + βs)/(s² + 2ζωs + ω²) = τβ +
// τ((α − 2ζωβ)s − βω²)/(s² + 2ζωs + ω²), the same mode with other residues plus a constant, and
// sτ·c/(1 + s/p) = cτp − cτp/(1 + s/p) (docs/modal-fit.md §8a). Only the second order, (ωτ)²/2
// (0.3 % at 250 Hz for 55 µs), tells a delay from residues. A slow channel's lead (≈ 0.4 ms: a
// DAQ sampling at 2.5 kHz with its anti-alias filter at 1 kHz) is found in noise and removed,
// but biased towards 0 (the residues still take up part of it) by more than its σ says: seed 1
// −394 ± 43 µs, seeds 2 and 3 −272 ± 33 and −274 ± 36 µs (3.8σ). Asserted: within 35 %.
TEST(ChannelDelay, TheAutomaticFitFindsALargeLeadInNoise) {
  const ModalModel truth = test::seed_paper_system().to_modal();
  constexpr double kSlowLead_s = -400e-6;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    test::NoiseModel noise;
    noise.output_noise_psd = 5e-6;
    noise.seed = seed;
    const ModalFitResult r = fit_modal_model(
        delayed_data(kSlowLead_s, noise, kLineSpacing_hz, kWindowTau_s), with_delay());
    const std::string what = "seed " + std::to_string(seed);
    expect_modes(r.model, truth, what);
    ASSERT_TRUE(r.summary.channel_delay_fitted) << what << "\n" << r.summary.brief_report();
    ASSERT_GT(r.summary.channel_delay_std_s, 0.0) << what;
    EXPECT_NEAR(r.summary.channel_delay_s, kSlowLead_s, 0.35 * std::abs(kSlowLead_s))
        << what << "\n"
        << r.summary.brief_report();
    std::cout << "[ measured ] " << what << ": tau_d " << 1e6 * r.summary.channel_delay_s << " +- "
              << 1e6 * r.summary.channel_delay_std_s << " us, BIC gain "
              << r.summary.channel_delay_bic_gain << ", RMS error "
              << 100 * r.summary.rms_relative_error << " %\n";
    EXPECT_NE(r.summary.brief_report().find("Channel delay"), std::string::npos);
  }
}

// The hammer channel's 55 µs lead in noise: taken up by the residues (first order, above), so the
// delay is not significant; the modes are unaffected and |G| is that of the true G, the lead
// costing only its second order.
TEST(ChannelDelay, ASmallLeadIsTakenUpByTheResiduesWithoutHarm) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const ModalModel truth = g.to_modal();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    test::NoiseModel noise;
    noise.output_noise_psd = 5e-6;
    noise.seed = seed;
    const ModalFitResult r =
        fit_modal_model(delayed_data(kLead_s, noise, kLineSpacing_hz, kWindowTau_s), with_delay());
    const std::string what = "seed " + std::to_string(seed);
    expect_modes(r.model, truth, what);
    if (r.summary.channel_delay_fitted) {
      EXPECT_NEAR(r.summary.channel_delay_s, kLead_s, 2.0 * r.summary.channel_delay_std_s) << what;
    }
    std::cout << "[ measured ] " << what << ": " << r.summary.channel_delay_reason << "\n";
    double worst = 0;
    for (double f = 10.0; f <= 300.0; f += 2.5) {
      const double t = std::abs(g.evaluate_s({0.0, kTwoPi * f}));
      worst = std::max(worst, std::abs(std::abs(r.model.evaluate(f)) - t) / t);
    }
    std::cout << "[ measured ] " << what << ": worst ||G_fit| - |G|| / |G| " << worst << "\n";
    EXPECT_LT(worst, 0.02) << what;
  }
}

TEST(ChannelDelay, DelayFreeDataKeepTheModesAndTheFit) {
  const ModalModel truth = test::seed_paper_system().to_modal();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    test::NoiseModel noise;
    noise.output_noise_psd = 5e-6;
    noise.seed = seed;
    const frf::FrfData data = delayed_data(0.0, noise, kLineSpacing_hz, kWindowTau_s);
    const ModalFitResult r = fit_modal_model(data, with_delay());
    const ModalFitResult reference = fit_modal_model(data);
    const std::string what = "seed " + std::to_string(seed);
    expect_modes(r.model, truth, what);
    EXPECT_EQ(r.model.modes.size(), reference.model.modes.size()) << what;
    // No delay, or one within 2σ of none.
    if (r.summary.channel_delay_fitted) {
      EXPECT_LE(std::abs(r.summary.channel_delay_s), 2.0 * r.summary.channel_delay_std_s) << what;
    } else {
      EXPECT_EQ(r.summary.channel_delay_s, 0.0) << what;
    }
    EXPECT_LE(r.summary.rms_relative_error, 1.01 * reference.summary.rms_relative_error) << what;
  }
}

// The known limit (docs/modal-fit.md §8a): on the noise-free analytic FRF of the simulated machine
// (sampled loops, not a finite sum of modes, no channel delay) the delay, when enabled, takes part
// of the loops' phase as a lead with terms above the band (X −228 µs, Y −213 µs, Z none). The modes
// and |G| stay right and so does the model of the data, e^{−jωτ_d} G; the delay-free G's phase
// does not (why the delay is off by default).
TEST(ChannelDelay, OnTheSimulatedMachinesAnalyticFrfALeadStandsForTheLoopsPhase) {
  const sim::MachineDefinition machine = sim::default_machine();
  frf::FrfData data;
  for (double f = 1.0; f <= 500.0; f += 1.0) {
    const std::complex<double> g = sim::disturbance_frf(machine, 0, f);
    data.frequency_hz.push_back(f);
    data.h1.push_back(g);
    data.h2.push_back(g);
    data.coherence.push_back(1.0);
  }
  const ModalFitResult r = fit_modal_model(data, with_delay());
  ASSERT_EQ(r.model.modes.size(), 3u) << r.summary.brief_report();
  const double tau_s = r.summary.channel_delay_s;
  std::cout << "[ measured ] X: " << 1e6 * tau_s << " µs, " << r.summary.channel_delay_reason
            << "\n";
  EXPECT_LT(tau_s, -100e-6);
  double worst_phase = 0;
  for (double f = 1.0; f <= 300.0; f += 0.5) {
    const std::complex<double> g = sim::disturbance_frf(machine, 0, f);
    const std::complex<double> delay = std::exp(std::complex<double>(0.0, -kTwoPi * f * tau_s));
    EXPECT_LT(std::abs(delay * r.model.evaluate(f) - g), 0.005 * std::abs(g)) << f << " Hz";
    EXPECT_LT(std::abs(std::abs(r.model.evaluate(f)) - std::abs(g)), 0.005 * std::abs(g))
        << f << " Hz";
    worst_phase = std::max(worst_phase, std::abs(std::arg(r.model.evaluate(f) / g)));
  }
  std::cout << "[ measured ] X: worst |arg G_fit/G| up to 300 Hz " << worst_phase * 180 / 3.14159
            << " deg\n";
}

TEST(ChannelDelay, SetChannelDelayRotatesTheDataAndIsReversible) {
  const frf::FrfData raw = delayed_data(kLead_s, {}, 5.0, kWindowTau_s);
  WeightedFrf data = make_weighted_frf(raw, {});
  const WeightedFrf original = data;
  set_channel_delay(data, kLead_s);
  const test::PoleZeroSystem g = test::seed_paper_system();
  for (std::size_t f = 0; f < data.size(); ++f) {
    const std::complex<double> s(1.0 / kWindowTau_s, kTwoPi * data.frequency_hz[f]);
    EXPECT_LT(std::abs(data.h[f] - g.evaluate_s(s)), 1e-12 * std::abs(g.evaluate_s(s)));
  }
  set_channel_delay(data, 0.0);
  for (std::size_t f = 0; f < data.size(); ++f) {
    EXPECT_LT(std::abs(data.h[f] - original.h[f]), 1e-12 * std::abs(original.h[f]));
  }
}

TEST(ChannelDelay, RejectsInvalidBoundsNamingTheField) {
  RefinementOptions o;
  o.min_channel_delay_s = 1e-4;
  try {
    o.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "RefinementOptions.min_channel_delay_s");
  }
}

}  // namespace
}  // namespace drivecal::modal
