#include "virtual_tnc_impulse.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "drivecal/capture/format.hpp"
#include "drivecal/sim/machine.hpp"

namespace drivecal::refit::testing {

// virtual-tnc's scope records the current as integers of 0.1 mA (lib/tncserver).
constexpr double kScopeCurrentResolution_A = 1e-4;

sim::MachineDefinition linear_default_machine(std::uint64_t seed) {
  sim::MachineDefinition d = sim::default_machine();
  d.switches.friction = false;
  d.seed = seed;
  return d;
}

VirtualTncImpulse simulate_virtual_tnc_impulse(const sim::MachineDefinition& machine,
                                               const VirtualTncImpulseOptions& options) {
  const double steps_per_sample = machine.step_rate_hz / options.sample_rate_hz;
  const auto divider = static_cast<long>(std::lround(steps_per_sample));
  if (divider < 1 || std::abs(steps_per_sample - static_cast<double>(divider)) > 1e-9) {
    throw std::invalid_argument("sample rate must divide the step rate");
  }
  const auto& axis = machine.axes[static_cast<std::size_t>(options.axis)];
  VirtualTncImpulse out;
  out.datasheet = {axis.datasheet.torque_constant_Nm_per_A, axis.datasheet.screw_lead_mm,
                   axis.datasheet.efficiency};
  capture::Run& run = out.run;
  run.name = "impulse_" + axis.name + "_1";
  run.kind = capture::RunKind::kImpulse;
  run.axis = axis.name;
  run.sample_rate_hz = options.sample_rate_hz;
  auto& time = run.datasets[std::string(capture::kTime)];
  auto& current = run.datasets[std::string(capture::kCurrent)];
  auto& velocity = run.datasets[std::string(capture::kVelocity)];
  auto& force = run.datasets[std::string(capture::kHammerForce)];
  time.unit = "s";
  current.unit = "A";
  velocity.unit = "rad/s";
  force.unit = "N";

  sim::Machine m(machine);
  const double duration_s =
      options.first_hit_s + (options.hits - 1) * options.hit_interval_s + options.tail_s;
  const auto samples = static_cast<long>(std::floor(duration_s * options.sample_rate_hz));
  int swung = 0;
  for (long k = 0; k < samples; ++k) {
    const double t_s = static_cast<double>(k) / options.sample_rate_hz;
    if (swung < options.hits && t_s >= options.first_hit_s + swung * options.hit_interval_s) {
      sim::HammerSwing swing;
      swing.axis = options.axis;
      swing.double_hit = false;  // the record's hits are all usable (rejection is tested in frf)
      swing.overload = false;
      m.swing_hammer(swing);
      ++swung;
    }
    for (long s = 0; s < divider; ++s) m.step();
    const sim::Signals& sig = m.signals();
    const auto& a = sig.axes[static_cast<std::size_t>(options.axis)];
    time.values.push_back(t_s);
    current.values.push_back(kScopeCurrentResolution_A *
                             std::round(a.actual_current_A / kScopeCurrentResolution_A));
    velocity.values.push_back(a.motor_velocity_rad_per_s);
    force.values.push_back(sig.hammer_force_N);
  }
  run.samples = time.values.size();
  return out;
}

}  // namespace drivecal::refit::testing
