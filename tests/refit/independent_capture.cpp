#include "independent_capture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "drivecal/capture/capture_writer.hpp"
#include "drivecal/capture/format.hpp"
#include "drivecal/capture/run_copy.hpp"

namespace drivecal::refit::testing {

std::complex<double> IndependentPlant::true_frf(double frequency_hz) const {
  ClosedLoopDrive synced = structure;  // the datasheet values the impulse run uses
  synced.torque_constant_Nm_per_A = drive.torque_constant_Nm_per_A;
  synced.lead_mm = drive.lead_mm;
  synced.efficiency = 0.9;
  return synced.disturbance_frf(frequency_hz);
}

IndependentAxisRuns make_independent_runs(const IndependentPlant& plant, const std::string& axis) {
  IndependentAxisRuns out;
  auto sweep = identify::testing::simulate_synthetic_sweep(plant.drive, plant.sweep);
  out.datasheet = sweep.datasheet;
  out.sweep = std::move(sweep.run);
  out.sweep.name = "sweep_" + axis + "_1";
  out.sweep.axis = axis;

  // The hits: half-sine pulses as exact sample means, then the drive's response.
  const double fs = plant.impulse_rate_hz;
  const auto n =
      static_cast<std::size_t>(std::llround((2.5 + plant.hits * plant.hit_spacing_s) * fs));
  auto pulses = frf::test::regular_hits(static_cast<std::size_t>(plant.hits), 1.0,
                                        plant.hit_spacing_s, 0.1, plant.seed);
  std::vector<double> force_N(n, 0.0);
  for (auto& p : pulses) {
    p.peak_N *= plant.hit_peak_N / 400.0;
    const auto first = static_cast<std::size_t>(std::floor(p.t_s * fs));
    const auto last =
        std::min(n, static_cast<std::size_t>(std::ceil((p.t_s + p.width_s) * fs)) + 1);
    for (std::size_t i = first; i < last; ++i) {
      force_N[i] += frf::test::half_sine_mean(
          static_cast<double>(i) / fs, static_cast<double>(i + 1) / fs, p.t_s, p.width_s, p.peak_N);
    }
  }
  ClosedLoopDrive structure = plant.structure;
  structure.torque_constant_Nm_per_A = out.datasheet.torque_constant_Nm_per_A;
  structure.lead_mm = out.datasheet.screw_lead_mm;
  structure.efficiency = out.datasheet.efficiency;
  const std::vector<double> torque_Nm = structure.simulate_torque_Nm(force_N, fs);
  std::mt19937_64 rng(plant.seed + 1);
  std::normal_distribution<double> normal(0.0, 1.0);

  capture::Run& run = out.impulse;
  run.name = "impulse_" + axis + "_1";
  run.kind = capture::RunKind::kImpulse;
  run.axis = axis;
  run.sample_rate_hz = plant.impulse_rate_hz;
  auto& time = run.datasets[std::string(capture::kTime)];
  auto& current = run.datasets[std::string(capture::kCurrent)];
  auto& velocity = run.datasets[std::string(capture::kVelocity)];
  auto& force = run.datasets[std::string(capture::kHammerForce)];
  time.unit = "s";
  current.unit = "A";
  velocity.unit = "rad/s";
  force.unit = "N";
  const double lsb_A = plant.drive.current_lsb_A;
  for (std::size_t i = 0; i < n; ++i) {
    time.values.push_back(static_cast<double>(i) / fs);
    // The drive also carries the sweep plant's constant load (a vertical axis's net weight).
    const double current_A =
        (plant.drive.load_torque_Nm + torque_Nm[i] + plant.output_noise_std_Nm * normal(rng)) /
        out.datasheet.torque_constant_Nm_per_A;
    current.values.push_back(lsb_A * std::round(current_A / lsb_A));  // ADC quantisation
    velocity.values.push_back(0.0);
    force.values.push_back(force_N[i] + plant.force_noise_std_N * normal(rng));
  }
  run.samples = time.values.size();
  return out;
}

capture::Capture make_capture(const std::vector<std::pair<std::string, IndependentAxisRuns>>& axes,
                              const std::string& source) {
  capture::Capture c;
  c.source = source;
  c.machine = "independent test plant";
  for (const auto& [name, runs] : axes) {
    c.axes[name] = runs.datasheet;
    if (!runs.sweep.name.empty()) c.runs.push_back(runs.sweep);
    if (!runs.impulse.name.empty()) c.runs.push_back(runs.impulse);
  }
  return c;
}

void write_capture_file(const capture::Capture& capture, const std::string& path) {
  std::map<std::string, capture::AxisParameters> axes(capture.axes.begin(), capture.axes.end());
  auto writer = capture::CaptureWriter::create(path, capture.machine, axes);
  for (const auto& run : capture.runs) capture::write_run(writer, run);
}

}  // namespace drivecal::refit::testing
