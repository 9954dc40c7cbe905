#pragma once
// The simulated machine's true drive parameters in the form `drivecal refit` identifies them
// (motor side, per feed axis): what a profile made from virtual-tnc's captures is compared with
// (`virtual-tnc --print-truth`, scripts/demo.sh, the identification tests). Only virtual-tnc can
// say this; a real machine's truth is what the commissioning measures.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "drivecal/physics/lugre.hpp"
#include "drivecal/profile/profile.hpp"
#include "drivecal/sim/machine_definition.hpp"

namespace drivecal::sim {

struct DriveTruth {
  std::string axis;
  double torque_constant_Nm_per_A = 0;  // the datasheet values the control reports
  double screw_lead_mm = 0;
  double efficiency = 0;
  // J_e = J_rotor + J_hubs + J_screw + m_t·(l/2π)²/η: the table's mass as the motor accelerates it
  // through the screw's efficiency (seed paper eq. 1 with the screw's loss on the load side).
  double equivalent_inertia_kgm2 = 0;
  physics::LuGreParameters friction_positive;  // motor side, N·m, rad/s
  physics::LuGreParameters friction_negative;
  // The table's constant force (net weight of a vertical axis) at the motor through the screw:
  // the profile's load_torque_Nm (contract sign of T_c).
  double load_torque_Nm = 0;
};

// Per feed axis of the definition, in its order.
std::vector<DriveTruth> drive_truth(const MachineDefinition& definition);

// {"format": "virtual-tnc-truth", "axes": {"X": {...}}}: the profile's field names.
nlohmann::ordered_json to_json(const std::vector<DriveTruth>& truth);

// A table for a terminal: per axis of the profile that the machine has, J_e and the friction per
// direction, identified against true with the relative error; axes the profile lacks are named.
std::string compare_with_profile(const std::vector<DriveTruth>& truth,
                                 const profile::Profile& profile);

}  // namespace drivecal::sim
