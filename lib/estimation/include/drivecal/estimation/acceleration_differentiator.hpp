#pragma once
// The causal differentiator that gives dΩ/dt for the inertial term J_e·dΩ/dt of eq. 1
// (docs/estimation.md, "The differentiator"):
//
//   d[k] = (Ω[k] − Ω[k−1]) / T                                  backward difference   (A1)
//   s₁[k] = α s₁[k−1] + (1 − α) d[k]                             first pole            (A2)
//   â[k]  = α â[k−1]  + (1 − α) s₁[k],   α = e^(−2π f_a T)       second pole           (A3)
//
// a critically damped two-pole low-pass (unity gain at 0 Hz) after the backward difference. Its
// delay at low frequency is τ = T/2 + 2·α/(1 − α)·T ≈ 1/(π f_a). The corner f_a is low on purpose:
// the disturbance FRF G = T_m/T_c the compensator inverts was measured on the motor torque alone,
// so the velocity ripple that a load causes through the servo is already part of G and must not be
// subtracted as inertia (docs/estimation.md explains the numbers). The filter is meant to remove
// the inertia of the programmed motion; where the control supplies the motion's acceleration,
// pass it in the sample instead (AxisSample::nominal_acceleration_rad_per_s2).
//
// step() is noexcept and allocates nothing.

#include <complex>
#include <string>

namespace drivecal::estimation {

struct AccelerationDifferentiatorOptions {
  // f_a: corner of the two-pole low-pass (A2)–(A3), Hz; in (0, sample_rate/2).
  double filter_hz = 10.0;

  // InputError naming `where`.filter_hz when outside (0, sample_rate_hz/2) or not finite.
  void validate(double sample_rate_hz, const std::string& where) const;
};

class AccelerationDifferentiator {
 public:
  // InputError for a sample rate that is not positive and finite, or invalid options.
  explicit AccelerationDifferentiator(double sample_rate_hz,
                                      const AccelerationDifferentiatorOptions& options = {},
                                      const std::string& where = "acceleration");

  // â[k] from Ω[k]. The first sample after construction or reset() primes the filter (Ω[k−1] =
  // Ω[k], â = 0): a drive that is already accelerating is seen from its second sample on.
  double step(double velocity_rad_per_s) noexcept;
  void reset() noexcept;

  // Ω → â at frequency f, (A1)–(A3) at z = e^{j2πfT} (an ideal differentiator is j2πf).
  std::complex<double> frequency_response(double frequency_hz) const noexcept;
  // τ: the delay at 0 Hz, T/2 + 2αT/(1 − α); for a constant jerk j the estimate lags by j·τ.
  double group_delay_s() const noexcept;
  double sample_time_s() const noexcept { return sample_time_s_; }
  double alpha() const noexcept { return alpha_; }

 private:
  double sample_time_s_ = 0.0;
  double alpha_ = 0.0;
  double previous_velocity_rad_per_s_ = 0.0;
  double stage1_ = 0.0;
  double stage2_ = 0.0;
  bool primed_ = false;
};

}  // namespace drivecal::estimation
