#include "drivecal/process/process_state.hpp"

#include <algorithm>

#include "drivecal/core/error.hpp"
#include "layout.hpp"

namespace drivecal::process {

void StateTable::reserve(std::size_t rows) {
  const std::size_t teeth = rows * static_cast<std::size_t>(std::max(flutes, 0));
  for (const auto& column : detail::state_columns()) {
    std::visit(
        [&](auto member) {
          (this->*member).reserve(column.width == detail::Width::kFlutes ? teeth : rows);
        },
        column.member);
  }
}

void StateTable::clear() noexcept {
  for (const auto& column : detail::state_columns()) {
    std::visit([&](auto member) { (this->*member).clear(); }, column.member);
  }
}

void StateTable::append(const ProcessState& s) {
  t_nominal_s.push_back(s.t_nominal_s);
  block_index.push_back(s.block_index);
  block_number.push_back(s.block_number);
  s_in_block_m.push_back(s.s_in_block_m);
  s_total_m.push_back(s.s_total_m);
  position_m.push_back(s.position_m);
  path_direction.push_back(s.path_direction);
  path_velocity_m_per_s.push_back(s.path_velocity_m_per_s);
  feed_per_tooth_m.push_back(s.feed_per_tooth_m);
  spindle_speed_rad_per_s.push_back(s.spindle_speed_rad_per_s);
  engaged.push_back(s.engaged ? 1 : 0);
  axial_depth_m.push_back(s.axial_depth_m);
  radial_depth_m.push_back(s.radial_depth_m);
  entry_angle_rad.push_back(s.entry_angle_rad);
  exit_angle_rad.push_back(s.exit_angle_rad);
  max_chip_thickness_m.push_back(s.max_chip_thickness_m);
  mean_force_N.push_back(s.mean_force_N);
  peak_force_N.push_back(s.peak_force_N);
  mean_resultant_N.push_back(s.mean_resultant_N);
  peak_resultant_N.push_back(s.peak_resultant_N);
  mean_torque_Nm.push_back(s.mean_torque_Nm);
  peak_torque_Nm.push_back(s.peak_torque_Nm);
  mean_power_W.push_back(s.mean_power_W);
  const int teeth = std::clamp(flutes, 0, static_cast<int>(kMaxFlutes));
  for (int j = 0; j < teeth; ++j) {
    tooth_mean_torque_Nm.push_back(s.tooth_mean_torque_Nm[j]);
    tooth_mean_resultant_N.push_back(s.tooth_mean_resultant_N[j]);
  }
  resultant_gain_N_per_m.push_back(s.resultant_gain_N_per_m);
  torque_gain_Nm_per_m.push_back(s.torque_gain_Nm_per_m);
  mrr_m3_per_s.push_back(s.mrr_m3_per_s);
}

ProcessState StateTable::row(std::size_t i) const noexcept {
  ProcessState s;
  s.t_nominal_s = t_nominal_s[i];
  s.block_index = block_index[i];
  s.block_number = block_number[i];
  s.s_in_block_m = s_in_block_m[i];
  s.s_total_m = s_total_m[i];
  s.position_m = position_m[i];
  s.path_direction = path_direction[i];
  s.path_velocity_m_per_s = path_velocity_m_per_s[i];
  s.feed_per_tooth_m = feed_per_tooth_m[i];
  s.spindle_speed_rad_per_s = spindle_speed_rad_per_s[i];
  s.engaged = engaged[i] != 0;
  s.axial_depth_m = axial_depth_m[i];
  s.radial_depth_m = radial_depth_m[i];
  s.entry_angle_rad = entry_angle_rad[i];
  s.exit_angle_rad = exit_angle_rad[i];
  s.max_chip_thickness_m = max_chip_thickness_m[i];
  s.mean_force_N = mean_force_N[i];
  s.peak_force_N = peak_force_N[i];
  s.mean_resultant_N = mean_resultant_N[i];
  s.peak_resultant_N = peak_resultant_N[i];
  s.mean_torque_Nm = mean_torque_Nm[i];
  s.peak_torque_Nm = peak_torque_Nm[i];
  s.mean_power_W = mean_power_W[i];
  const std::size_t teeth = static_cast<std::size_t>(std::clamp(flutes, 0, int{kMaxFlutes}));
  for (std::size_t j = 0; j < teeth; ++j) {
    s.tooth_mean_torque_Nm[j] = tooth_mean_torque_Nm[i * teeth + j];
    s.tooth_mean_resultant_N[j] = tooth_mean_resultant_N[i * teeth + j];
  }
  s.resultant_gain_N_per_m = resultant_gain_N_per_m[i];
  s.torque_gain_Nm_per_m = torque_gain_Nm_per_m[i];
  s.mrr_m3_per_s = mrr_m3_per_s[i];
  return s;
}

void StateTable::check_lengths(const std::string& where) const {
  if (flutes < 1 || flutes > static_cast<int>(kMaxFlutes)) {
    throw InputError(
        "flutes " + std::to_string(flutes) + " outside 1.." + std::to_string(kMaxFlutes), where);
  }
  const std::size_t rows = size();
  for (const auto& column : detail::state_columns()) {
    const std::size_t expected =
        column.width == detail::Width::kFlutes ? rows * static_cast<std::size_t>(flutes) : rows;
    const std::size_t actual =
        std::visit([&](auto member) { return (this->*member).size(); }, column.member);
    if (actual != expected) {
      throw InputError("column " + std::string(column.name) + " holds " + std::to_string(actual) +
                           " values, expected " + std::to_string(expected),
                       where, "every column of the state table holds one entry per state");
    }
  }
}

}  // namespace drivecal::process
