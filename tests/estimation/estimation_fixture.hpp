#pragma once
// Ground truth for the estimation tests and benchmark: profiles built in code from known
// parameters (the seed-like axis of docs/compensator.md: modes 40/64/175 Hz, ζ 5/6/8 %, static
// contributions 1.5/−0.6/0.1) with a Kalman compensator designed here exactly as
// docs/compensator.md §4–§6 defines it (K1)–(K4), plus the band limit (F1), and a plant that
// produces the current and velocity such a profile describes:
//
//   T_m[k] = (G_d T_c)[k] + J_e·dΩ/dt(t_k) + T_f(t_k)
//
// with G_d the zero-order-hold discretisation of the profile's modal G (T_c held over each
// sample, the compensator's own model), the motion Ω(t) prescribed, and LuGre friction integrated
// on a finer time grid than the estimator's.

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <vector>

#include "drivecal/profile/profile.hpp"

namespace drivecal::estimation::testing {

// A SISO discrete system x[k+1] = A x + B u, y = C x + D u.
struct DiscreteSystem {
  Eigen::MatrixXd A, B, C, D;
  double sample_time_s = 1e-4;
};

// (R1)–(R2) of docs/compensator.md for the profile's modes, damped pairs, real poles and direct
// term, discretised by zero-order hold (D1).
DiscreteSystem disturbance_model(const profile::AxisProfile& axis, double sample_time_s);

struct DesignOptions {
  double process_to_measurement_noise = 1e-3;  // q/r of the load-torque random walk (K1)
  double band_limit_hz = 0.0;                  // f_c of (F1); 0: Kalman filter alone
  double band_limit_q = 1.0;                   // Q of (F1)'s first section
};

// The steady-state Kalman compensator of (K2)–(K4) on `g` (Riccati recursion iterated to
// convergence), optionally followed by the band limit (F1) discretised by zero-order hold.
profile::Compensator design_compensator(const DiscreteSystem& g, const DesignOptions& options);

// The contract's criterion on C(e^{jωT})·G_d(e^{jωT}): the first frequency where it leaves ±10 %.
double compensated_bandwidth_hz(const profile::Compensator& c, const DiscreteSystem& g);
// C(e^{jωT}) and G_d(e^{jωT}).
std::complex<double> response(const DiscreteSystem& s, double frequency_hz);

// q/r = 10 and a 500 Hz band limit: 265 Hz on the seed-like axis, noise RMS gain 3.3, 11 states.
DesignOptions realistic_design();

// The seed-like axis: K_t 1.2 N·m/A, lead 10 mm, η 0.9, J_e 0.004 kg·m², the contract's friction
// for v ≥ 0 and Coulomb 0.7 / static 0.9 N·m for v < 0, the compensator designed with `options`
// (validation.bandwidth_hz filled from compensated_bandwidth_hz).
profile::AxisProfile seed_like_axis(double sample_rate_hz = 10000.0,
                                    const DesignOptions& options = realistic_design());
// Three seed-like axes X, Y, Z (Y and Z with other inertias and friction).
profile::Profile three_axis_profile(double sample_rate_hz = 10000.0);

// The recorded samples of a simulated axis.
struct PlantRecord {
  std::vector<double> t_s, current_A, velocity_rad_per_s, acceleration_rad_per_s2;
  std::vector<double> load_torque_Nm;  // T_c[k] (held over [t_k, t_k+1))
  std::vector<double> load_force_N;    // the true F = T_c·η·2π/l
  std::vector<double> friction_Nm;     // the plant's T_f(t_k)
};

struct PlantInputs {
  std::function<double(double)> load_torque_Nm;           // T_c(t), sampled at t_k and held
  std::function<double(double)> velocity_rad_per_s;       // Ω(t)
  std::function<double(double)> acceleration_rad_per_s2;  // dΩ/dt(t)
  int friction_substeps = 20;                             // LuGre integration steps per sample
  double current_noise_std_A = 0.0;
  unsigned seed = 1;
};

PlantRecord simulate_axis(const profile::AxisProfile& axis, double sample_rate_hz,
                          std::size_t samples, const PlantInputs& inputs);

// Amplitude and phase (rad) of x at frequency f by least squares on [begin, end).
struct SineFit {
  double amplitude = 0.0, phase_rad = 0.0, offset = 0.0;
};
SineFit fit_sine(const std::vector<double>& x, double sample_rate_hz, double frequency_hz,
                 std::size_t begin, std::size_t end);

}  // namespace drivecal::estimation::testing
