#include "drivecal/estimation/acceleration_differentiator.hpp"

#include <cmath>
#include <cstdio>

#include "drivecal/physics/drive.hpp"
#include "validation.hpp"

namespace drivecal::estimation {

void AccelerationDifferentiatorOptions::validate(double sample_rate_hz,
                                                 const std::string& where) const {
  if (std::isfinite(filter_hz) && filter_hz > 0.0 && filter_hz < 0.5 * sample_rate_hz) return;
  char text[160];
  std::snprintf(text, sizeof text,
                "acceleration filter corner %.6g Hz is outside (0, %.6g) (half the sample rate)",
                filter_hz, 0.5 * sample_rate_hz);
  throw InputError(text, where + ".filter_hz",
                   "a corner of about 10 Hz keeps the load-induced velocity ripple out of the "
                   "inertial term (docs/estimation.md)");
}

AccelerationDifferentiator::AccelerationDifferentiator(
    double sample_rate_hz, const AccelerationDifferentiatorOptions& options,
    const std::string& where) {
  detail::require_positive(sample_rate_hz, 1e9, "sample_rate_hz", "sample rate (Hz)");
  options.validate(sample_rate_hz, where);
  sample_time_s_ = 1.0 / sample_rate_hz;
  alpha_ = std::exp(-physics::kTwoPi * options.filter_hz * sample_time_s_);  // (A2), (A3)
}

double AccelerationDifferentiator::step(double velocity_rad_per_s) noexcept {
  if (!primed_) {
    previous_velocity_rad_per_s_ = velocity_rad_per_s;
    primed_ = true;
  }
  const double d = (velocity_rad_per_s - previous_velocity_rad_per_s_) / sample_time_s_;  // (A1)
  previous_velocity_rad_per_s_ = velocity_rad_per_s;
  stage1_ = alpha_ * stage1_ + (1.0 - alpha_) * d;        // (A2)
  stage2_ = alpha_ * stage2_ + (1.0 - alpha_) * stage1_;  // (A3)
  return stage2_;
}

void AccelerationDifferentiator::reset() noexcept {
  previous_velocity_rad_per_s_ = 0.0;
  stage1_ = 0.0;
  stage2_ = 0.0;
  primed_ = false;
}

std::complex<double> AccelerationDifferentiator::frequency_response(
    double frequency_hz) const noexcept {
  using Complex = std::complex<double>;
  const Complex z_inv = std::exp(Complex(0.0, -physics::kTwoPi * frequency_hz * sample_time_s_));
  const Complex section = (1.0 - alpha_) / (1.0 - alpha_ * z_inv);
  return (1.0 - z_inv) / sample_time_s_ * section * section;
}

double AccelerationDifferentiator::group_delay_s() const noexcept {
  return sample_time_s_ * (0.5 + 2.0 * alpha_ / (1.0 - alpha_));
}

}  // namespace drivecal::estimation
