#pragma once
// Per-sample force estimation of one feed axis (docs/estimation.md; seed paper eqs. 1, 2, 5;
// ../shared/contract.md "Units and signs"):
//
//   T_m = K_t · i                                                   motor torque
//   T_f = σ0 z + σ1 ż + σ2 Ω,  z run live (lib/physics lugre_step)   LuGre friction  (L1)–(L5)
//   T_d = T_m − J_e · dΩ/dt − T_f − T_L                             eq. 1 (T_L: see below)
//   T_a = compensator(T_d)                                          eq. 5, (K5)
//   F   = T_a · η · 2π / l,   F_unc = T_d · η · 2π / l              eq. 2
//
// T_L is the profile's constant load torque (extension `load_torque_Nm`, 0 when absent): the net
// weight of a vertical axis that is not process load, so F is the process force alone.
//
// F is the contract's load force of the axis: the external (cutting) force on the axis's moving
// body (the table for X and Y, the head for Z), positive when it pushes that body toward the axis's
// negative direction. On a machine whose tables carry the workpiece with machine-tool axis
// conventions (and on virtual-tnc) it is the component of the force ON THE WORKPIECE along the
// axis, what a table dynamometer measures (docs/estimation.md, "Signs").
//
// Built once from the profile (checks, copies, sizes every buffer); step() is noexcept and
// allocates nothing.

#include <optional>
#include <string>

#include "drivecal/estimation/acceleration_differentiator.hpp"
#include "drivecal/estimation/compensator_filter.hpp"
#include "drivecal/physics/lugre.hpp"
#include "drivecal/profile/profile.hpp"

namespace drivecal::estimation {

struct AxisEstimatorOptions {
  // The differentiator for dΩ/dt when the sample carries no nominal acceleration.
  AccelerationDifferentiatorOptions acceleration;
  // On the first sample (and after reset()) start the compensator in the steady state of that
  // sample's T_d, so an axis that already carries a load (a vertical axis's weight) gives no
  // start-up transient. false: the compensator starts from x = 0.
  bool steady_start = true;

  void validate(double sample_rate_hz, const std::string& where) const;
};

// One scope sample of one feed axis.
struct AxisSample {
  double current_A = 0.0;           // torque-producing motor current i
  double velocity_rad_per_s = 0.0;  // motor angular velocity Ω
  // The acceleration of the programmed motion at the motor, from the control (e.g. the nominal
  // acceleration of the drive or of the interpolator), rad/s². When given it is used for dΩ/dt
  // instead of the differentiator (no lag, no load ripple); the differentiator keeps running.
  std::optional<double> nominal_acceleration_rad_per_s2;
};

// Everything one sample gives (all in the contract's signs).
struct AxisEstimate {
  // false: the sample held a value that is not finite; nothing was updated and the other fields
  // are 0 (the runtime counts these as lost samples).
  bool valid = true;
  double motor_torque_Nm = 0.0;          // T_m = K_t·i
  double acceleration_rad_per_s2 = 0.0;  // dΩ/dt used in eq. 1
  double inertia_torque_Nm = 0.0;        // J_e·dΩ/dt
  double friction_torque_Nm = 0.0;       // T_f (LuGre, at the sample)
  double constant_load_torque_Nm = 0.0;  // T_L, the profile's load_torque_Nm (0 when absent)
  double disturbance_torque_Nm = 0.0;    // T_d of eq. 1, the compensator's input
  double load_torque_Nm = 0.0;           // T_a, the compensator's output (eq. 5)
  double force_N = 0.0;                  // F = T_a·η·2π/l (eq. 2), compensated
  double uncompensated_force_N = 0.0;    // T_d·η·2π/l, without the compensator
};

class AxisForceEstimator {
 public:
  // `axis` from the profile, `sample_rate_hz` the rate of the scope stream it will be fed at.
  // InputError whose `where` is "<source>: field 'axes.<axis_name>.<field>'" when the compensator
  // is not built for that rate (field compensator.sample_time_s), its dimensions are inconsistent
  // (compensator.A/B/C/D), a datasheet or identified value is out of range
  // (torque_constant_Nm_per_A, screw_lead_mm, efficiency, inertia_kgm2, friction.*,
  // friction_negative.*), or the options are invalid (where "options.acceleration.filter_hz").
  AxisForceEstimator(const profile::AxisProfile& axis, double sample_rate_hz,
                     const AxisEstimatorOptions& options = {}, const std::string& axis_name = "X",
                     const std::string& source = "profile");

  AxisEstimate step(const AxisSample& sample) noexcept;
  // Back to the state after construction (friction state, differentiator, compensator).
  void reset() noexcept;

  double sample_time_s() const noexcept { return sample_time_s_; }
  // η·2π/l in N per N·m (eq. 2).
  double force_per_torque_N_per_Nm() const noexcept { return force_per_torque_; }
  double inertia_kgm2() const noexcept { return inertia_kgm2_; }  // J_e of eq. (1)
  const CompensatorFilter& compensator() const noexcept { return compensator_; }
  const AccelerationDifferentiator& differentiator() const noexcept { return differentiator_; }
  // The LuGre bristle state z (rad).
  double friction_state_rad() const noexcept { return z_rad_; }
  // τ_c: the compensated estimate's phase as an equivalent delay, on the profile's fitted model:
  // the least-squares slope through the origin of the unwrapped −arg(C(e^{jωT})·G(jω)) over ω on
  // 200 equally spaced frequencies in (0, validation.bandwidth_hz] (0 when the bandwidth is 0).
  // The contract's bandwidth is a magnitude criterion; this is the phase side of it, for aligning
  // the estimate with a reference (the virtual model, a dynamometer).
  double compensated_delay_s() const noexcept { return compensated_delay_s_; }

 private:
  double sample_time_s_;
  double torque_constant_Nm_per_A_;
  double inertia_kgm2_;
  double force_per_torque_;
  physics::DirectionalLuGreParameters friction_;
  double constant_load_torque_Nm_;
  bool steady_start_;
  AccelerationDifferentiator differentiator_;
  CompensatorFilter compensator_;
  double compensated_delay_s_ = 0.0;
  double z_rad_ = 0.0;
  bool started_ = false;
};

}  // namespace drivecal::estimation
