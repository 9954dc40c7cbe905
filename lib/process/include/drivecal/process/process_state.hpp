#pragma once
// The machining states (docs/process-format.md, "/states"): one row per nominal time step at
// 100 % override along the program. ProcessState is one row (what the writer appends);
// StateTable holds all rows as columns (what the reader loads and the runtime indexes).
//
// Sign conventions: forces are those ON THE WORKPIECE, machine frame (what a table dynamometer
// measures and what the feed-drive tables feel), i.e. −(force on the tool) of
// cutting::MillingForceModel. Torque is the spindle torque resisting the rotation (>= 0 when
// cutting), power = torque · spindle speed. Mean and peak values aggregate one spindle
// revolution sampled at ProcessHeader::samples_per_tooth points per tooth period.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drivecal/process/format.hpp"

namespace drivecal::process {

struct ProcessState {
  double t_nominal_s = 0.0;                   // nominal time since program start (100 % override)
  std::size_t block_index = 0;                // row of the blocks table
  std::int64_t block_number = 0;              // == blocks[block_index].block_number
  double s_in_block_m = 0.0;                  // path length travelled in the block, 0..length_m
  double s_total_m = 0.0;                     // path length travelled since program start
  Eigen::Vector3d position_m{0.0, 0.0, 0.0};  // tool tip, machine frame
  Eigen::Vector3d path_direction{0.0, 0.0, 0.0};  // unit tangent of the path (0 at standstill)
  double path_velocity_m_per_s = 0.0;             // >= 0
  double feed_per_tooth_m = 0.0;         // f_t = v / (N · n), >= 0 (0 with the spindle stopped)
  double spindle_speed_rad_per_s = 0.0;  // >= 0 (direction: ProcessHeader::spindle_direction)
  bool engaged = false;                  // the cutter meets material
  double axial_depth_m = 0.0;            // a_p >= 0
  double radial_depth_m = 0.0;           // a_e >= 0
  double entry_angle_rad = 0.0;          // φ_st (Altintas: from +Y of the feed frame, clockwise)
  double exit_angle_rad = 0.0;           // φ_ex; both 0 when not engaged
  double max_chip_thickness_m = 0.0;     // >= 0
  Eigen::Vector3d mean_force_N{0.0, 0.0, 0.0};  // on the workpiece, per revolution mean
  Eigen::Vector3d peak_force_N{0.0, 0.0, 0.0};  // on the workpiece, per component the signed
                                                // value of largest magnitude in the revolution
  double mean_resultant_N = 0.0;                // mean of |F_xy| over the revolution, >= 0
  double peak_resultant_N = 0.0;                // max of |F_xy|, >= mean_resultant_N
  double mean_torque_Nm = 0.0;                  // spindle torque, mean over the revolution
  double peak_torque_Nm = 0.0;                  // max over the revolution
  double mean_power_W = 0.0;                    // mean of torque · spindle speed
  std::array<double, kMaxFlutes> tooth_mean_torque_Nm{};    // [j], j < flutes: tooth periods
  std::array<double, kMaxFlutes> tooth_mean_resultant_N{};  // mean |F_xy| per tooth period
  double resultant_gain_N_per_m = 0.0;  // ∂ mean_resultant / ∂ f_t (process gain), >= 0
  double torque_gain_Nm_per_m = 0.0;    // ∂ mean_torque / ∂ f_t
  double mrr_m3_per_s = 0.0;            // material removal rate, >= 0
};

// All states as columns, each of size() rows (per-tooth columns of size() · flutes, row-major:
// value of row i, tooth j at [i · flutes + j]). Public members, like a Pinocchio Data: read
// them directly in the runtime; keep them equally long (validate()).
struct StateTable {
  int flutes = 0;  // tooth columns per row; == ProcessHeader::tool.flutes

  std::vector<double> t_nominal_s;
  std::vector<std::size_t> block_index;
  std::vector<std::int64_t> block_number;
  std::vector<double> s_in_block_m;
  std::vector<double> s_total_m;
  std::vector<Eigen::Vector3d> position_m;
  std::vector<Eigen::Vector3d> path_direction;
  std::vector<double> path_velocity_m_per_s;
  std::vector<double> feed_per_tooth_m;
  std::vector<double> spindle_speed_rad_per_s;
  std::vector<std::uint8_t> engaged;  // 0 / 1
  std::vector<double> axial_depth_m;
  std::vector<double> radial_depth_m;
  std::vector<double> entry_angle_rad;
  std::vector<double> exit_angle_rad;
  std::vector<double> max_chip_thickness_m;
  std::vector<Eigen::Vector3d> mean_force_N;
  std::vector<Eigen::Vector3d> peak_force_N;
  std::vector<double> mean_resultant_N;
  std::vector<double> peak_resultant_N;
  std::vector<double> mean_torque_Nm;
  std::vector<double> peak_torque_Nm;
  std::vector<double> mean_power_W;
  std::vector<double> tooth_mean_torque_Nm;    // size() · flutes
  std::vector<double> tooth_mean_resultant_N;  // size() · flutes
  std::vector<double> resultant_gain_N_per_m;
  std::vector<double> torque_gain_Nm_per_m;
  std::vector<double> mrr_m3_per_s;

  std::size_t size() const noexcept { return t_nominal_s.size(); }
  bool empty() const noexcept { return t_nominal_s.empty(); }
  void reserve(std::size_t rows);
  void clear() noexcept;
  // Appends one row (teeth j < flutes taken from the arrays). No validation.
  void append(const ProcessState& state);
  // Row i as a ProcessState (i < size()); noexcept, no allocation.
  ProcessState row(std::size_t i) const noexcept;
  double tooth_mean_torque_Nm_at(std::size_t i, int tooth) const noexcept {
    return tooth_mean_torque_Nm[i * static_cast<std::size_t>(flutes) + tooth];
  }
  double tooth_mean_resultant_N_at(std::size_t i, int tooth) const noexcept {
    return tooth_mean_resultant_N[i * static_cast<std::size_t>(flutes) + tooth];
  }
  // InputError naming `where` and the column if the columns are not all of one length.
  void check_lengths(const std::string& where) const;
};

}  // namespace drivecal::process
