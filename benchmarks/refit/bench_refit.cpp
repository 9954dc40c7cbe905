// drivecal refit on a three-axis capture, and where the time goes (docs/testing.md, "Benchmarks").
//   build/<dir>/benchmarks/refit/bench_refit [--benchmark_repetitions=3]
// The capture (X, Y, Z: a sweep at 1 kHz of 60–120 s and a 10-hit impulse record at 10 kHz each,
// from sim::Machine running lib/acquire's programs) is written once to a temporary file; the
// benchmark times refit_capture on that file: SHA-256, reading and validating, and per axis the
// sweep identification, FRF, modal fit and compensator (counters, seconds per refit).

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <map>

#include "drivecal/capture/capture_writer.hpp"
#include "drivecal/capture/format.hpp"
#include "drivecal/capture/run_copy.hpp"
#include "drivecal/nc/program.hpp"
#include "drivecal/refit/refit.hpp"
#include "drivecal/sim/machine.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "identify/sim_sweep_capture.hpp"

namespace {

using namespace drivecal;

// An impulse record of one axis: the axis traverses at 1000 mm/min while the simulated operator
// hits the table every 1.3 s; sampled at 10 kHz.
capture::Run impulse_run(const sim::MachineDefinition& machine, int axis_index) {
  sim::Machine m(machine);
  const auto& axis = machine.axes[static_cast<std::size_t>(axis_index)];
  const char letter = static_cast<char>('X' + axis_index);
  const double target_mm = axis.limits.travel_min_mm + 20.0;
  const std::string program =
      std::string("G90 G1 ") + letter + std::to_string(target_mm) + " F1000\nM30\n";
  m.load_program(nc::parse_program(program, "IMPULSE.I", m.setpoint_mm()));
  m.cycle_start();
  capture::Run run;
  run.name = "impulse_" + axis.name + "_1";
  run.kind = capture::RunKind::kImpulse;
  run.axis = axis.name;
  run.sample_rate_hz = 10000.0;
  auto& time = run.datasets[std::string(capture::kTime)];
  auto& current = run.datasets[std::string(capture::kCurrent)];
  auto& velocity = run.datasets[std::string(capture::kVelocity)];
  auto& force = run.datasets[std::string(capture::kHammerForce)];
  time.unit = "s";
  current.unit = "A";
  velocity.unit = "rad/s";
  force.unit = "N";
  const auto divider = static_cast<long>(std::lround(machine.step_rate_hz / run.sample_rate_hz));
  int hits = 0;
  double next_hit_s = 1.0;
  long tick = 0;
  while (m.time_s() < 1.0 + 10 * 1.3 + 1.5) {
    if (hits < 10 && m.time_s() >= next_hit_s) {
      sim::HammerSwing swing;
      swing.axis = axis_index;
      swing.double_hit = false;
      swing.overload = false;
      m.swing_hammer(swing);
      ++hits;
      next_hit_s += 1.3;
    }
    m.step();
    if (++tick % divider != 0) continue;
    const auto& s = m.signals();
    const auto& a = s.axes[static_cast<std::size_t>(axis_index)];
    time.values.push_back(static_cast<double>(time.values.size()) / run.sample_rate_hz);
    current.values.push_back(a.actual_current_A);
    velocity.values.push_back(a.motor_velocity_rad_per_s);
    force.values.push_back(s.hammer_force_N);
  }
  run.samples = time.values.size();
  return run;
}

const std::filesystem::path& capture_file() {
  static const std::filesystem::path path = [] {
    const auto p = std::filesystem::temp_directory_path() /
                   ("drivecal_bench_refit_" + std::to_string(::getpid()) + ".h5");
    const auto machine = sim::default_machine();
    std::map<std::string, capture::AxisParameters> axes;
    for (const auto& a : machine.axes) {
      axes[a.name] = {a.datasheet.torque_constant_Nm_per_A, a.datasheet.screw_lead_mm,
                      a.datasheet.efficiency};
    }
    auto writer = capture::CaptureWriter::create(p, "bench: default virtual-tnc machine", axes);
    for (int i = 0; i < 3; ++i) {
      identify::testing::SimSweepOptions options;
      options.axis = i;
      options.sample_rate_hz = 1000.0;
      auto sweep = identify::testing::simulate_sweep(machine, options);
      sweep.run.name = "sweep_" + machine.axes[static_cast<std::size_t>(i)].name + "_1";
      std::cerr << "bench_refit: axis " << sweep.run.axis << " sweep "
                << static_cast<double>(sweep.run.samples) / 1000.0 << " s at 1 kHz\n";
      capture::write_run(writer, sweep.run);
      capture::write_run(writer, impulse_run(machine, i));
    }
    return p;
  }();
  return path;
}

void BM_RefitThreeAxisCapture(benchmark::State& state) {
  const auto& path = capture_file();
  refit::RefitResult result;
  for (auto _ : state) {
    result = refit::refit_capture(path);
    benchmark::DoNotOptimize(result);
  }
  double sweep = 0, frf = 0, modal = 0, comp = 0;
  for (const auto& a : result.axes) {
    sweep += a.times.sweep_s;
    frf += a.times.frf_s;
    modal += a.times.modal_s;
    comp += a.times.compensator_s;
    if (!a.ok()) state.SkipWithError(("axis " + a.axis + " failed: " + a.errors.front()).c_str());
  }
  state.counters["read_s"] = result.read_s;
  state.counters["sweep_s"] = sweep;
  state.counters["frf_s"] = frf;
  state.counters["modal_s"] = modal;
  state.counters["compensator_s"] = comp;
  state.counters["axes_ok"] = static_cast<double>(result.profile ? result.profile->axes.size() : 0);
}
BENCHMARK(BM_RefitThreeAxisCapture)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code error;
  std::filesystem::remove(capture_file(), error);
  return 0;
}
