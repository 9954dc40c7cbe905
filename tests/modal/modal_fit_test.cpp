#include "drivecal/modal/modal_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/sim/disturbance_frf.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "frf_test_support.hpp"

namespace drivecal::modal {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Line spacing and exponential window of an impulse record of 4096 samples at 10 kHz whose
// window falls to 1 % at its end (frf defaults): Δf = 2.44 Hz, τ = 0.41 s / ln 100.
constexpr double kImpulseLineSpacing_hz = 10000.0 / 4096.0;
constexpr double kImpulseWindowTau_s = 0.4096 / 4.60517;

// R = lim (s − λ) term(s) of a mode: the residue of its upper pole.
std::complex<double> pole_residue(const Mode& m) {
  const double w = m.omega_rad_per_s();
  const std::complex<double> lambda(-m.damping_ratio * w,
                                    w * std::sqrt(1 - m.damping_ratio * m.damping_ratio));
  return (m.residue + m.residue_s * lambda) / (lambda - std::conj(lambda));
}

struct Tolerance {
  double frequency = 0;  // relative
  double damping = 0;    // relative
  double residue = 0;    // relative, of the pole residue
};

// Every true mode found within the tolerances, and no other mode.
void expect_modes(const ModalModel& fit, const ModalModel& truth, const Tolerance& tol,
                  const std::string& what) {
  EXPECT_EQ(fit.modes.size(), truth.modes.size()) << what;
  for (const Mode& t : truth.modes) {
    const Mode* m = test::nearest_mode(fit, t.frequency_hz);
    ASSERT_NE(m, nullptr) << what;
    EXPECT_NEAR(m->frequency_hz, t.frequency_hz, tol.frequency * t.frequency_hz)
        << what << ": mode at " << t.frequency_hz << " Hz";
    EXPECT_NEAR(m->damping_ratio, t.damping_ratio, tol.damping * t.damping_ratio)
        << what << ": mode at " << t.frequency_hz << " Hz";
    if (tol.residue > 0) {
      EXPECT_LT(std::abs(pole_residue(*m) - pole_residue(t)),
                tol.residue * std::abs(pole_residue(t)))
          << what << ": mode at " << t.frequency_hz << " Hz";
    }
  }
}

frf::FrfData seed_data(const test::NoiseModel& noise, double df_hz, double tau_s) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  return test::make_frf([&](auto s) { return g.evaluate_s(s); }, df_hz, 500.0, df_hz, noise, tau_s);
}

TEST(ModalFit, RecoversTheSeedPaperModesFromANoiseFreeFrf) {
  const test::PoleZeroSystem g = test::seed_paper_system();
  const ModalModel truth = g.to_modal();
  ASSERT_EQ(truth.modes.size(), 4u);  // 40, 64, 110 (weak), 175 Hz
  const ModalFitResult r = fit_modal_model(seed_data({}, 1.0, 0.0));
  expect_modes(r.model, truth, {0.002, 0.02, 0.03}, "noise-free");
  EXPECT_NEAR(r.model.static_gain(), 1.0, 1e-12);
  for (double f = 1.0; f <= 500.0; f += 7.0) {
    const std::complex<double> h = g.evaluate_s({0.0, kTwoPi * f});
    EXPECT_LT(std::abs(r.model.evaluate(f) - h), 1e-4 * std::abs(h)) << f << " Hz";
  }
  EXPECT_TRUE(r.summary.converged);
  EXPECT_TRUE(r.summary.covariance_available);
}

TEST(ModalFit, RecoversTheSeedPaperModesFromANoisyWindowedImpulseFrf) {
  const ModalModel truth = test::seed_paper_system().to_modal();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    test::NoiseModel noise;
    // At this level the weak mode's damping is known to about 4 % (1σ); the dominant modes keep
    // to the tolerances at 40 times more noise (next test).
    noise.output_noise_psd = 5e-5;
    noise.seed = seed;
    const frf::FrfData data = seed_data(noise, kImpulseLineSpacing_hz, kImpulseWindowTau_s);
    double min_coherence = 1.0;
    for (double c : data.coherence) min_coherence = std::min(min_coherence, c);
    ASSERT_LT(min_coherence, 0.8);
    const ModalFitResult r = fit_modal_model(data);
    expect_modes(r.model, truth, {0.01, 0.10, 0.15}, "seed " + std::to_string(seed));
    EXPECT_NEAR(r.model.static_gain(), 1.0, 1e-12);
  }
}

TEST(ModalFit, KeepsTheDominantModesAndNoSpuriousOneInHeavyNoise) {
  const ModalModel truth = test::seed_paper_system().to_modal();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    test::NoiseModel noise;
    noise.output_noise_psd = 2e-3;
    noise.seed = seed;
    const ModalFitResult r =
        fit_modal_model(seed_data(noise, kImpulseLineSpacing_hz, kImpulseWindowTau_s));
    for (double f : {40.0, 64.0, 175.0}) {
      const Mode* t = test::nearest_mode(truth, f);
      const Mode* m = test::nearest_mode(r.model, f);
      ASSERT_NE(m, nullptr);
      EXPECT_NEAR(m->frequency_hz, t->frequency_hz, 0.01 * t->frequency_hz) << "seed " << seed;
      EXPECT_NEAR(m->damping_ratio, t->damping_ratio, 0.10 * t->damping_ratio) << "seed " << seed;
    }
    for (const Mode& m : r.model.modes) {
      const Mode* t = test::nearest_mode(truth, m.frequency_hz);
      EXPECT_NEAR(m.frequency_hz, t->frequency_hz, 0.02 * t->frequency_hz)
          << "spurious mode at " << m.frequency_hz << " Hz, seed " << seed;
    }
  }
}

TEST(ModalFit, RemovesTheExponentialWindowsDamping) {
  const ModalModel truth = test::seed_paper_system().to_modal();
  const double tau_s = 0.05;  // adds 1/τ = 20 1/s to every decay rate
  frf::FrfData data = seed_data({}, 1.0, tau_s);
  const ModalFitResult r = fit_modal_model(data);
  expect_modes(r.model, truth, {0.002, 0.002, 0.01}, "window known");
  for (const ModeReport& m : r.summary.modes) {
    // ζ_id ≈ ζ + 1/(ω_n τ) (method-notes §4), exact for the pole: σ_id = σ + 1/τ.
    const double w = m.mode.omega_rad_per_s();
    EXPECT_NEAR(m.identified_damping_ratio, m.mode.damping_ratio + 1.0 / (w * tau_s),
                0.02 * m.identified_damping_ratio);
  }
  // Not told about the window, the fit reports the windowed damping. Its data then start at
  // G(1/τ + jω) ≠ 1 while G(0) = 1 is imposed: the fit needs a term at the band's lowest lines to
  // join the two, which the default bounds (RefinementOptions::term_band_factor_low) forbid.
  data.exponential_window_tau_s = 0;
  ModalFitOptions blind_options;
  blind_options.refinement.term_band_factor_low = 1.0;
  const ModalFitResult blind = fit_modal_model(data, blind_options);
  for (const Mode& t : truth.modes) {
    const Mode* m = test::nearest_mode(blind.model, t.frequency_hz);
    ASSERT_NE(m, nullptr);
    EXPECT_NEAR(m->damping_ratio, t.damping_ratio + 1.0 / (t.omega_rad_per_s() * tau_s),
                0.03 * m->damping_ratio)
        << t.frequency_hz << " Hz";
  }
}

// The analytic FRF of the simulated machine (closed-loop cascade with sampled loops, not a
// finite sum of modes): the modes are the closed-loop poles of docs/virtual-tnc.md.
TEST(ModalFit, FitsTheSimulatedMachinesAnalyticFrf) {
  const sim::MachineDefinition machine = sim::default_machine();
  const std::vector<std::vector<std::pair<double, double>>> poles{
      {{40.7, 0.061}, {64.9, 0.062}, {177.0, 0.082}},
      {{39.0, 0.058}, {73.3, 0.074}, {150.0, 0.090}},
      {{33.3, 0.048}, {67.2, 0.062}, {134.0, 0.115}}};
  for (int axis = 0; axis < 3; ++axis) {
    frf::FrfData data;
    for (double f = 1.0; f <= 500.0; f += 1.0) {
      const std::complex<double> g = sim::disturbance_frf(machine, axis, f);
      data.frequency_hz.push_back(f);
      data.h1.push_back(g);
      data.h2.push_back(g);
      data.coherence.push_back(1.0);
    }
    const ModalFitResult r = fit_modal_model(data);
    ASSERT_EQ(r.model.modes.size(), 3u) << "axis " << axis << "\n" << r.summary.brief_report();
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(r.model.modes[k].frequency_hz, poles[axis][k].first, 0.01 * poles[axis][k].first)
          << "axis " << axis;
      EXPECT_NEAR(r.model.modes[k].damping_ratio, poles[axis][k].second,
                  0.10 * poles[axis][k].second)
          << "axis " << axis;
    }
    for (double f = 1.0; f <= 300.0; f += 0.5) {
      const std::complex<double> g = sim::disturbance_frf(machine, axis, f);
      EXPECT_LT(std::abs(r.model.evaluate(f) - g), 0.005 * std::abs(g))
          << "axis " << axis << ", " << f << " Hz";
    }
    EXPECT_NEAR(r.model.static_gain(), 1.0, 1e-12);
  }
}

// A structure's receptance in the contract's pure form (β = 0): two close modes and a third,
// no servo, G(0) free.
TEST(ModalFit, FitsAStructuralFrfWithoutTheStaticGainConstraint) {
  ModalModel truth;
  truth.modes.push_back({100.0, 0.02, 4.0e4, 0.0});
  truth.modes.push_back({108.0, 0.03, -2.0e4, 0.0});
  truth.modes.push_back({300.0, 0.01, 1.5e5, 0.0});
  const frf::FrfData data =
      test::make_frf([&](auto s) { return truth.evaluate_s(s); }, 20.0, 600.0, 0.5);
  ModalFitOptions o;
  o.residues.constrain_static_gain = false;
  const ModalFitResult r = fit_modal_model(data, o);
  expect_modes(r.model, truth, {1e-4, 1e-3, 1e-3}, "structure");
  for (const Mode& m : r.model.modes) {
    EXPECT_NEAR(m.residue_s, 0.0, 1e-4 * std::abs(m.residue) / m.omega_rad_per_s());
  }
  EXPECT_NEAR(r.model.direct_term, 0.0, 1e-5);
  EXPECT_FALSE(r.summary.static_gain_constrained);
}

TEST(ModalFit, FindsNoModeInASmoothServoResponse) {
  test::PoleZeroSystem g;
  g.add_pole_pair(22.0, 0.95);
  g.add_real_pole(60.0);
  g.add_real_zero(30.0);
  g.set_static_gain(1.0);
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    test::NoiseModel noise;
    noise.output_noise_psd = 5e-4;
    noise.seed = seed;
    const ModalFitResult r = fit_modal_model(
        test::make_frf([&](auto s) { return g.evaluate_s(s); }, 1.0, 300.0, 1.0, noise));
    EXPECT_TRUE(r.model.modes.empty()) << r.summary.brief_report();
    for (double f : {5.0, 20.0, 50.0, 100.0}) {
      const std::complex<double> h = g.evaluate_s({0.0, kTwoPi * f});
      EXPECT_LT(std::abs(r.model.evaluate(f) - h), 0.03 * std::abs(h)) << f << " Hz";
    }
  }
}

// The last structural mode of a feed drive is often heavily damped (ζ ≈ 0.2–0.3) and lies near the
// top of the coherent band, where the stabilisation diagram does not stabilise it. It must still
// be fitted as one term: not dropped, and not emulated by two near-equal damped pairs with large
// residues of opposite sign (which fit the noise and extrapolate wildly above the band).
TEST(ModalFit, FitsAHeavilyDampedModeAtTheTopOfTheBandAsOneTerm) {
  test::PoleZeroSystem g = test::seed_paper_system();
  g.add_pole_pair(250.0, 0.22);
  g.set_static_gain(1.0);
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    test::NoiseModel noise;
    noise.output_noise_psd = 5e-5;
    noise.seed = seed;
    const frf::FrfData data =
        test::make_frf([&](auto s) { return g.evaluate_s(s); }, kImpulseLineSpacing_hz, 300.0,
                       kImpulseLineSpacing_hz, noise, kImpulseWindowTau_s);
    const ModalFitResult r = fit_modal_model(data);
    const std::string what = "seed " + std::to_string(seed) + "\n" + r.summary.brief_report();
    std::vector<Mode> terms = r.model.modes;
    terms.insert(terms.end(), r.model.damped_pairs.begin(), r.model.damped_pairs.end());
    int near_250 = 0;
    for (const Mode& m : terms) {
      if (std::abs(m.frequency_hz - 250.0) > 0.05 * 250.0) continue;
      ++near_250;
      EXPECT_NEAR(m.damping_ratio, 0.22, 0.25 * 0.22) << what;
    }
    EXPECT_EQ(near_250, 1) << what;
    for (const Mode& p : r.model.damped_pairs) {
      for (const Mode& q : r.model.damped_pairs) {
        if (&p == &q) continue;
        const std::complex<double> s(0.0, std::sqrt(p.omega_rad_per_s() * q.omega_rad_per_s()));
        const bool close =
            std::abs(p.frequency_hz - q.frequency_hz) <
            std::max(p.damping_ratio * p.frequency_hz, q.damping_ratio * q.frequency_hz);
        EXPECT_FALSE(close && std::abs(p.evaluate_s(s) + q.evaluate_s(s)) <
                                  0.5 * (std::abs(p.evaluate_s(s)) + std::abs(q.evaluate_s(s))))
            << "cancelling couple at " << p.frequency_hz << " and " << q.frequency_hz << " Hz, "
            << what;
      }
    }
    for (double f = 1.0; f <= 260.0; f *= 1.02) {
      const double truth = std::abs(g.evaluate_s({0.0, kTwoPi * f}));
      EXPECT_LT(std::abs(std::abs(r.model.evaluate(f)) / truth - 1.0), 0.03)
          << f << " Hz, " << what;
    }
    EXPECT_LE(r.summary.above_band_peak_ratio, 1.0 + 1e-9) << what;
  }
}

TEST(ModalFit, ReportsOrdersPolesModesAndReasons) {
  const ModalFitResult r = fit_modal_model(seed_data({}, 1.0, 0.0));
  const ModalFitSummary& s = r.summary;
  EXPECT_EQ(s.orders.front(), 4);
  EXPECT_EQ(s.orders.back(), 64);
  EXPECT_EQ(s.poles_per_order.size(), s.orders.size());
  EXPECT_EQ(s.modes.size(), r.model.modes.size());
  int used = 0;
  for (const ClusterReport& c : s.clusters) {
    EXPECT_FALSE(c.reason.empty());
    used += c.decision == ClusterDecision::mode ? 1 : 0;
  }
  EXPECT_EQ(used, 4);
  const std::string report = s.brief_report();
  for (const char* part : {"LSCF orders 4-64", "Modes (4):", "G(0) = 1 (imposed)", "stable over",
                           "never stable", "RMS relative error"}) {
    EXPECT_NE(report.find(part), std::string::npos) << part << "\n" << report;
  }
  EXPECT_GT(r.diagram.count(PoleStability::stable), 50u);
  EXPECT_EQ(r.diagram.to_csv().rfind("order,frequency_hz,damping_ratio,real,class\n", 0), 0u);
}

TEST(ModalFit, RejectsInvalidOptionsNamingTheField) {
  ModalFitOptions o;
  o.lscf.max_order = 2;
  try {
    o.validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "ModalFitOptions.lscf.max_order");
  }
  o = {};
  o.selection.search_damping_ratios = {0.1};
  EXPECT_THROW(o.validate(), InputError);
  EXPECT_THROW(fit_modal_model(seed_data({}, 1.0, 0.0), o), InputError);
}

TEST(ModalFit, RejectsMismatchedFrfData) {
  frf::FrfData data = seed_data({}, 1.0, 0.0);
  data.coherence.resize(10);
  try {
    fit_modal_model(data);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "FrfData.coherence");
  }
}

}  // namespace
}  // namespace drivecal::modal
