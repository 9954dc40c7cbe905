#pragma once
// Spindle torque from the spindle motor current (docs/estimation.md, "Spindle"):
//
//   T_s = K_t,s · i_s − J_s · dω/dt − T_f,s(ω)                                   (S1)
//
// The machine profile of format version 1 has no spindle section, so the spindle's parameters are
// given by the caller (SpindleParameters: K_t,s from the datasheet; J_s and the bearing friction
// when they are known). Without J_s the inertial term is left out, without friction the friction
// term: the estimate then carries the spindle's acceleration torque during speed changes and its
// (speed-dependent) idle friction torque; a caller that compares against a virtual cutting torque
// should remove the idle level measured in air.
//
// step() is noexcept and allocates nothing.

#include <optional>
#include <string>

#include "drivecal/estimation/acceleration_differentiator.hpp"
#include "drivecal/physics/lugre.hpp"

namespace drivecal::estimation {

struct SpindleParameters {
  double torque_constant_Nm_per_A = 0.0;  // K_t,s > 0 (datasheet)
  std::optional<double> inertia_kgm2;     // J_s > 0: rotor, spindle and tool; absent: not removed
  std::optional<physics::LuGreParameters> friction;  // bearing friction; absent: not removed

  // InputError naming `where`.<field>.
  void validate(const std::string& where) const;
};

struct SpindleEstimatorOptions {
  AccelerationDifferentiatorOptions acceleration;  // for dω/dt (only used with an inertia)
  void validate(double sample_rate_hz, const std::string& where) const;
};

struct SpindleSample {
  double current_A = 0.0;           // torque-producing spindle motor current
  double velocity_rad_per_s = 0.0;  // spindle angular velocity ω (signed: M3 positive)
  std::optional<double> nominal_acceleration_rad_per_s2;  // as AxisSample's
};

struct SpindleEstimate {
  bool valid = true;                     // false: a value of the sample was not finite
  double motor_torque_Nm = 0.0;          // K_t,s·i_s
  double acceleration_rad_per_s2 = 0.0;  // dω/dt used (0 without an inertia)
  double friction_torque_Nm = 0.0;       // T_f,s (0 without friction parameters)
  // T_s of (S1) in the spindle's frame: positive opposes positive rotation (the sign of
  // virtual-tnc's external spindle torque).
  double load_torque_Nm = 0.0;
  // T_s·sgn(ω) (sgn(0) = +1): the torque resisting the rotation, ≥ 0 when cutting in either
  // direction (the sign of the virtual process file's torque).
  double resisting_torque_Nm = 0.0;
};

class SpindleTorqueEstimator {
 public:
  SpindleTorqueEstimator(const SpindleParameters& parameters, double sample_rate_hz,
                         const SpindleEstimatorOptions& options = {},
                         const std::string& where = "spindle");

  SpindleEstimate step(const SpindleSample& sample) noexcept;
  void reset() noexcept;

  const SpindleParameters& parameters() const noexcept { return parameters_; }

 private:
  SpindleParameters parameters_;
  double sample_time_s_;
  AccelerationDifferentiator differentiator_;
  double z_rad_ = 0.0;
  bool started_ = false;
};

}  // namespace drivecal::estimation
