#include "drivecal/estimation/spindle_torque_estimator.hpp"

#include <cmath>

#include "validation.hpp"

namespace drivecal::estimation {
namespace {
constexpr double kMaxSpindleValue = 1e4;
}  // namespace

void SpindleParameters::validate(const std::string& where) const {
  detail::require_positive(torque_constant_Nm_per_A, kMaxSpindleValue,
                           where + ".torque_constant_Nm_per_A", "spindle torque constant (N·m/A)");
  if (inertia_kgm2) {
    detail::require_positive(*inertia_kgm2, kMaxSpindleValue, where + ".inertia_kgm2",
                             "spindle inertia (kg·m²)");
  }
  if (friction) friction->validate(where + ".friction");
}

void SpindleEstimatorOptions::validate(double sample_rate_hz, const std::string& where) const {
  acceleration.validate(sample_rate_hz, where + ".acceleration");
}

SpindleTorqueEstimator::SpindleTorqueEstimator(const SpindleParameters& parameters,
                                               double sample_rate_hz,
                                               const SpindleEstimatorOptions& options,
                                               const std::string& where)
    : parameters_((parameters.validate(where), parameters)),
      sample_time_s_(1.0 / sample_rate_hz),
      differentiator_(sample_rate_hz, options.acceleration, where + "_options.acceleration") {}

SpindleEstimate SpindleTorqueEstimator::step(const SpindleSample& sample) noexcept {
  SpindleEstimate e;
  const double w = sample.velocity_rad_per_s;
  if (!std::isfinite(sample.current_A) || !std::isfinite(w) ||
      (sample.nominal_acceleration_rad_per_s2 &&
       !std::isfinite(*sample.nominal_acceleration_rad_per_s2))) {
    e.valid = false;
    return e;
  }
  e.motor_torque_Nm = parameters_.torque_constant_Nm_per_A * sample.current_A;
  const double differentiated = differentiator_.step(w);
  if (parameters_.inertia_kgm2) {
    e.acceleration_rad_per_s2 = sample.nominal_acceleration_rad_per_s2.value_or(differentiated);
  }
  if (parameters_.friction) {
    const physics::LuGreParameters& p = *parameters_.friction;
    z_rad_ = started_ ? physics::lugre_step(p, z_rad_, w, sample_time_s_).z_next
                      : physics::lugre_steady_state_z(p, w);
    e.friction_torque_Nm =
        physics::lugre_friction(p, z_rad_, physics::lugre_z_dot(p, z_rad_, w), w);
  }
  started_ = true;
  e.load_torque_Nm = e.motor_torque_Nm -
                     parameters_.inertia_kgm2.value_or(0.0) * e.acceleration_rad_per_s2 -
                     e.friction_torque_Nm;  // (S1)
  e.resisting_torque_Nm = w < 0.0 ? -e.load_torque_Nm : e.load_torque_Nm;
  return e;
}

void SpindleTorqueEstimator::reset() noexcept {
  differentiator_.reset();
  z_rad_ = 0.0;
  started_ = false;
}

}  // namespace drivecal::estimation
