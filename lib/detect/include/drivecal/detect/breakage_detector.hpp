#pragma once
// Tool breakage and tip loss from the residual between the measured (estimated) load and the
// virtual model's (docs/detection.md, "Breakage detector"; issue 5 §4; seed paper §3).
//
// At every tooth-period boundary (ToothPeriodAccumulator) the last revolution is judged, per
// channel c (spindle torque, tool-tip resultant) and tooth period i (0 = newest):
//
//   S_c   = max( mean over the revolution of L_v,c(o), floor_c )                      (D2)
//   r_c,i = ( L_m,c,i − L_v,c,i(o) ) / S_c                                             (D3)
//   r_i   = Σ_c w_c r_c,i / Σ_c w_c,    R = mean_i r_i  (the revolution's residual)    (D4)
//
// L_v(o) the virtual load at the feed override (D1). Nothing is judged unless, over the
// revolution and `guard_periods` periods before it, every sample's reference was located and
// engaged, the virtual load stayed within `max_virtual_change`·S_c, the revolution's mean
// virtual load was at least the floor, and the spindle turned. So air cuts, entries, exits and
// engagement or override steps are excluded by the virtual model itself, not by time delays.
//
//   d_i = r_i − r_{i+kN}, k = 1 and 2 (each tooth period against the same tooth one and two
//                         revolutions earlier: the tool's runout pattern cancels; needs k + 1
//                         steady revolutions + guard)
//   tooth breakage:  max_i d_i − min_i d_i > θ_A, min_i d_i < −θ_d,
//                    and (r_0 > −θ_tip or max_i d_i > θ_e)
//                    (i < N: the revolution's load is no longer shared by the teeth as it was:
//                    a period short of load, the next tooth cutting a double chip; the newest
//                    period still cuts or a period carries the excess, which tells it from a
//                    lost tip)
//   d_i = r_i − p_tooth(i)  (D6: against the reference pattern p, the r of the last revolution
//                         whose d against one revolution earlier stayed within θ_d everywhere:
//                         a repeating pattern; kept for reference_max_age_s while the load
//                         scale S_c stays within max_virtual_change of its own; the same three
//                         conditions as above. So a breakage is judged at the first revolution
//                         that can be judged after it, even when the revolutions around the
//                         break were held or skipped and the history is itself post-break)
//   (fast path, only with the reference's lookahead: r_0 < −θ_tip, r_i > −θ_d for 0 < i < N, the
//    lookahead engaged and its load within max_virtual_change: one empty period is a breakage)
//   tip loss:        r_0 < −θ_tip and r_1 < −θ_d   (an empty period after a short one)
//   overload:        R > θ_o over `overload_windows` consecutive judged periods
//
// push() is noexcept and allocates nothing.

#include <cstdint>

#include "drivecal/detect/detection_event.hpp"
#include "drivecal/detect/detector_sample.hpp"
#include "drivecal/detect/idle_torque_learner.hpp"
#include "drivecal/detect/tooth_period_accumulator.hpp"

namespace drivecal::detect {

// Why a completed period's revolution was not judged.
enum class SkipReason : std::uint8_t {
  kNone,             // it was judged
  kWarmup,           // not yet a revolution (and guard) of periods since the last restart
  kNoSignal,         // no enabled channel had valid samples in the whole window
  kNotLocated,       // a sample's reference was not located
  kAir,              // a sample's reference was not engaged (air cut, entry, exit)
  kVirtualChanging,  // the virtual load changed by more than max_virtual_change
  kBelowFloor,       // the virtual load was below every enabled channel's floor
  kSpindleSlow,      // the spindle turned slower than min_spindle_speed_rad_per_s
  kLatched,          // judged but every event type is latched (after a tip loss)
  kHeld,             // a sample had DetectorSample::hold (the caller paused the judgements)
};
inline constexpr int kSkipReasonCount = static_cast<int>(SkipReason::kHeld) + 1;
const char* to_string(SkipReason reason) noexcept;

struct BreakageDetectorOptions {
  ToothPeriodAccumulatorOptions periods;
  IdleTorqueOptions idle_torque;  // idle level of the torque estimate, learnt in air
  bool use_torque = true;         // judge the spindle torque channel when it is valid
  bool use_resultant = true;      // judge the tool-tip resultant channel when it is valid
  double torque_weight = 1.0;     // w_c of (D4), >= 0
  double resultant_weight = 1.0;
  double torque_floor_Nm = 0.2;  // floor_c of (D2): below it a channel is not judged
  double resultant_floor_N = 20.0;
  // The virtual load's (max − min) over the judged window, relative to S_c, above which the
  // revolution is not judged (engagement or override changing within it).
  double max_virtual_change = 0.2;
  int guard_periods = 1;  // periods before the revolution that must be steady too
  double min_spindle_speed_rad_per_s = 10.0;
  // A channel counts in a period when at least this fraction of its samples carry it.
  double min_valid_fraction = 0.9;
  // θ_A: the range max_i d_i − min_i d_i of the revolution's tooth-period changes d_i
  double breakage_range_threshold = 0.35;
  double breakage_deficit_threshold = 0.25;  // θ_d: and min_i d_i < −θ_d
  // θ_e: and either r_0 > −θ_tip or max_i d_i > θ_e (the double chip of the next tooth)
  double breakage_excess_threshold = 0.35;
  double tip_loss_threshold = 0.6;  // θ_tip
  double overload_threshold = 1.0;  // θ_o (measured twice the virtual load)
  int overload_windows = 3;
  // How long the reference pattern of (D6) stays usable after the revolution it was taken from
  // (the tool's runout pattern relative to the load drifts with the engagement and with wear).
  double reference_max_age_s = 1.0;

  void validate() const;  // InputError naming the field ("breakage.<field>")
};

// The detector's output after each push (valid until the next push).
struct DetectorOutput {
  bool has_event = false;        // an event was raised by this sample
  DetectionEvent event;          // the event (when has_event)
  bool window_complete = false;  // this sample ended a tooth period: the fields below are new
  bool judged = false;           // the last revolution was judged
  SkipReason skip = SkipReason::kWarmup;
  double period_residual = 0.0;      // r_0 (combined)
  double revolution_residual = 0.0;  // R
  // Last revolution's means: measured, and virtual at the override (the baseline: its own
  // reference revolution); 0 for a channel without samples.
  double measured_torque_Nm = 0.0, virtual_torque_Nm = 0.0;
  double measured_resultant_N = 0.0, virtual_resultant_N = 0.0;
  double idle_torque_Nm = 0.0;  // level subtracted from the torque
  std::int64_t windows = 0;     // completed periods since construction
  std::int64_t judged_windows = 0;
  std::int64_t events = 0;
};

class BreakageDetector {
 public:
  explicit BreakageDetector(const BreakageDetectorOptions& options = {});

  const DetectorOutput& push(const DetectorSample& sample) noexcept;

  // Allows every event type again (after the operator acknowledged). The state is kept.
  void rearm() noexcept;
  // Forgets everything (also done on a tool or flute change).
  void reset() noexcept;
  const DetectorOutput& output() const noexcept { return out_; }
  const BreakageDetectorOptions& options() const noexcept { return options_; }
  const ToothPeriodAccumulator& periods() const noexcept { return acc_; }

 private:
  void evaluate(const DetectorSample& sample) noexcept;
  bool previous_revolution_steady(int n, int back, const bool judged[2], double torque_scale,
                                  double resultant_scale) const noexcept;
  void raise(EventType type, Channel channel, const DetectorSample& s, int tooth, double value,
             double threshold) noexcept;

  BreakageDetectorOptions options_;
  ToothPeriodAccumulator acc_;
  IdleTorqueLearner idle_;
  DetectorOutput out_;
  int tool_ = 0;
  int flutes_ = 0;
  bool have_last_t_ = false;
  double last_t_s_ = 0.0;
  bool latched_[4] = {false, false, false, false};
  int overload_run_ = 0;
  // The reference pattern of (D6), per tooth in the spindle angle frame.
  bool reference_valid_ = false;
  double reference_r_[kMaxFlutes] = {};
  double reference_t_s_ = 0.0;
  double reference_scale_[2] = {0.0, 0.0};
  bool reference_channels_[2] = {false, false};
};

}  // namespace drivecal::detect
