#include "drivecal/estimation/force_estimator.hpp"

#include <cmath>
#include <cstdio>

#include "validation.hpp"

namespace drivecal::estimation {

void ForceEstimatorOptions::validate(const std::string& where) const {
  detail::require(!axis_names.empty() && axis_names.size() <= static_cast<std::size_t>(kMaxAxes),
                  where + ".axis_names",
                  "between 1 and " + std::to_string(kMaxAxes) + " axes are supported, got " +
                      std::to_string(axis_names.size()));
  detail::require_positive(sample_rate_hz, profile::kMaxSampleRateHz, where + ".sample_rate_hz",
                           "the stream's sample rate (Hz)");
  axis.validate(sample_rate_hz, where + ".axis");
  if (spindle) spindle->validate(where + ".spindle");
  spindle_options.validate(sample_rate_hz, where + ".spindle_options");
}

ForceEstimator::ForceEstimator(const profile::Profile& profile,
                               const ForceEstimatorOptions& options,
                               std::unique_ptr<const Kinematics> kinematics,
                               const std::string& source)
    : names_(options.axis_names), kinematics_(std::move(kinematics)) {
  options.validate();
  if (std::abs(profile.sample_rate_hz * (1.0 / options.sample_rate_hz) - 1.0) >
      profile::kSampleTimeTolerance) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "the profile is built for %.6g Hz, the scope stream runs at %.6g Hz",
                  profile.sample_rate_hz, options.sample_rate_hz);
    throw InputError(text, detail::field_where(source, "sample_rate_hz"),
                     "set the scope to the profile's rate, or refit the profile at the stream's");
  }
  axes_.reserve(names_.size());
  for (const std::string& name : names_) {
    if (profile.axes.find(name) == profile.axes.end()) {
      std::string present;
      for (const auto& [key, value] : profile.axes) present += (present.empty() ? "" : ", ") + key;
      throw InputError("the profile has no axis '" + name + "'",
                       detail::field_where(source, "axes." + name), "axes present: " + present);
    }
    axes_.emplace_back(profile.axes.at(name), options.sample_rate_hz, options.axis, name, source);
  }
  if (options.spindle) {
    spindle_.emplace(*options.spindle, options.sample_rate_hz, options.spindle_options,
                     "options.spindle");
  }
  if (!kinematics_) kinematics_ = std::make_unique<CartesianKinematics>();
  detail::require(kinematics_->axis_count() == axis_count(), "kinematics",
                  kinematics_->describe() + " expects " +
                      std::to_string(kinematics_->axis_count()) + " axes, the estimator has " +
                      std::to_string(axis_count()));
  result_.axis_count = axis_count();
  result_.has_spindle = spindle_.has_value();
  forces_.count = uncompensated_.count = axis_count();
}

const ForceEstimate& ForceEstimator::step(const ScopeSample& sample) noexcept {
  const std::size_t n = axes_.size();
  for (std::size_t k = 0; k < n; ++k) {
    const AxisEstimate e = axes_[k].step(sample.axes[k]);
    result_.axes[k] = e;
    forces_.force_N[k] = e.force_N;
    uncompensated_.force_N[k] = e.uncompensated_force_N;
    forces_.position[k] = uncompensated_.position[k] = sample.position[k];
  }
  result_.tool_tip_force_N = kinematics_->tool_tip_force_N(forces_);
  result_.tool_tip_uncompensated_force_N = kinematics_->tool_tip_force_N(uncompensated_);
  if (spindle_) result_.spindle = spindle_->step(sample.spindle);
  return result_;
}

void ForceEstimator::reset() noexcept {
  for (AxisForceEstimator& a : axes_) a.reset();
  if (spindle_) spindle_->reset();
}

}  // namespace drivecal::estimation
