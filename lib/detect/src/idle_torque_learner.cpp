#include "drivecal/detect/idle_torque_learner.hpp"

#include <cmath>

#include "options_check.hpp"

namespace drivecal::detect {

void IdleTorqueOptions::validate(const char* where) const {
  detail::require_above(time_constant_s, 0.0, 1e4, where, "time_constant_s",
                        "idle averaging time constant (s)");
  detail::require_range(min_speed_rad_per_s, 0.0, 1e5, where, "min_speed_rad_per_s",
                        "minimum spindle speed (rad/s)");
  detail::require_above(speed_change_fraction, 0.0, 10.0, where, "speed_change_fraction",
                        "speed change that forgets the idle level");
  detail::require_range(settle_s, 0.0, 10.0, where, "settle_s", "settling time in air (s)");
}

IdleTorqueLearner::IdleTorqueLearner(const IdleTorqueOptions& options)
    : options_((options.validate("idle_torque"), options)) {}

void IdleTorqueLearner::reset() noexcept {
  level_Nm_ = 0.0;
  speed_rad_per_s_ = 0.0;
  weight_ = 0.0;
  air_time_s_ = 0.0;
  learnt_ = false;
}

double IdleTorqueLearner::update(const DetectorSample& s, double sample_time_s) noexcept {
  if (!options_.enabled) return 0.0;
  const double w = s.spindle_speed_rad_per_s;
  if (learnt_ && std::abs(w - speed_rad_per_s_) >
                     options_.speed_change_fraction * std::max(speed_rad_per_s_, 1e-9)) {
    // Keep subtracting the old level until the new speed's level is learnt: a better guess
    // than zero, and the cut at the new speed is judged against the virtual model anyway.
    weight_ = 0.0;
    speed_rad_per_s_ = w;
  }
  const bool air = s.reference.located && !s.reference.engaged;
  air_time_s_ = air ? air_time_s_ + sample_time_s : 0.0;
  if (air && air_time_s_ >= options_.settle_s && s.torque_valid && std::isfinite(s.torque_Nm) &&
      w >= options_.min_speed_rad_per_s && sample_time_s > 0.0) {
    // Running mean during the first time constant, then an exponential average.
    weight_ += sample_time_s;
    const double a = weight_ < options_.time_constant_s
                         ? sample_time_s / weight_
                         : 1.0 - std::exp(-sample_time_s / options_.time_constant_s);
    level_Nm_ += a * (s.torque_Nm - level_Nm_);
    if (!learnt_) speed_rad_per_s_ = w;
    learnt_ = true;
  }
  return learnt_ ? level_Nm_ : 0.0;
}

}  // namespace drivecal::detect
