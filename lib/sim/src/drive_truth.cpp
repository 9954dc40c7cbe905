#include "drivecal/sim/drive_truth.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "drivecal/physics/drive.hpp"
#include "drivecal/profile/profile_io.hpp"

namespace drivecal::sim {

namespace {

// The name padded to `width` characters on a terminal (UTF-8: one column per code point).
std::string padded(const std::string& name, std::size_t width) {
  std::size_t columns = 0;
  for (const unsigned char c : name) columns += (c & 0xC0) != 0x80 ? 1 : 0;
  return name + std::string(columns < width ? width - columns : 0, ' ');
}

std::string row(const std::string& name, double identified, double truth) {
  char numbers[96];
  const double error = truth != 0.0 ? 100.0 * (identified - truth) / std::abs(truth) : 0.0;
  std::snprintf(numbers, sizeof numbers, " %12.5g %12.5g %+8.1f %%\n", identified, truth, error);
  return "  " + padded(name, 22) + numbers;
}

void friction_rows(std::ostringstream& out, const char* sign, const physics::LuGreParameters& id,
                   const physics::LuGreParameters& t) {
  const std::string s(sign);
  out << row("T_C" + s + " N·m", id.coulomb_Nm, t.coulomb_Nm)
      << row("T_S" + s + " N·m", id.static_Nm, t.static_Nm)
      << row("v_s" + s + " rad/s", id.stribeck_velocity_rad_s, t.stribeck_velocity_rad_s)
      << row("σ2" + s + " N·m·s/rad", id.viscous_Nms_per_rad, t.viscous_Nms_per_rad)
      << row("σ0" + s + " N·m/rad", id.sigma0_Nm_per_rad, t.sigma0_Nm_per_rad)
      << row("σ1" + s + " N·m·s/rad", id.sigma1_Nms_per_rad, t.sigma1_Nms_per_rad);
}

}  // namespace

std::string compare_with_profile(const std::vector<DriveTruth>& truth,
                                 const profile::Profile& profile) {
  std::ostringstream out;
  for (const DriveTruth& t : truth) {
    const auto it = profile.axes.find(t.axis);
    if (it == profile.axes.end()) {
      out << "axis " << t.axis << ": not in the profile\n";
      continue;
    }
    const profile::AxisProfile& a = it->second;
    char head[64];
    std::snprintf(head, sizeof head, " %12s %12s %10s\n", "identified", "true", "error");
    out << padded("axis " + t.axis, 24) << head
        << row("J_e kg·m²", a.inertia_kgm2, t.equivalent_inertia_kgm2);
    if (t.load_torque_Nm != 0.0 || a.load_torque_Nm) {
      out << row("T_L N·m", a.load_torque_Nm.value_or(0.0), t.load_torque_Nm);
    }
    friction_rows(out, "+", a.friction, t.friction_positive);
    friction_rows(out, "−", a.friction_negative.value_or(a.friction), t.friction_negative);
  }
  return out.str();
}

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
    t.load_torque_Nm = physics::torque_from_force_Nm(a.table.constant_force_N, a.screw.lead_mm,
                                                     a.screw.efficiency);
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
                    {"friction", profile::friction_to_json(t.friction_positive)},
                    {"friction_negative", profile::friction_to_json(t.friction_negative)},
                    {"load_torque_Nm", t.load_torque_Nm}};
  }
  return {{"format", "virtual-tnc-truth"}, {"format_version", 1}, {"axes", axes}};
}

}  // namespace drivecal::sim
