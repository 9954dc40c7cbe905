#pragma once
// The disturbance path of an independent feed drive for the refit tests, written here and sharing
// no code with lib/sim: continuous-time, motor inertia J_m joined to the screw J_s by a torsional
// coupling, the nut's axial stiffness to the table m_2, the screw's bearings on a frame m_3 that
// stands on its own spring, guideway damping, an ideal first-order current loop, a continuous
// velocity PI and a position P on the motor angle. Input: the hammer force on the table (contract
// sign, positive toward −); output: T_m = K_t·i. Exact ZOH discretisation for the record.
//
//   F   = k_a (p θ_s − x_2 + x_3) + c_a (p ω_s − v_2 + v_3)      nut force, p = l/2π
//   J_m ω̇_m = K_t i − T_k − b_m ω_m,   T_k = k_c (θ_m − θ_s) + c_c (ω_m − ω_s)
//   J_s ω̇_s = T_k − p F / η
//   m_2 v̇_2 = F − c_g v_2 − F_hammer
//   m_3 v̇_3 = −F − k_3 x_3 − c_3 v_3
//   i̇ = ω_c (K_pv e + K_iv ∫e − i),  e = −K_vp θ_m − ω_m
// At rest under a constant F: T_m = p F/η = T_c, so G(0) = 1.

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <utility>
#include <vector>

namespace drivecal::refit::testing {

struct ClosedLoopDrive {
  double torque_constant_Nm_per_A = 0.95;
  double lead_mm = 5.0;
  double efficiency = 0.9;
  double motor_inertia_kgm2 = 0.0020;
  double screw_inertia_kgm2 = 0.0012;
  double coupling_stiffness_Nm_per_rad = 1.8e3;
  double coupling_damping_Nms_per_rad = 0.4;
  double motor_damping_Nms_per_rad = 0.002;
  double table_mass_kg = 380.0;
  double nut_stiffness_N_per_m = 2.0e8;
  double nut_damping_Ns_per_m = 2500.0;
  double guide_damping_Ns_per_m = 2500.0;
  double frame_mass_kg = 900.0;
  double frame_stiffness_N_per_m = 1.6e8;
  double frame_damping_Ns_per_m = 2.5e4;
  double current_loop_hz = 1500.0;
  double velocity_loop_hz = 60.0;      // K_pv = 2π·this·J_e/K_t
  double velocity_integral_hz = 12.0;  // K_iv = K_pv·2π·this
  double position_gain_per_s = 35.0;   // K_vp

  // Continuous state space (10 states), input the hammer force in N, output T_m in N·m.
  void state_space(Eigen::MatrixXd& A, Eigen::VectorXd& B, Eigen::RowVectorXd& C) const;
  // G(j2πf) = T_m / T_c, T_c = F·p/η.
  std::complex<double> disturbance_frf(double frequency_hz) const;
  // Natural frequency and damping ratio of every complex pole pair with ζ < max_damping_ratio,
  // ascending in frequency (the structural modes a modal fit should find).
  std::vector<std::pair<double, double>> modes(double max_damping_ratio) const;
  // T_m for a piecewise-constant force (one value per sample, held over the sample).
  std::vector<double> simulate_torque_Nm(const std::vector<double>& force_N,
                                         double sample_rate_hz) const;
};

}  // namespace drivecal::refit::testing
