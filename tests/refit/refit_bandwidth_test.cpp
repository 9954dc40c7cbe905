// The compensator of `drivecal refit` on the TRUE disturbance FRF (issue 3 §4: ≥ 250 Hz by the
// ±10 % criterion on |C(e^{jωT})·G(jω)|), not only on the fitted model, measured beside the
// bandwidth on the fit (validation.bandwidth_hz) and the uncompensated one:
// - the independent plant of tests/refit (drive_plant.hpp), both axes of the shared fixture, and
//   two further physically plausible drives of the same structure (other stiffnesses, masses,
//   inertia and loop tuning), so that the pipeline is not tuned to the two;
// - virtual-tnc's default X axis: an impulse record of lib/sim's machine made in process
//   (virtual_tnc_impulse.hpp, fixed seeds), against sim::disturbance_frf.
// DRIVECAL_REFIT_DEBUG=1 prints the fit against the truth, the model's terms and the tuning trace.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

#include "drivecal/compensator/bandwidth.hpp"
#include "drivecal/compensator/frequency_response.hpp"
#include "drivecal/sim/disturbance_frf.hpp"
#include "refit_fixture.hpp"
#include "virtual_tnc_impulse.hpp"

namespace drivecal::refit {
namespace {

using testing::axis_result;
using testing::fixture;
using testing::IndependentPlant;

constexpr double kTargetHz = 250.0;  // issue 3 §4

struct Bandwidths {
  double true_hz = 0;           // C on the true FRF
  double fit_hz = 0;            // validation.bandwidth_hz (C on the fitted model)
  double uncompensated_hz = 0;  // |G_true| alone
  double uncompensated_fit_hz = 0;
  double noise_rms_gain = 0;
  double measured_hz = 0;  // validation.measured_bandwidth_hz (C on the measured FRF)
  double measured_band_max_hz = 0;
  // C on the true FRF by ±15 %: the resolution of the measured check, which resolves ±2.5 % (1σ)
  // on averaged lines (docs/compensator.md, "Validation on the measured FRF"; as
  // tests/scenarios/refit_scenario_test.cpp).
  double true_resolution_hz = 0;
  double verified_hz() const { return std::min(fit_hz, measured_hz); }
};

Bandwidths measure(const AxisRefit& a, const compensator::FrfFunction& truth) {
  Bandwidths b;
  const auto& c = *a.compensator;
  const double nyquist_hz = 0.5 / c.compensator.sample_time_s;
  b.true_hz = compensator::compensated_bandwidth_hz(c.compensator, truth);
  compensator::BandwidthOptions resolution;
  resolution.tolerance = 0.15;
  b.true_resolution_hz = compensator::compensated_bandwidth_hz(c.compensator, truth, resolution);
  b.fit_hz = c.bandwidth_hz;
  b.uncompensated_hz = compensator::uncompensated_bandwidth_hz(truth, nyquist_hz);
  b.uncompensated_fit_hz = c.uncompensated_bandwidth_hz;
  b.noise_rms_gain = c.noise_rms_gain;
  if (c.measured) {
    b.measured_hz = c.measured->bandwidth_hz;
    b.measured_band_max_hz = c.measured->reliable_max_hz;
  }
  return b;
}

void print_debug(const AxisRefit& a, const compensator::FrfFunction& truth) {
  const compensator::TransferEvaluator c(a.compensator->compensator);
  std::cout << a.compensator->brief_report() << "\n" << a.modal->summary.brief_report() << "\n";
  for (double f : {0.0, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 300.0, 400.0, 600.0, 1000.0}) {
    std::cout << "  f " << f << " |G_fit| " << std::abs(a.modal->model.evaluate(f)) << " |G_true| "
              << std::abs(truth(f)) << " |C| " << std::abs(c.frequency_response(f))
              << " |C G_true| " << std::abs(c.frequency_response(f) * truth(f)) << "\n";
  }
  for (const auto& m : a.modal->model.modes)
    std::cout << "  mode " << m.frequency_hz << " z " << m.damping_ratio << " a " << m.residue
              << " b " << m.residue_s << "\n";
  for (const auto& m : a.modal->model.damped_pairs)
    std::cout << "  pair " << m.frequency_hz << " z " << m.damping_ratio << " a " << m.residue
              << " b " << m.residue_s << "\n";
  for (const auto& p : a.modal->model.real_poles)
    std::cout << "  real pole " << p.frequency_hz << " r " << p.residue << "\n";
  std::cout << "  direct " << a.modal->model.direct_term << "\n";
  const auto& fd = a.frf->frf;
  for (std::size_t k = 0; k < fd.frequency_hz.size(); k += 8) {
    const double f = fd.frequency_hz[k];
    constexpr double kDeg = 180.0 / 3.141592653589793;
    std::cout << "  line " << f << " |H1| " << std::abs(fd.h1[k]) << " fit "
              << std::abs(a.modal->model.evaluate(f)) << " true " << std::abs(truth(f)) << " coh "
              << fd.coherence[k] << " arg(H1/G_true) " << kDeg * std::arg(fd.h1[k] / truth(f))
              << " deg, arg(G_fit/G_true) "
              << kDeg * std::arg(a.modal->model.evaluate(f) / truth(f)) << " deg\n";
  }
  for (const auto& t : a.compensator->trace) {
    std::cout << "  x=" << t.log10_noise_ratio << " f_c=" << t.output_filter_corner_hz
              << " Q=" << t.output_filter_quality << " bw=" << t.bandwidth_hz
              << " gain=" << t.noise_rms_gain << " feasible=" << t.feasible << "\n";
  }
}

// Prints the measurement and checks the target on the true plant, the noise limit, and that the
// profile's own figure describes what the machine gets.
void expect_bandwidth_targets(const AxisRefit& a, const compensator::FrfFunction& truth,
                              const std::string& name, double target_hz = kTargetHz) {
  ASSERT_TRUE(a.compensator) << name << ": " << (a.errors.empty() ? "" : a.errors.back());
  const Bandwidths b = measure(a, truth);
  std::cout << "[ measured ] " << name << ": bandwidth on the true FRF " << b.true_hz
            << " Hz, on the fit " << b.fit_hz << " Hz, on the measured FRF " << b.measured_hz
            << " Hz (coherent to " << b.measured_band_max_hz << " Hz), uncompensated "
            << b.uncompensated_hz << " Hz (fit " << b.uncompensated_fit_hz
            << " Hz), noise RMS gain " << b.noise_rms_gain << "; " << a.modal->model.modes.size()
            << " modes, fit band " << a.modal->summary.band_min_hz << "-"
            << a.modal->summary.band_max_hz << " Hz (on the extrapolated fit "
            << a.compensator->extrapolated_bandwidth_hz << " Hz)\n";
  if (std::getenv("DRIVECAL_REFIT_DEBUG")) print_debug(a, truth);
  EXPECT_GE(b.true_hz, target_hz) << name << ": on the fit " << b.fit_hz << " Hz";
  // What the profile claims is what the machine gets, within the criterion's 10 %.
  // What the profile claims (the lower of the fitted model's and the measured FRF's figure) is not
  // more than the machine gets, within the criterion's 10 % (the fit's figure alone may be: on
  // virtual-tnc's X it is claimed up to the fit's band, 331-344 Hz, where the machine gets
  // 303-322).
  // Strictly (±10 % on the true FRF) it is reported; asserted at the measured check's resolution.
  // (Before the check counted the correlation of the FRF's lines in its error, V3 of
  // docs/compensator.md §7a, virtual-tnc seed 3 claimed 336 Hz against 302 Hz true, +11 %: the
  // check's understated error passed H1's noise for verification up to 300 Hz. Now the claim is
  // the data's coherent end there, 266 Hz, against 314 Hz true.)
  ASSERT_TRUE(a.compensator->measured) << name;
  if (b.verified_hz() > 1.10 * b.true_hz + 1.0) {
    std::cout << "[ measured ] " << name << ": strictly over-claimed: " << b.verified_hz()
              << " Hz against " << b.true_hz << " Hz true (±10 %), " << b.true_resolution_hz
              << " Hz (±15 %)\n";
  }
  EXPECT_LE(b.verified_hz(), 1.10 * b.true_resolution_hz + 1.0)
      << name << ": " << a.compensator->measured->brief_report();
  EXPECT_GE(b.verified_hz(), 0.8 * b.true_hz) << name << ": the check is far too pessimistic";
  EXPECT_LE(b.noise_rms_gain, compensator::CompensatorOptions{}.max_noise_rms_gain * (1 + 1e-9));
  EXPECT_LT(b.uncompensated_hz, 30.0) << name;
}

compensator::FrfFunction truth_of(const IndependentPlant& plant) {
  return [&plant](double f) { return plant.true_frf(f); };
}

TEST(RefitBandwidth, ReachesTwoHundredFiftyHertzOnTheIndependentPlantsTrueFrfOnX) {
  expect_bandwidth_targets(axis_result("X"), truth_of(fixture().plant_x), "independent X");
}

TEST(RefitBandwidth, ReachesTwoHundredFiftyHertzOnTheIndependentPlantsTrueFrfOnY) {
  // Y's last mode lies below 250 Hz and its |G| falls to 0.05 there: the noise limit leaves a thin
  // margin (254 Hz with the exact model, docs/compensator.md §10). The measured FRF limits the
  // tuning only where it shows a violation beyond its own (line-correlated) error (§7a); when its
  // noise alone could (244.6 Hz here before) it cost the target.
  expect_bandwidth_targets(axis_result("Y"), truth_of(fixture().plant_y), "independent Y");
}

// Two more drives of the same structure (drive_plant.hpp): a stiffer nut under a lighter table
// and a heavier motor with a softer nut and a slower velocity loop.
TEST(RefitBandwidth, ReachesTwoHundredFiftyHertzOnOtherPlausibleDrives) {
  IndependentPlant stiff;
  stiff.drive.seed = 41;
  stiff.structure.nut_stiffness_N_per_m = 3.5e8;
  stiff.structure.table_mass_kg = 300.0;
  stiff.seed = 43;
  IndependentPlant slow;
  slow.drive.seed = 61;
  slow.drive.load_inertia_kgm2 = 0.0020;
  slow.structure.motor_inertia_kgm2 = 0.0030;
  slow.structure.velocity_loop_hz = 45.0;
  slow.structure.nut_stiffness_N_per_m = 1.6e8;
  slow.seed = 63;
  const capture::Capture capture =
      testing::make_capture({{"X", testing::make_independent_runs(stiff, "X")},
                             {"Y", testing::make_independent_runs(slow, "Y")}},
                            "variants.h5");
  const RefitResult r = refit_capture(capture, "0123");
  ASSERT_EQ(r.axes.size(), 2u);
  expect_bandwidth_targets(r.axes[0], truth_of(stiff), "stiff nut, light table");
  expect_bandwidth_targets(r.axes[1], truth_of(slow), "heavy motor, slow velocity loop");
}

// virtual-tnc's default X axis: the impulse part of refit_axis (FRF, modal fit, compensator at
// 10 kHz) on records of the simulated machine, two seeds.
TEST(RefitBandwidth, ReachesTwoHundredFiftyHertzOnVirtualTncsXAxisTrueFrf) {
  for (std::uint64_t seed : {3u, 4u}) {
    const sim::MachineDefinition machine = testing::linear_default_machine(seed);
    const testing::VirtualTncImpulse record = testing::simulate_virtual_tnc_impulse(machine);
    capture::Capture capture;
    capture.source = "virtual-tnc-x.h5";
    capture.axes["X"] = record.datasheet;
    capture.runs.push_back(record.run);
    const AxisRefit a = refit_axis(capture, "X", nullptr, &capture.runs.back(), 10000.0, {});
    const auto truth = [&machine](double f) { return sim::disturbance_frf(machine, 0, f); };
    expect_bandwidth_targets(a, truth, "virtual-tnc X, seed " + std::to_string(seed));
  }
}

}  // namespace
}  // namespace drivecal::refit
