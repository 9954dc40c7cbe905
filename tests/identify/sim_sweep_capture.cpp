#include "sim_sweep_capture.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "drivecal/nc/program.hpp"
#include "drivecal/physics/drive.hpp"
#include "drivecal/sim/drive_truth.hpp"
#include "drivecal/sim/machine.hpp"

namespace drivecal::identify::testing {
namespace {

// Rounds to integers of `resolution` (0: unchanged), as a scope records its channels.
double quantise(double value, double resolution) {
  return resolution > 0.0 ? std::round(value / resolution) * resolution : value;
}

}  // namespace

SimSweep simulate_sweep(const sim::MachineDefinition& machine, SimSweepOptions options) {
  sim::Machine m(machine);
  const sim::AxisDefinition& axis = machine.axes[static_cast<std::size_t>(options.axis)];
  acquire::SweepProgramOptions& po = options.program;
  po.axis = static_cast<char>('X' + options.axis);
  if (options.use_machine_limits) {
    const nc::InterpolatorLimits limits = m.interpolator_limits();
    po.travel_min_mm = axis.limits.travel_min_mm;
    po.travel_max_mm = axis.limits.travel_max_mm;
    po.start_mm = axis.limits.home_mm;
    po.lead_mm = axis.datasheet.screw_lead_mm;
    po.rapid_mm_per_min = limits.max_feed_mm_per_min;
    po.acceleration_mm_per_s2 = limits.max_acceleration_mm_per_s2;
  }
  SimSweep out;
  out.program = acquire::make_sweep_program(po);
  out.datasheet = {axis.datasheet.torque_constant_Nm_per_A, axis.datasheet.screw_lead_mm,
                   axis.datasheet.efficiency};
  m.load_program(nc::parse_program(out.program.text, out.program.file_name, m.setpoint_mm()));
  m.cycle_start();

  const double steps_per_sample = machine.step_rate_hz / options.sample_rate_hz;
  const auto divider = static_cast<long>(std::lround(steps_per_sample));
  if (divider < 1 || std::abs(steps_per_sample - static_cast<double>(divider)) > 1e-9) {
    throw std::invalid_argument("sample rate must divide the step rate");
  }
  capture::Run& run = out.run;
  run.name = "sweep_" + axis.name;
  run.kind = capture::RunKind::kSweep;
  run.axis = axis.name;
  run.sample_rate_hz = options.sample_rate_hz;
  auto& time = run.datasets["time"];
  auto& current = run.datasets["current"];
  auto& velocity = run.datasets["velocity"];
  auto& position = run.datasets["position"];
  auto& nominal = run.datasets["nominal_current"];
  auto& block = run.datasets["block_number"];
  time.unit = "s";
  current.unit = nominal.unit = "A";
  velocity.unit = "rad/s";
  position.unit = "mm";
  block.unit = "1";
  const double limit_s = 3.0 * out.program.duration_s + 30.0;
  const double t0 = m.time_s();
  long tick = 0;
  while (m.signals().program_state == sim::ProgramState::kRunning && m.time_s() - t0 < limit_s) {
    m.step();
    if (++tick % divider != 0) continue;
    const sim::Signals& s = m.signals();
    const sim::AxisSignals& a = s.axes[static_cast<std::size_t>(options.axis)];
    time.values.push_back(s.t_s - t0);
    current.values.push_back(quantise(a.actual_current_A, options.current_resolution_A));
    velocity.values.push_back(
        quantise(a.motor_velocity_rad_per_s, options.velocity_resolution_rad_per_s));
    position.values.push_back(quantise(a.position_mm, options.position_resolution_mm));
    nominal.values.push_back(quantise(a.nominal_current_A, options.current_resolution_A));
    block.values.push_back(static_cast<double>(s.block_number));
  }
  if (m.signals().program_state != sim::ProgramState::kFinished) {
    throw std::runtime_error("sweep program did not finish (state " +
                             std::to_string(static_cast<int>(m.signals().program_state)) + ")");
  }
  run.samples = time.values.size();
  return out;
}

double true_equivalent_inertia_kgm2(const sim::AxisDefinition& axis) {
  sim::MachineDefinition one;
  one.axes = {axis};
  return sim::drive_truth(one).front().equivalent_inertia_kgm2;
}

}  // namespace drivecal::identify::testing
