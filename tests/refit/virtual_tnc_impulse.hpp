#pragma once
// A virtual-tnc-like impulse run made in process, deterministic for the machine's seed: the
// simulated machine of lib/sim (drivecal::sim::Machine, the same model virtual-tnc runs) holds an
// axis at standstill while its simulated operator swings the hammer at a fixed rhythm; the
// current, motor speed and hammer force are sampled like virtual-tnc's scope at 10 kHz. The
// axis's true disturbance FRF is sim::disturbance_frf (friction off: the standstill record is
// then linear, as the traversing record of a real commissioning is around its feed).

#include <cstdint>

#include "drivecal/capture/axis_parameters.hpp"
#include "drivecal/capture/capture.hpp"
#include "drivecal/sim/machine_definition.hpp"

namespace drivecal::refit::testing {

struct VirtualTncImpulseOptions {
  int axis = 0;                     // 0 = X
  int hits = 10;                    // as `drivecal capture impulse --hits 10`
  double hit_interval_s = 2.0;      // the operator's rhythm (acquire::CaptureJob default)
  double first_hit_s = 1.0;         // the noise record before it
  double tail_s = 1.5;              // recorded after the last hit
  double sample_rate_hz = 10000.0;  // must divide the machine's step rate
};

struct VirtualTncImpulse {
  capture::Run run;  // "impulse_<axis>_1"
  capture::AxisParameters datasheet;
};

// `machine` as given (its seed, switches and hammer); throws std::invalid_argument if the sample
// rate does not divide the step rate.
VirtualTncImpulse simulate_virtual_tnc_impulse(const sim::MachineDefinition& machine,
                                               const VirtualTncImpulseOptions& options = {});

// virtual-tnc's default machine with friction off (seed `seed`).
sim::MachineDefinition linear_default_machine(std::uint64_t seed);

}  // namespace drivecal::refit::testing
