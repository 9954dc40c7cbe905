#pragma once
// An independent synthetic feed drive for the identification tests, written here and sharing no
// code with lib/sim or lib/physics: motor inertia J1 and load inertia J2 joined by a compliant
// coupling, LuGre friction on the load side integrated by implicit Euler at 40 kHz, a first-order
// current loop with a torque limit, a velocity PI on the encoder difference quotient, a position
// P with velocity feed-forward, encoder and linear-scale quantisation, current noise and ADC
// quantisation, a first-order filter on the measured velocity inside the loop and another on the
// velocity the drive reports. Its own sweep profile
// (sinusoidal pre-sliding reversals, plateaus both ways, acceleration ramps) drives the setpoint.

#include <cstdint>
#include <vector>

#include "drivecal/capture/axis_parameters.hpp"
#include "drivecal/capture/capture.hpp"

namespace drivecal::identify::testing {

struct SyntheticFriction {
  double coulomb_Nm, static_Nm, stribeck_velocity_rad_s, viscous_Nms_per_rad;
};

struct SyntheticPlant {
  double torque_constant_Nm_per_A = 0.95;
  double lead_mm = 5.0;
  double motor_inertia_kgm2 = 0.0022;  // J1: rotor + hub
  double load_inertia_kgm2 = 0.0016;   // J2: screw + table reflected
  double coupling_stiffness_Nm_per_rad = 2.0e4;
  double coupling_damping_Nms_per_rad = 0.5;
  SyntheticFriction positive{0.45, 0.62, 2.5, 0.0030};
  SyntheticFriction negative{0.48, 0.66, 2.2, 0.0028};
  double sigma0_Nm_per_rad = 9000.0;
  double sigma1_Nms_per_rad = 2.0;
  // A constant torque on the load side (contract sign of T_c: the drive supplies it to hold the
  // load), e.g. the net weight of a vertical axis; the plant starts in equilibrium with it.
  double load_torque_Nm = 0.0;
  double step_rate_hz = 40000.0;
  double current_bandwidth_hz = 1200.0;
  double current_limit_A = 12.0;
  double velocity_loop_hz = 8000.0;
  double velocity_kp_A_s_per_rad = 3.8;
  double velocity_ki_A_per_rad = 360.0;
  double velocity_filter_hz = 1500.0;  // first-order filter on the quotient, inside the loop
  double position_loop_hz = 4000.0;
  double position_kv_per_s = 40.0;
  std::int64_t encoder_counts_per_rev = 1 << 20;
  double scale_resolution_mm = 5e-6;  // linear scale of the recorded position
  double current_noise_A = 0.015;
  double current_lsb_A = 0.008;
  double current_full_scale_A = 1e9;  // ADC clipping of the measured current
  double reported_velocity_filter_hz = 2000.0;
  std::uint64_t seed = 7;

  double equivalent_inertia_kgm2() const { return motor_inertia_kgm2 + load_inertia_kgm2; }
};

struct SyntheticSweep {
  bool presliding = true;
  std::vector<double> presliding_amplitudes_rad = {3e-5, 1e-4, 4e-4, 2e-3};
  double presliding_frequency_hz = 2.0;
  int presliding_cycles = 4;
  int speed_count = 11;
  double min_speed_rad_per_s = 0.08;
  double max_speed_rad_per_s = 150.0;
  double hold_s = 0.6;
  double dwell_s = 0.25;
  double plateau_acceleration_rad_per_s2 = 800.0;
  bool negative_direction = true;
  int ramp_cycles = 4;
  double ramp_acceleration_rad_per_s2 = 1500.0;
  double ramp_hold_s = 0.05;
  double sample_rate_hz = 2000.0;
  bool record_nominal_current = false;
};

struct SyntheticCapture {
  capture::Run run;
  capture::AxisParameters datasheet;
};

SyntheticCapture simulate_synthetic_sweep(const SyntheticPlant& plant, const SyntheticSweep& sweep);

}  // namespace drivecal::identify::testing
