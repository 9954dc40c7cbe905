#pragma once
// Tool wear as the trend of the measured/virtual load ratio per tool (docs/detection.md,
// "Wear"; issue 5 §4): like AFC's or TMAC's wear limit, but against the virtual model instead of
// a teach-in cut. At every tooth-period boundary whose last revolution is steady in the virtual
// model (same rules as BreakageDetector: located, engaged, virtual load within
// max_virtual_change, above the floor), the revolution's ratio
//
//   q = Σ_c w_c L̄_m,c / L̄_v,c(o) / Σ_c w_c                                           (W1)
//
// updates the tool's exponential average over its cutting time t_c (time constant τ_q)
//
//   q̂ ← q̂ + (1 − e^(−Δt/τ_q)) (q − q̂)                                                 (W2)
//
// and an exponentially weighted least-squares line q ≈ a + b t_c (memory τ_b): b is the wear
// rate (per second of cutting). When q̂ (or q̂ / q̂_first with relative_to_first_cut, q̂_first
// the average over the first first_cut_s of cutting) reaches the tool's limit, one kWearLimit
// event is raised for that tool. Revolutions with a ratio below min_ratio (a lost tip, a broken
// tool) are left out. push() is noexcept and allocates nothing (the tool table has a fixed
// capacity, max_tools).

#include <cstdint>
#include <span>
#include <vector>

#include "drivecal/detect/detection_event.hpp"
#include "drivecal/detect/detector_sample.hpp"
#include "drivecal/detect/idle_torque_learner.hpp"
#include "drivecal/detect/tooth_period_accumulator.hpp"

namespace drivecal::detect {

struct ToolWearLimit {
  int tool = 0;              // T number
  double limit_ratio = 1.3;  // wear limit of that tool (ratio, > 0)
};

struct WearTrackerOptions {
  ToothPeriodAccumulatorOptions periods;
  IdleTorqueOptions idle_torque;
  bool use_torque = true;
  bool use_resultant = true;
  double torque_weight = 1.0;
  double resultant_weight = 1.0;
  double torque_floor_Nm = 0.2;  // a channel below its floor is not used
  double resultant_floor_N = 20.0;
  double max_virtual_change = 0.1;  // stricter than the breakage detector's: steady cuts only
  int guard_periods = 1;
  double min_spindle_speed_rad_per_s = 10.0;
  double min_valid_fraction = 0.9;
  double default_limit_ratio = 1.3;  // for tools not in `limits`
  std::vector<ToolWearLimit> limits;
  double ratio_time_constant_s = 10.0;  // τ_q, seconds of cutting
  double slope_time_constant_s = 60.0;  // τ_b, seconds of cutting
  double min_cut_time_s = 2.0;          // of steady cutting before a tool can raise its event
  double min_ratio = 0.3;               // revolutions below are not wear (tool lost)
  bool relative_to_first_cut = false;   // limit on q̂ / q̂_first instead of q̂
  double first_cut_s = 5.0;             // cutting time that defines q̂_first
  int max_tools = 64;

  void validate() const;  // InputError naming the field ("wear.<field>")
};

// The wear state of one tool.
struct ToolWearState {
  int tool = 0;
  double limit_ratio = 1.3;
  double cut_time_s = 0.0;       // steady cutting time counted (s)
  std::int64_t revolutions = 0;  // judged windows (one per tooth period)
  double ratio = 0.0;            // last q
  double ratio_ewma = 0.0;       // q̂
  double slope_per_s = 0.0;      // b (ratio per second of cutting)
  double first_cut_ratio = 0.0;  // q̂_first (valid when first_cut_done)
  bool first_cut_done = false;
  bool limit_reached = false;  // the event was raised
  // The tracked quantity compared with the limit: q̂, or q̂ / q̂_first.
  double tracked() const noexcept;
  // Cutting time until the limit at the present slope (s); negative when not approaching.
  double time_to_limit_s() const noexcept;
  // Weighted least-squares sums of (W2)'s line (exponential forgetting).
  double sw = 0.0, st = 0.0, sq = 0.0, stt = 0.0, stq = 0.0;
  double first_sum = 0.0, first_time = 0.0;
};

struct WearOutput {
  bool has_event = false;  // a tool reached its wear limit with this sample
  DetectionEvent event;    // kWearLimit: value = the tracked ratio, threshold = the limit
  bool updated = false;    // a steady revolution updated the current tool's state
  const ToolWearState* tool = nullptr;  // the current tool's state (nullptr: none)
  std::int64_t tools_dropped = 0;       // samples of tools beyond max_tools (not tracked)
};

class WearTracker {
 public:
  explicit WearTracker(const WearTrackerOptions& options = {});

  const WearOutput& push(const DetectorSample& sample) noexcept;
  // States of the tools seen so far (in order of appearance).
  std::span<const ToolWearState> tools() const noexcept {
    return {tools_.data(), static_cast<std::size_t>(tool_count_)};
  }
  const ToolWearState* tool_state(int tool) const noexcept;
  const WearOutput& output() const noexcept { return out_; }
  // Forgets every tool (new run).
  void reset() noexcept;

 private:
  ToolWearState* find_or_add(int tool) noexcept;
  double limit_for(int tool) const noexcept;
  void evaluate(const DetectorSample& s, ToolWearState& state) noexcept;

  WearTrackerOptions options_;
  ToothPeriodAccumulator acc_;
  IdleTorqueLearner idle_;
  WearOutput out_;
  std::vector<ToolWearState> tools_;
  int tool_count_ = 0;
  int current_tool_ = 0;
  int current_flutes_ = 0;
  bool have_last_t_ = false;
  double last_t_s_ = 0.0;
};

}  // namespace drivecal::detect
