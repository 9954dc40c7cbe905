#include "layout.hpp"

namespace drivecal::process::detail {

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "Vector3d rows must be packed");

const std::vector<ColumnSpec<StateTable>>& state_columns() {
  using T = StateTable;
  static const std::vector<ColumnSpec<T>> columns = {
      {"t_nominal_s", "s", Width::kScalar, &T::t_nominal_s,
       "nominal time since program start at 100 % override, t_k = k * state_period_s"},
      {"block_index", "1", Width::kScalar, &T::block_index, "row of /blocks being executed"},
      {"block_number", "1", Width::kScalar, &T::block_number,
       "NC block number of that block (N word, else source line - 1)"},
      {"s_in_block_m", "m", Width::kScalar, &T::s_in_block_m, "path length travelled in the block"},
      {"s_total_m", "m", Width::kScalar, &T::s_total_m,
       "path length travelled since program start"},
      {"position_m", "m", Width::kVector3, &T::position_m, "tool tip position, machine frame"},
      {"path_direction", "1", Width::kVector3, &T::path_direction,
       "unit tangent of the path, machine frame (0 at standstill)"},
      {"path_velocity_m_per_s", "m/s", Width::kScalar, &T::path_velocity_m_per_s, "path speed"},
      {"feed_per_tooth_m", "m", Width::kScalar, &T::feed_per_tooth_m,
       "feed per tooth f_t = v / (N n)"},
      {"spindle_speed_rad_per_s", "rad/s", Width::kScalar, &T::spindle_speed_rad_per_s,
       "spindle speed magnitude (direction: /simulation spindle_direction)"},
      {"engaged", "1", Width::kScalar, &T::engaged, "1 if the cutter meets material, else 0"},
      {"axial_depth_m", "m", Width::kScalar, &T::axial_depth_m, "axial depth of cut a_p"},
      {"radial_depth_m", "m", Width::kScalar, &T::radial_depth_m, "radial depth of cut a_e"},
      {"entry_angle_rad", "rad", Width::kScalar, &T::entry_angle_rad,
       "entry angle phi_st (Altintas: from +Y of the feed frame, clockwise)"},
      {"exit_angle_rad", "rad", Width::kScalar, &T::exit_angle_rad, "exit angle phi_ex"},
      {"max_chip_thickness_m", "m", Width::kScalar, &T::max_chip_thickness_m,
       "largest uncut chip thickness in the revolution"},
      {"mean_force_N", "N", Width::kVector3, &T::mean_force_N,
       "cutting force ON THE WORKPIECE, machine frame, mean over one revolution"},
      {"peak_force_N", "N", Width::kVector3, &T::peak_force_N,
       "cutting force on the workpiece, per component the signed value of largest magnitude "
       "in one revolution"},
      {"mean_resultant_N", "N", Width::kScalar, &T::mean_resultant_N,
       "mean of |F_xy| over one revolution"},
      {"peak_resultant_N", "N", Width::kScalar, &T::peak_resultant_N,
       "max of |F_xy| over one revolution"},
      {"mean_torque_Nm", "N*m", Width::kScalar, &T::mean_torque_Nm,
       "spindle torque resisting the rotation, mean over one revolution"},
      {"peak_torque_Nm", "N*m", Width::kScalar, &T::peak_torque_Nm,
       "spindle torque, max over one revolution"},
      {"mean_power_W", "W", Width::kScalar, &T::mean_power_W,
       "cutting power torque * spindle speed, mean over one revolution"},
      {"tooth_mean_torque_Nm", "N*m", Width::kFlutes, &T::tooth_mean_torque_Nm,
       "spindle torque, mean over each tooth period (column j: tooth j)"},
      {"tooth_mean_resultant_N", "N", Width::kFlutes, &T::tooth_mean_resultant_N,
       "|F_xy|, mean over each tooth period (column j: tooth j)"},
      {"resultant_gain_N_per_m", "N/m", Width::kScalar, &T::resultant_gain_N_per_m,
       "process gain d(mean_resultant_N)/d(feed_per_tooth_m)"},
      {"torque_gain_Nm_per_m", "N*m/m", Width::kScalar, &T::torque_gain_Nm_per_m,
       "process gain d(mean_torque_Nm)/d(feed_per_tooth_m)"},
      {"mrr_m3_per_s", "m^3/s", Width::kScalar, &T::mrr_m3_per_s, "material removal rate"},
  };
  return columns;
}

const std::vector<ColumnSpec<BlockColumns>>& block_columns() {
  using B = BlockColumns;
  static const std::vector<ColumnSpec<B>> columns = {
      {"block_index", "1", Width::kScalar, &B::block_index,
       "index of the block in the program (row k holds k)"},
      {"block_number", "1", Width::kScalar, &B::block_number,
       "NC block number (N word, else source line - 1)"},
      {"source_line", "1", Width::kScalar, &B::source_line, "1-based line in /program"},
      {"motion", "1", Width::kScalar, &B::motion, "motion code (attribute codes)"},
      {"start_m", "m", Width::kVector3, &B::start_m, "tool tip at the block's start"},
      {"end_m", "m", Width::kVector3, &B::end_m, "tool tip at the block's end"},
      {"length_m", "m", Width::kScalar, &B::length_m, "path length of the motion"},
      {"s_total_start_m", "m", Width::kScalar, &B::s_total_start_m,
       "program path length at the block's start"},
      {"feed_m_per_s", "m/s", Width::kScalar, &B::feed_m_per_s, "programmed (modal) feed F"},
      {"spindle_speed_rad_per_s", "rad/s", Width::kScalar, &B::spindle_speed_rad_per_s,
       "programmed (modal) spindle speed S"},
      {"t_start_nominal_s", "s", Width::kScalar, &B::t_start_nominal_s,
       "nominal start time at 100 % override"},
      {"duration_nominal_s", "s", Width::kScalar, &B::duration_nominal_s,
       "nominal duration at 100 % override"},
      {"first_state", "1", Width::kScalar, &B::first_state,
       "first row of /states in the block (without states: the next row)"},
      {"state_count", "1", Width::kScalar, &B::state_count, "rows of /states in the block"},
  };
  return columns;
}

BlockColumns BlockColumns::from_rows(const std::vector<ProcessBlock>& blocks) {
  BlockColumns c;
  for (const ProcessBlock& b : blocks) {
    c.block_index.push_back(b.block_index);
    c.block_number.push_back(b.block_number);
    c.source_line.push_back(b.source_line);
    c.motion.push_back(static_cast<std::int8_t>(b.motion));
    c.start_m.push_back(b.start_m);
    c.end_m.push_back(b.end_m);
    c.length_m.push_back(b.length_m);
    c.s_total_start_m.push_back(b.s_total_start_m);
    c.feed_m_per_s.push_back(b.feed_m_per_s);
    c.spindle_speed_rad_per_s.push_back(b.spindle_speed_rad_per_s);
    c.t_start_nominal_s.push_back(b.t_start_nominal_s);
    c.duration_nominal_s.push_back(b.duration_nominal_s);
    c.first_state.push_back(b.first_state);
    c.state_count.push_back(b.state_count);
  }
  return c;
}

std::vector<ProcessBlock> BlockColumns::to_rows() const {
  std::vector<ProcessBlock> rows(block_index.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ProcessBlock& b = rows[k];
    b.block_index = block_index[k];
    b.block_number = block_number[k];
    b.source_line = static_cast<int>(source_line[k]);
    b.motion = static_cast<MotionKind>(motion[k]);
    b.start_m = start_m[k];
    b.end_m = end_m[k];
    b.length_m = length_m[k];
    b.s_total_start_m = s_total_start_m[k];
    b.feed_m_per_s = feed_m_per_s[k];
    b.spindle_speed_rad_per_s = spindle_speed_rad_per_s[k];
    b.t_start_nominal_s = t_start_nominal_s[k];
    b.duration_nominal_s = duration_nominal_s[k];
    b.first_state = first_state[k];
    b.state_count = state_count[k];
  }
  return rows;
}

}  // namespace drivecal::process::detail
