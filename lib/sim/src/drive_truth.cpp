#include "drivecal/sim/drive_truth.hpp"

#include "drivecal/physics/drive.hpp"

namespace drivecal::sim {

namespace {

nlohmann::ordered_json friction_json(const physics::LuGreParameters& p) {
  return {{"coulomb_Nm", p.coulomb_Nm},
          {"static_Nm", p.static_Nm},
          {"stribeck_velocity_rad_s", p.stribeck_velocity_rad_s},
          {"viscous_Nms_per_rad", p.viscous_Nms_per_rad},
          {"sigma0_Nm_per_rad", p.sigma0_Nm_per_rad},
          {"sigma1_Nms_per_rad", p.sigma1_Nms_per_rad}};
}

}  // namespace

std::vector<DriveTruth> drive_truth(const MachineDefinition& definition) {
  std::vector<DriveTruth> out;
  for (const AxisDefinition& a : definition.axes) {
    DriveTruth t;
    t.axis = a.name;
    t.torque_constant_Nm_per_A = a.datasheet.torque_constant_Nm_per_A;
    t.screw_lead_mm = a.datasheet.screw_lead_mm;
    t.efficiency = a.datasheet.efficiency;
    const double p = physics::travel_per_radian_m(a.screw.lead_mm);
    t.equivalent_inertia_kgm2 = a.motor.rotor_inertia_kgm2 + a.coupling.motor_hub_inertia_kgm2 +
                                a.coupling.screw_hub_inertia_kgm2 + a.screw.inertia_kgm2 +
                                a.table.mass_kg * p * p / a.screw.efficiency;
    t.friction_positive = a.friction.positive;
    t.friction_negative = a.friction.negative;
    out.push_back(t);
  }
  return out;
}

nlohmann::ordered_json to_json(const std::vector<DriveTruth>& truth) {
  nlohmann::ordered_json axes = nlohmann::ordered_json::object();
  for (const DriveTruth& t : truth) {
    axes[t.axis] = {{"torque_constant_Nm_per_A", t.torque_constant_Nm_per_A},
                    {"screw_lead_mm", t.screw_lead_mm},
                    {"efficiency", t.efficiency},
                    {"inertia_kgm2", t.equivalent_inertia_kgm2},
                    {"friction", friction_json(t.friction_positive)},
                    {"friction_negative", friction_json(t.friction_negative)}};
  }
  return {{"format", "virtual-tnc-truth"}, {"format_version", 1}, {"axes", axes}};
}

}  // namespace drivecal::sim
