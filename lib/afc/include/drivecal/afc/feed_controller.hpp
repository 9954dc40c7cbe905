#pragma once
// Adaptive feed control (issue 5 §5, docs/afc.md): sets the feed override so that the controlled
// load (peak resultant force or spindle torque, per tool) holds the tool's reference.
//
// Load model (first order in the feed per tooth, docs/afc.md eq. A1): at override o the feed per
// tooth is o·f_t and
//     L(o) = k · (L_v + G·f_t·(o − 1)) = k · (E + G·f_t·o),   E = L_v − G·f_t      (A1)
// with L_v the virtual load at 100 %, G = ∂L/∂f_t the virtual process gain, and k the
// measured/virtual ratio (cutting coefficients, wear), estimated online.
//   feedforward  o_ff = min over the upcoming states within the response horizon of
//                (L_ref/k̂ − E)/(G·f_t)                                            (A2)
//   feedback     k̂ ← k̂ + (T/τ_k)·(L_meas/L̂(o_meas) − k̂)   (engaged, steady states)  (A3)
// so the loop gain k̂·G·f_t is scheduled from the virtual model at every state.
//
// Real-time: step() is noexcept and allocates nothing; call it at 10 Hz or faster.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>

#include "drivecal/afc/limits.hpp"

namespace drivecal::afc {

// One virtual process state at 100 % override (the monitor fills it from process::StateTable).
struct VirtualLoad {
  double t_nominal_s = 0.0;       // nominal time of the state (100 % override)
  bool engaged = false;           // the cutter meets material
  double load = 0.0;              // L_v in the quantity's unit (peak_resultant_N or mean_torque_Nm)
  double gain_per_m = 0.0;        // G = ∂L/∂f_t (unit per m of feed per tooth), >= 0
  double feed_per_tooth_m = 0.0;  // nominal f_t at 100 %
  // Within FeedControllerOptions::corner_span_s (nominal) after a change of the programmed path
  // direction by more than corner_angle_deg (the monitor sets it from the states' path_direction):
  // the feedforward keeps corner_margin on the load there.
  bool corner = false;
};

// Fills a VirtualLoad from the columns of a process state (no dependency on lib/process): for
// the peak resultant the gain is resultant_gain_N_per_m · peak/mean (the peak scales with the
// mean, docs/afc.md), for the torque it is torque_gain_Nm_per_m.
VirtualLoad make_virtual_load(ControlledQuantity quantity, double t_nominal_s, bool engaged,
                              double peak_resultant_N, double mean_resultant_N,
                              double resultant_gain_N_per_m, double mean_torque_Nm,
                              double torque_gain_Nm_per_m, double feed_per_tooth_m) noexcept;

enum class ControlStrategy {
  kFeedforwardFeedback,  // (A2)+(A3): the virtual model's lookahead and scheduled gain
  kFeedbackOnly,         // no virtual model: integral control on the measured load alone
};

struct FeedControllerOptions {
  ControlStrategy strategy = ControlStrategy::kFeedforwardFeedback;
  double period_s = 0.1;           // T: interval between step() calls, 0.001 … 0.1
  double response_delay_s = 0.05;  // override written → feed changes (link, PLC, interpolator)
  double response_lag_s = 0.02;    // first-order time constant of the feed after the delay
  double ratio_time_constant_s = 0.2;  // τ_k of (A3), > 0
  // Largest rise of the override in material per second (falls are immediate), > 0.
  double max_rise_per_s = 1.0;
  double ratio_min = 0.3;  // clamp of k̂
  double ratio_max = 3.0;
  // A measurement updates k̂ only where the virtual load is steady: the measured state and the
  // current state engaged, both past entry, and their virtual loads within this fraction.
  double steady_fraction = 0.1;
  double feedback_time_constant_s = 0.3;  // kFeedbackOnly: integral time constant
  double yield_tolerance = 0.1;  // operator yield when the panel is below 1 − this (AFC: 10 %)
  double load_floor_fraction = 0.05;  // loads below this · reference count as "no load"
  // Consecutive measurements needing less than the stop floor before the NC stop (≥ 1): one
  // control window of a sensorless estimate can carry a motion transient (an axis accelerating
  // at an entry); a real gross overload lasts.
  int stop_floor_confirmations = 2;
  // Corners (VirtualLoad::corner): where the programmed path changes direction the machine's load
  // overshoots its steady value for a few tooth periods (the chip interrupted at the corner's
  // slow-down and resumed on a tool that springs back; a rigid virtual model has no such
  // transient: on virtual-tnc's dynamometer +5–10 % for about three tooth periods at every corner
  // of afc_steps.nc). The feedforward takes the load of those states as (1 + corner_margin) times
  // the model's, >= 0; 0 turns it off.
  double corner_margin = 0.1;
  double corner_angle_deg = 10.0;  // direction change that makes a corner, (0, 180]
  double corner_span_s = 0.03;     // nominal time after the corner that carries the margin, >= 0

  // Nominal-time span of the lookahead step() needs at override `max_override`:
  // max_override · (response_delay + 4·response_lag + period).
  double horizon_s(double max_override) const noexcept;
  void validate() const;  // InputError naming the field
};

enum class ControlMode : std::uint8_t {
  kAir,            // not engaged, none within the horizon: air override
  kApproach,       // not engaged yet, engagement within the horizon: entry cap + feedforward
  kEntry,          // engaged for less than entry_time_s: entry cap + feedforward
  kControl,        // in material: feedforward + feedback
  kOperatorYield,  // the panel is turned down: never above the panel (written <= 1)
  kOverload,       // at min_override and the load still above the reference
  kInactive,       // no tool selected / no input: neutral 100 %
};
std::string_view to_string(ControlMode mode) noexcept;

struct ControlInput {
  double t_s = 0.0;
  // upcoming[0]: the virtual state at the cutter now; then the lookahead in nominal time, at
  // least FeedControllerOptions::horizon_s(max_override) long (a shorter span is used as given).
  std::span<const VirtualLoad> upcoming;
  // The measurement (aligned by the monitor to the virtual state it belongs to):
  bool has_measurement = false;
  double measured_load = 0.0;        // same quantity and unit as the reference (e.g. peak |F_xy| N)
  VirtualLoad measured_state;        // the virtual state at which it was measured
  double measured_feed_ratio = 1.0;  // actual / nominal feed per tooth when measured (the
                                     // effective override then, or path speed ratio)
  // Read back from the control (R_RI 25): the override in effect = PLC × panel; < 0 unknown.
  double effective_override = -1.0;
};

struct ControlOutput {
  double override = 1.0;  // fraction to write to the PLC feed word
  ControlMode mode = ControlMode::kInactive;
  Reaction reaction = Reaction::kNone;  // requested this step (edge: once per episode)
  bool stop_floor = false;              // the reaction comes from the fixed stop floor
  double reference = 0.0;               // L_ref, quantity unit
  double predicted_load = 0.0;          // k̂ · L(o) at the current state for the output override
  double ratio = 1.0;                   // k̂
  double feedforward_override = 1.0;    // o_ff before clamps (kFeedbackOnly: the integrator)
  double panel = 1.0;                   // estimated panel override (effective / written)
  bool clamped_min = false;
  bool clamped_max = false;
  std::uint64_t steps = 0;
};

class FeedController {
 public:
  explicit FeedController(FeedControllerOptions options = {});

  // Selects the tool's limits with its resolved reference (ToolLimits::resolved_reference);
  // resets the ratio estimate to 1 and the episode state. noexcept, no allocation.
  void select_tool(const ToolLimits& limits, double reference) noexcept;
  // One control step. noexcept, no allocation.
  ControlOutput step(const ControlInput& input) noexcept;
  // Back to kInactive (e.g. the link dropped); the next select_tool/step restarts.
  void reset() noexcept;

  const FeedControllerOptions& options() const noexcept { return options_; }
  const ToolLimits& limits() const noexcept { return limits_; }
  double ratio() const noexcept { return ratio_; }
  bool active() const noexcept { return active_; }

 private:
  static constexpr std::size_t kHistory = 64;  // written overrides, for the panel estimate

  double required_override(const VirtualLoad& state) const noexcept;
  // The response horizon at path rate `rate` for a step of `period_s` (horizon_s of the options
  // with the step's own period).
  double horizon_s(double rate, double period_s) const noexcept;
  std::pair<double, double> written_range(double delay_s) const noexcept;
  void remember_written(double override) noexcept;

  FeedControllerOptions options_;
  ToolLimits limits_;
  double reference_ = 0.0;
  bool active_ = false;
  double ratio_ = 1.0;
  double integrator_ = 1.0;  // kFeedbackOnly
  double last_output_ = 1.0;
  double last_desired_ = 1.0;              // desired effective override of the last step
  double engaged_since_nominal_s_ = -1.0;  // nominal time the current engagement began
  double overload_since_s_ = -1.0;
  bool overload_reported_ = false;
  bool stop_reported_ = false;
  int stop_floor_count_ = 0;
  std::array<double, kHistory> written_{};
  std::size_t written_count_ = 0;
  std::uint64_t steps_ = 0;
  double last_t_s_ = 0.0;  // ControlInput::t_s of the previous step
  bool has_last_t_ = false;
};

}  // namespace drivecal::afc
