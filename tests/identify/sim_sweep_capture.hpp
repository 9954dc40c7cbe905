#pragma once
// A virtual-tnc-like sweep capture for the identification tests: drivecal::sim::Machine runs the
// sweep program of lib/acquire on one axis and the scope signals are sampled as a capture::Run
// (the datasets a sweep run of the contract holds, plus nominal_current and block_number).

#include <cstddef>
#include <numbers>

#include "drivecal/acquire/sweep_program.hpp"
#include "drivecal/capture/axis_parameters.hpp"
#include "drivecal/capture/capture.hpp"
#include "drivecal/sim/machine_definition.hpp"

namespace drivecal::identify::testing {

struct SimSweepOptions {
  int axis = 0;                          // 0 = X
  double sample_rate_hz = 1000.0;        // must divide the machine's step rate
  acquire::SweepProgramOptions program;  // axis, travel, lead, speeds, acceleration: set by
                                         // simulate_sweep from the machine unless overridden
  bool use_machine_limits = true;  // take travel, lead, feed and acceleration from the machine
  // Resolution of the recorded channels; 0 records the drive's values in double precision.
  // virtual-tnc's scope (lib/tncserver, scope_channels.cpp) records integers of 0.1 µm, 0.1 mA
  // and 0.001 rev/min: kVirtualTncScope below.
  double position_resolution_mm = 0.0;
  double current_resolution_A = 0.0;
  double velocity_resolution_rad_per_s = 0.0;
};

// virtual-tnc's scope resolution (position 1e-4 mm, current 1e-4 A, speed 1e-3 rev/min).
struct ScopeResolution {
  double position_mm, current_A, velocity_rad_per_s;
};
inline constexpr ScopeResolution kVirtualTncScope{1e-4, 1e-4, 1e-3 * 2.0 * std::numbers::pi / 60.0};
inline void use_scope_resolution(SimSweepOptions& o, const ScopeResolution& r = kVirtualTncScope) {
  o.position_resolution_mm = r.position_mm;
  o.current_resolution_A = r.current_A;
  o.velocity_resolution_rad_per_s = r.velocity_rad_per_s;
}

struct SimSweep {
  capture::Run run;
  capture::AxisParameters datasheet;
  acquire::SweepProgram program;
};

// Runs the program to its end (throws if the NC stops with an error).
SimSweep simulate_sweep(const sim::MachineDefinition& machine, SimSweepOptions options);

// The equivalent inertia the drive accelerates in the sim's rigid-body limit: the motor-side
// inertias J_1 + J_2 plus the table reflected through the screw, m_t·p²/η (the sim applies the
// nut force to the screw with the factor 1/η, axis_model M2), with p = l/(2π).
double true_equivalent_inertia_kgm2(const sim::AxisDefinition& axis);

}  // namespace drivecal::identify::testing
