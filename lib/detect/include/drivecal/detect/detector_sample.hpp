#pragma once
// The per-sample input of the detectors (docs/detection.md, "Input"): what the monitor knows at
// one scope sample — the estimated (sensorless) spindle torque and tool-tip resultant force, the
// spindle angle and speed, where the machine is, and the virtual process model's reference for
// this instant (the located lib/process state, aligned by the monitor to the estimate's delay).
// Plain numbers: this module does not depend on lib/process or lib/estimation.

#include <Eigen/Core>
#include <cstdint>

namespace drivecal::detect {

inline constexpr int kMaxFlutes = 16;  // == process::kMaxFlutes

// The virtual model's expectation for one sample: one row of process::StateTable, values at
// 100 % feed override (the nominal feed per tooth). Each value is a revolution aggregate.
struct VirtualReference {
  bool located = false;                 // a state was found for the live block and position
  bool engaged = false;                 // StateTable::engaged: the cutter meets material
  double mean_torque_Nm = 0.0;          // StateTable::mean_torque_Nm, >= 0
  double mean_resultant_N = 0.0;        // StateTable::mean_resultant_N (mean |F_xy|), >= 0
  double torque_gain_Nm_per_m = 0.0;    // StateTable::torque_gain_Nm_per_m: ∂T̄/∂f_t
  double resultant_gain_N_per_m = 0.0;  // StateTable::resultant_gain_N_per_m: ∂|F_xy|‾/∂f_t
  double feed_per_tooth_m = 0.0;        // StateTable::feed_per_tooth_m: nominal f_t, >= 0
  // Optional lookahead: the states over the next ~10 ms of nominal time from this one
  // (ProcessLocator::lookahead; the horizon must cover the alignment tolerance, one state period
  // plus the delay uncertainty). With it BreakageDetector may report a breakage from a single
  // empty tooth period, one period sooner (docs/detection.md). Leave ahead_known false if not
  // computed: the detector then waits for the next tooth's period.
  bool ahead_known = false;
  bool ahead_engaged = false;          // every state of the horizon is engaged
  double ahead_min_torque_Nm = 0.0;    // smallest mean_torque_Nm over the horizon
  double ahead_min_resultant_N = 0.0;  // smallest mean_resultant_N over the horizon

  // The expected mean load at feed override o (fraction, 1 = 100 %), first order in f_t:
  // load(o) = load + gain·(o − 1)·f_t, never below 0 (docs/detection.md, eq. D1).
  double torque_at(double feed_override) const noexcept {
    const double v =
        mean_torque_Nm + torque_gain_Nm_per_m * (feed_override - 1.0) * feed_per_tooth_m;
    return v > 0.0 ? v : 0.0;
  }
  double resultant_at(double feed_override) const noexcept {
    const double v =
        mean_resultant_N + resultant_gain_N_per_m * (feed_override - 1.0) * feed_per_tooth_m;
    return v > 0.0 ? v : 0.0;
  }
};

struct DetectorSample {
  double t_s = 0.0;                                      // sample time
  std::int64_t block_number = 0;                         // NC block number in execution
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // tool tip, machine frame (for events)
  int tool = 0;    // T number in effect (a change resets the detectors' state for the new tool)
  int flutes = 0;  // teeth of that tool, 1 … kMaxFlutes; anything else: nothing is judged
  // Measured spindle angle in rad, any origin; it may wrap (e.g. the control's 0…360° converted
  // to rad) or be ω integrated. Consecutive samples must differ by less than π.
  double spindle_angle_rad = 0.0;
  double spindle_speed_rad_per_s = 0.0;  // |ω| measured
  // f_t,actual / f_t,virtual: the effective feed override (best: live path speed over the
  // virtual state's path speed), times n_virtual / n_actual when the spindle speed differs.
  double feed_override = 1.0;
  bool torque_valid = false;     // an estimated spindle torque is available for this sample
  double torque_Nm = 0.0;        // estimation::SpindleEstimate::resisting_torque_Nm (>= 0 cutting)
  bool resultant_valid = false;  // an estimated tool-tip force is available
  double resultant_N = 0.0;      // |(F_x, F_y)| of estimation::ForceEstimate::tool_tip_force_N
  VirtualReference reference;    // ignored by BaselineDetector
  // The caller pauses the judgements for this sample (the monitor: a motion transient of the
  // force estimate, a chatter event): its tooth period is not judged (SkipReason::kHeld) and the
  // wear tracker skips it, but the sample is NOT air — the idle-torque learner keeps following
  // reference.engaged (the virtual model), so a pause in a cut never learns the cutting torque as
  // the idle level. Ignored by BaselineDetector.
  bool hold = false;
};

}  // namespace drivecal::detect
