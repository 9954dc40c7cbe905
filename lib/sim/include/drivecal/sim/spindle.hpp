#pragma once
// The main spindle: rotor + spindle inertia J, LuGre bearing friction, an R–L motor with back-EMF
// under a current PI with voltage limit, and a speed PI on the encoder's difference quotient with
// a ramped speed command (docs/virtual-tnc.md, "Spindle"). States [φ, ω, i], discretised exactly
// (zero-order hold). noexcept, no allocation in step().

#include <Eigen/Core>
#include <cstdint>

#include "drivecal/sim/feed_drive.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "drivecal/sim/pi_controller.hpp"
#include "drivecal/sim/random_source.hpp"

namespace drivecal::sim {

struct SpindleSignals {
  double speed_rpm = 0.0;          // measured (encoder, speed filter), signed
  double nominal_current_A = 0.0;  // current command of the speed loop
  double actual_current_A = 0.0;   // measured current: noise + ADC quantisation
  double angle_rad = 0.0;          // measured angle in [0, 2π)
  double commanded_rpm = 0.0;      // speed command after override and ramp, signed
  double load_torque_Nm = 0.0;     // external (cutting) torque applied
};

class Spindle {
 public:
  Spindle(const SpindleDefinition& spindle, const DriveTiming& timing,
          const SwitchesDefinition& switches, std::uint64_t seed);

  // One internal step under the external load torque (opposing positive rotation when positive);
  // `target_rpm` is the signed speed the NC asks for (ramped here).
  void step(double load_torque_Nm, double target_rpm) noexcept;

  const SpindleSignals& signals() const noexcept { return signals_; }
  double true_speed_rad_per_s() const noexcept { return x_(1); }
  double true_angle_rad() const noexcept { return x_(0); }  // unwrapped, positive with M3
  double true_current_A() const noexcept { return x_(2); }

 private:
  void measure_and_control(double target_rpm) noexcept;

  SpindleDefinition spindle_;
  DriveTiming timing_;
  SwitchesDefinition switches_;
  Eigen::Matrix3d Ad_;
  Eigen::Matrix<double, 3, 2> Bd_;  // inputs [u, T_f + T_load]
  physics::LuGreParameters lugre_;
  RandomSource noise_;
  double encoder_rad_;
  double speed_alpha_;
  Eigen::Vector3d x_ = Eigen::Vector3d::Zero();
  double z_ = 0.0;
  double voltage_V_ = 0.0;
  double reference_rad_per_s_ = 0.0;
  double angle_at_speed_sample_rad_ = 0.0;
  double speed_filtered_rad_per_s_ = 0.0;
  PiController speed_pi_;
  PiController current_pi_;
  std::int64_t tick_ = 0;
  SpindleSignals signals_;
};

}  // namespace drivecal::sim
