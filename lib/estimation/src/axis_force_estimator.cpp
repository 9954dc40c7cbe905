#include "drivecal/estimation/axis_force_estimator.hpp"

#include <cmath>
#include <cstdio>

#include "drivecal/physics/drive.hpp"
#include "validation.hpp"

namespace drivecal::estimation {
namespace {

// Upper bounds of the profile format (docs/profile-format.md, "Per axis").
constexpr double kMaxDatasheetValue = 1e4;

// Checks everything the estimator relies on before any member is built from it.
double checked_sample_time_s(const profile::AxisProfile& axis, double sample_rate_hz,
                             const std::string& prefix, const std::string& source) {
  using detail::field_where;
  detail::require_positive(sample_rate_hz, profile::kMaxSampleRateHz, "scope stream sample_rate_hz",
                           "the stream's sample rate (Hz)");
  const double T = axis.compensator.sample_time_s;
  if (!(std::isfinite(T) && T > 0.0 &&
        std::abs(T * sample_rate_hz - 1.0) <= profile::kSampleTimeTolerance)) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "compensator sample time %.6g s is built for %.6g Hz, the scope stream runs at "
                  "%.6g Hz",
                  T, 1.0 / T, sample_rate_hz);
    throw InputError(text, field_where(source, prefix + "compensator.sample_time_s"),
                     "the same matrices at another rate are a different filter: refit the profile "
                     "for the stream's rate or set the scope to the profile's sample_rate_hz");
  }
  detail::require_positive(axis.torque_constant_Nm_per_A, kMaxDatasheetValue,
                           field_where(source, prefix + "torque_constant_Nm_per_A"),
                           "torque constant (N·m/A)");
  detail::require_positive(axis.screw_lead_mm, kMaxDatasheetValue,
                           field_where(source, prefix + "screw_lead_mm"), "screw lead (mm)");
  detail::require_positive(axis.efficiency, 1.0, field_where(source, prefix + "efficiency"),
                           "efficiency");
  detail::require_positive(axis.inertia_kgm2, kMaxDatasheetValue,
                           field_where(source, prefix + "inertia_kgm2"), "inertia (kg·m²)");
  detail::validate_friction(axis.friction, source, prefix + "friction");
  if (axis.friction_negative) {
    detail::validate_friction(*axis.friction_negative, source, prefix + "friction_negative");
  }
  if (axis.load_torque_Nm && !std::isfinite(*axis.load_torque_Nm)) {
    throw InputError("constant load torque is not finite",
                     field_where(source, prefix + "load_torque_Nm"),
                     "the net weight of a vertical axis in N·m at the motor, or leave it out");
  }
  return T;
}

// τ_c of compensated_delay_s(): LS slope of the unwrapped phase of C·G over (0, bandwidth].
double model_compensated_delay_s(const profile::AxisProfile& axis) {
  constexpr int kPoints = 200;
  const double f_max = axis.validation.bandwidth_hz;
  if (!(f_max > 0.0)) return 0.0;
  double previous = 0.0, unwrapped = 0.0, num = 0.0, den = 0.0;
  for (int i = 1; i <= kPoints; ++i) {
    const double f = f_max * i / kPoints;
    const double phase = std::arg(axis.compensator.frequency_response(f) * axis.disturbance_frf(f));
    unwrapped += std::remainder(phase - previous, physics::kTwoPi);  // C(1)·G(0) = 1: starts at 0
    previous = phase;
    const double w = physics::kTwoPi * f;
    num += unwrapped * w;
    den += w * w;
  }
  return -num / den;
}

}  // namespace

void AxisEstimatorOptions::validate(double sample_rate_hz, const std::string& where) const {
  acceleration.validate(sample_rate_hz, where + ".acceleration");
}

AxisForceEstimator::AxisForceEstimator(const profile::AxisProfile& axis, double sample_rate_hz,
                                       const AxisEstimatorOptions& options,
                                       const std::string& axis_name, const std::string& source)
    : sample_time_s_(
          checked_sample_time_s(axis, sample_rate_hz, "axes." + axis_name + ".", source)),
      torque_constant_Nm_per_A_(axis.torque_constant_Nm_per_A),
      inertia_kgm2_(axis.inertia_kgm2),
      force_per_torque_(physics::force_from_torque_N(1.0, axis.screw_lead_mm, axis.efficiency)),
      friction_(axis.directional_friction()),
      constant_load_torque_Nm_(axis.load_torque_Nm.value_or(0.0)),
      steady_start_(options.steady_start),
      differentiator_(sample_rate_hz, options.acceleration, "options.acceleration"),
      compensator_(axis.compensator, source, "axes." + axis_name + ".compensator"),
      compensated_delay_s_(model_compensated_delay_s(axis)) {}

AxisEstimate AxisForceEstimator::step(const AxisSample& sample) noexcept {
  AxisEstimate e;
  const double v = sample.velocity_rad_per_s;
  if (!std::isfinite(sample.current_A) || !std::isfinite(v) ||
      (sample.nominal_acceleration_rad_per_s2 &&
       !std::isfinite(*sample.nominal_acceleration_rad_per_s2))) {
    e.valid = false;  // a broken sample changes no state
    return e;
  }
  e.motor_torque_Nm = torque_constant_Nm_per_A_ * sample.current_A;  // T_m = K_t·i
  const double differentiated = differentiator_.step(v);             // (A1)–(A3)
  e.acceleration_rad_per_s2 = sample.nominal_acceleration_rad_per_s2.value_or(differentiated);
  e.inertia_torque_Nm = inertia_kgm2_ * e.acceleration_rad_per_s2;

  // LuGre: z advanced exactly over the last sample interval with Ω frozen at the newest sample
  // (L5), T_f at the sample from (L1), (L3) with the parameter set of Ω's direction.
  const physics::LuGreParameters& p = friction_.at(v);
  z_rad_ = started_ ? physics::lugre_step(p, z_rad_, v, sample_time_s_).z_next
                    : physics::lugre_steady_state_z(p, v);
  e.friction_torque_Nm = physics::lugre_friction(p, z_rad_, physics::lugre_z_dot(p, z_rad_, v), v);

  e.constant_load_torque_Nm = constant_load_torque_Nm_;
  e.disturbance_torque_Nm = e.motor_torque_Nm - e.inertia_torque_Nm - e.friction_torque_Nm -
                            e.constant_load_torque_Nm;  // (1) with the constant load T_L
  if (!started_) {
    if (steady_start_) compensator_.set_steady_state(e.disturbance_torque_Nm);
    started_ = true;
  }
  e.load_torque_Nm = compensator_.step(e.disturbance_torque_Nm);  // (5), (K5)
  e.force_N = e.load_torque_Nm * force_per_torque_;               // (2)
  e.uncompensated_force_N = e.disturbance_torque_Nm * force_per_torque_;
  return e;
}

void AxisForceEstimator::reset() noexcept {
  differentiator_.reset();
  compensator_.reset();
  z_rad_ = 0.0;
  started_ = false;
}

}  // namespace drivecal::estimation
