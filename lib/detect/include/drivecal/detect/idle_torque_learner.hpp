#pragma once
// The idle level of the estimated spindle torque (docs/detection.md, "Idle torque"). Without
// the spindle's friction in the estimator, the estimate carries the bearing friction, a few
// percent of a cutting torque and speed dependent. The learner follows the estimate with an
// exponential average while the virtual model says the tool is in air (located, not engaged)
// and the spindle turns; the detectors subtract it. noexcept, no allocation.

#include "drivecal/detect/detector_sample.hpp"

namespace drivecal::detect {

struct IdleTorqueOptions {
  bool enabled = true;
  double time_constant_s = 0.2;       // of the exponential average, in air time
  double min_speed_rad_per_s = 10.0;  // below: the spindle is (nearly) stopped; no update
  // A change of spindle speed by more than this fraction since the level was learnt forgets it
  // (the friction depends on the speed); it is relearnt in the next air move.
  double speed_change_fraction = 0.1;
  // Air time before learning starts: the estimate's lag and low-pass must have let the last
  // cut's torque die away (it would otherwise be learnt as idle torque).
  double settle_s = 0.05;

  void validate(const char* where) const;  // InputError naming `where`.<field>
};

class IdleTorqueLearner {
 public:
  explicit IdleTorqueLearner(const IdleTorqueOptions& options = {});

  // Updates from the sample (in air) and returns the level to subtract from its torque.
  double update(const DetectorSample& sample, double sample_time_s) noexcept;
  double level_Nm() const noexcept { return level_Nm_; }
  bool learnt() const noexcept { return learnt_; }
  void reset() noexcept;

 private:
  IdleTorqueOptions options_;
  double level_Nm_ = 0.0;
  double speed_rad_per_s_ = 0.0;  // speed the level was learnt at
  double weight_ = 0.0;           // accumulated air time, for the start-up average
  double air_time_s_ = 0.0;       // time since the reference went into air
  bool learnt_ = false;
};

}  // namespace drivecal::detect
