#include "drivecal/afc/feed_controller.hpp"

#include <algorithm>
#include <cmath>

#include "drivecal/core/error.hpp"

namespace drivecal::afc {
namespace {

// The first-order lag has settled to e^-4 ≈ 2 % after this many time constants.
constexpr double kLagSettlingFactor = 4.0;
// Process gains·f_t below this fraction of the reference: the feed does not move the load.
constexpr double kMinFeedSensitivity = 1e-6;
// Written overrides below this are a feed hold: the panel cannot be estimated from them.
constexpr double kMinOverrideForPanel = 0.02;
// The panel counts as turned up above 1 + this (then the controller divides by it).
constexpr double kPanelUpTolerance = 0.02;
// An overload episode ends when the measured load needs 5 % more than the minimum override.
constexpr double kOverloadHysteresis = 0.05;
// The interval between two step() calls is taken from ControlInput::t_s within [1, this] periods
// (a longer gap, e.g. a lost link, counts as this many).
constexpr double kMaxStepPeriods = 3.0;

[[noreturn]] void reject(const char* field, const char* what) {
  throw InputError(what, std::string("FeedControllerOptions::") + field);
}

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

VirtualLoad make_virtual_load(ControlledQuantity quantity, double t_nominal_s, bool engaged,
                              double peak_resultant_N, double mean_resultant_N,
                              double resultant_gain_N_per_m, double mean_torque_Nm,
                              double torque_gain_Nm_per_m, double feed_per_tooth_m) noexcept {
  VirtualLoad v;
  v.t_nominal_s = t_nominal_s;
  v.engaged = engaged;
  v.feed_per_tooth_m = std::max(feed_per_tooth_m, 0.0);
  if (quantity == ControlledQuantity::kSpindleTorque) {
    v.load = std::max(mean_torque_Nm, 0.0);
    v.gain_per_m = std::max(torque_gain_Nm_per_m, 0.0);
  } else {
    v.load = std::max(peak_resultant_N, 0.0);
    // The peak of |F_xy| scales with the revolution mean to first order (the shape of the
    // force over the revolution is set by the engagement, not by f_t).
    const double shape = mean_resultant_N > 0.0 ? peak_resultant_N / mean_resultant_N : 1.0;
    v.gain_per_m = std::max(resultant_gain_N_per_m * shape, 0.0);
  }
  return v;
}

double FeedControllerOptions::horizon_s(double max_override) const noexcept {
  return std::max(max_override, 0.0) *
         (response_delay_s + kLagSettlingFactor * response_lag_s + period_s);
}

void FeedControllerOptions::validate() const {
  if (!(std::isfinite(period_s) && period_s >= 0.001 && period_s <= 0.1)) {
    reject("period_s", "must be in [0.001, 0.1] s (10 Hz or faster)");
  }
  if (!(std::isfinite(response_delay_s) && response_delay_s >= 0.0 && response_delay_s <= 2.0)) {
    reject("response_delay_s", "must be in [0, 2] s");
  }
  if (!(std::isfinite(response_lag_s) && response_lag_s >= 0.0 && response_lag_s <= 2.0)) {
    reject("response_lag_s", "must be in [0, 2] s");
  }
  if (!finite_positive(ratio_time_constant_s)) reject("ratio_time_constant_s", "must be > 0");
  if (!(finite_positive(ratio_min) && ratio_min <= 1.0)) {
    reject("ratio_min", "must be in (0, 1]");
  }
  if (!(std::isfinite(ratio_max) && ratio_max >= 1.0)) reject("ratio_max", "must be >= 1");
  if (!(finite_positive(steady_fraction) && steady_fraction <= 1.0)) {
    reject("steady_fraction", "must be in (0, 1]");
  }
  if (!finite_positive(max_rise_per_s)) reject("max_rise_per_s", "must be > 0");
  if (stop_floor_confirmations < 1) reject("stop_floor_confirmations", "must be >= 1");
  if (!(std::isfinite(corner_margin) && corner_margin >= 0.0 && corner_margin <= 1.0)) {
    reject("corner_margin", "must be in [0, 1]");
  }
  if (!(std::isfinite(corner_angle_deg) && corner_angle_deg > 0.0 && corner_angle_deg <= 180.0)) {
    reject("corner_angle_deg", "must be in (0, 180]");
  }
  if (!(std::isfinite(corner_span_s) && corner_span_s >= 0.0 && corner_span_s <= 1.0)) {
    reject("corner_span_s", "must be in [0, 1] s");
  }
  if (!finite_positive(feedback_time_constant_s)) {
    reject("feedback_time_constant_s", "must be > 0");
  }
  if (!(std::isfinite(yield_tolerance) && yield_tolerance >= 0.0 && yield_tolerance < 1.0)) {
    reject("yield_tolerance", "must be in [0, 1)");
  }
  if (!(finite_positive(load_floor_fraction) && load_floor_fraction < 1.0)) {
    reject("load_floor_fraction", "must be in (0, 1)");
  }
}

double FeedController::horizon_s(double rate, double period_s) const noexcept {
  return std::max(rate, 0.0) *
         (options_.response_delay_s + kLagSettlingFactor * options_.response_lag_s + period_s);
}

std::string_view to_string(ControlMode mode) noexcept {
  switch (mode) {
    case ControlMode::kAir:
      return "air";
    case ControlMode::kApproach:
      return "approach";
    case ControlMode::kEntry:
      return "entry";
    case ControlMode::kControl:
      return "control";
    case ControlMode::kOperatorYield:
      return "operator_yield";
    case ControlMode::kOverload:
      return "overload";
    case ControlMode::kInactive:
      return "inactive";
  }
  return "?";
}

FeedController::FeedController(FeedControllerOptions options) : options_(options) {
  options_.validate();
}

void FeedController::select_tool(const ToolLimits& limits, double reference) noexcept {
  limits_ = limits;
  reference_ = std::isfinite(reference) ? std::max(reference, 0.0) : 0.0;
  active_ = reference_ > 0.0;
  ratio_ = 1.0;
  integrator_ = limits_.entry_override;
  last_desired_ = limits_.entry_override;
  engaged_since_nominal_s_ = -1.0;
  overload_since_s_ = -1.0;
  overload_reported_ = false;
  stop_reported_ = false;
  stop_floor_count_ = 0;
}

void FeedController::reset() noexcept {
  active_ = false;
  has_last_t_ = false;
  ratio_ = 1.0;
  integrator_ = 1.0;
  last_output_ = 1.0;
  last_desired_ = 1.0;
  engaged_since_nominal_s_ = -1.0;
  overload_since_s_ = -1.0;
  overload_reported_ = false;
  stop_reported_ = false;
  stop_floor_count_ = 0;
  written_count_ = 0;
}

void FeedController::remember_written(double override) noexcept {
  written_[written_count_ % kHistory] = override;
  ++written_count_;
  last_output_ = override;
}

// The smallest and largest override written over the last `delay_s` plus one period: the
// read-back may show any of them. {-1, -1} before the first write.
std::pair<double, double> FeedController::written_range(double delay_s) const noexcept {
  if (written_count_ == 0) return {-1.0, -1.0};
  const auto back = static_cast<std::size_t>(std::ceil(delay_s / options_.period_s)) + 1;
  const std::size_t n = std::min({back, written_count_, kHistory});
  double smallest = written_[(written_count_ - 1) % kHistory];
  double largest = smallest;
  for (std::size_t i = 1; i < n; ++i) {
    const double w = written_[(written_count_ - 1 - i) % kHistory];
    smallest = std::min(smallest, w);
    largest = std::max(largest, w);
  }
  return {smallest, largest};
}

// (A2) for one state: the override at which k̂·(E + G·f_t·o) = L_ref; 0 when even a feed hold
// would not bring it down, max_override when the feed does not move the load.
double FeedController::required_override(const VirtualLoad& state) const noexcept {
  const double sensitivity = state.gain_per_m * state.feed_per_tooth_m;  // G·f_t
  const double edge = state.load - sensitivity;                          // E
  // L_ref / k̂, at a corner with the margin for the load's transient there.
  const double target = reference_ / ratio_ / (state.corner ? 1.0 + options_.corner_margin : 1.0);
  if (sensitivity <= kMinFeedSensitivity * reference_) {
    return edge > target ? 0.0 : limits_.max_override;
  }
  return std::max((target - edge) / sensitivity, 0.0);
}

ControlOutput FeedController::step(const ControlInput& input) noexcept {
  ControlOutput out;
  out.steps = ++steps_;
  out.reference = reference_;
  if (!active_ || input.upcoming.empty()) {
    out.mode = ControlMode::kInactive;
    out.override = 1.0;
    remember_written(out.override);
    return out;
  }
  const VirtualLoad& now = input.upcoming.front();
  const double floor = options_.load_floor_fraction * reference_;
  // T of this step: the time since the previous step, at least the nominal period (a caller that
  // steps late must look further ahead, and the next write comes as late).
  double period = options_.period_s;
  if (has_last_t_ && std::isfinite(input.t_s) && input.t_s > last_t_s_) {
    period =
        std::clamp(input.t_s - last_t_s_, options_.period_s, kMaxStepPeriods * options_.period_s);
  }
  if (std::isfinite(input.t_s)) {
    last_t_s_ = input.t_s;
    has_last_t_ = true;
  }

  // Operator's panel: effective = written · panel.
  // The read-back may show any override written within the response delay: the panel counts
  // as turned down (up) only if it is below (above) 1 for every one of them.
  double panel = 1.0;
  const auto [written_low, written_high] = written_range(options_.response_delay_s);
  if (input.effective_override >= 0.0 && written_low >= kMinOverrideForPanel) {
    const double panel_high = input.effective_override / written_low;
    const double panel_low = input.effective_override / written_high;
    if (panel_high < 1.0 - options_.yield_tolerance) {
      panel = std::max(panel_high, 0.0);
    } else if (panel_low > 1.0 + kPanelUpTolerance) {
      panel = std::min(panel_low, 1.5);
    }
  }
  out.panel = panel;
  const bool yield = panel < 1.0 - options_.yield_tolerance;

  // Engagement episode from the virtual model (nominal time of its first engaged state).
  if (now.engaged) {
    if (engaged_since_nominal_s_ < 0.0) engaged_since_nominal_s_ = now.t_nominal_s;
  } else {
    engaged_since_nominal_s_ = -1.0;
  }
  const bool in_entry =
      now.engaged && now.t_nominal_s - engaged_since_nominal_s_ < limits_.entry_time_s;

  // Instantaneous measured/virtual ratio at the measured state and the override it asks for.
  double instant_ratio = -1.0;
  double measured_required = -1.0;  // override that would bring the measured load to L_ref
  const bool measured_in_cut =
      input.has_measurement && std::isfinite(input.measured_load) && input.measured_load > floor;
  if (options_.strategy == ControlStrategy::kFeedforwardFeedback) {
    const VirtualLoad& m = input.measured_state;
    const double o_m = std::max(input.measured_feed_ratio, 0.0);
    const double sensitivity = m.gain_per_m * m.feed_per_tooth_m;
    const double predicted = (m.load - sensitivity) + sensitivity * o_m;  // L̂(o_m), (A1)
    if (measured_in_cut && m.engaged && predicted > floor) {
      instant_ratio = input.measured_load / predicted;
      if (sensitivity > kMinFeedSensitivity * reference_) {
        measured_required =
            std::max((reference_ / instant_ratio - (m.load - sensitivity)) / sensitivity, 0.0);
      }
      // (A3): only where the virtual load is steady and past the entry.
      const bool measured_past_entry =
          engaged_since_nominal_s_ >= 0.0 &&
          m.t_nominal_s - engaged_since_nominal_s_ >= limits_.entry_time_s;
      const bool steady =
          now.engaged && !in_entry && measured_past_entry &&
          std::abs(m.load - now.load) <= options_.steady_fraction * std::max(now.load, floor);
      if (steady) {
        const double gain = std::min(period / options_.ratio_time_constant_s, 1.0);
        ratio_ += gain * (instant_ratio - ratio_);
        ratio_ = std::clamp(ratio_, options_.ratio_min, options_.ratio_max);
      }
    }
  } else if (measured_in_cut) {
    const double o_m = std::max(input.measured_feed_ratio, 0.0);
    measured_required = o_m * reference_ / input.measured_load;  // load ∝ override
  }
  out.ratio = ratio_;

  // Desired effective override (before the panel).
  double desired = 1.0;
  ControlMode mode = ControlMode::kControl;
  if (options_.strategy == ControlStrategy::kFeedforwardFeedback) {
    // (A2): the most demanding state within the response horizon.
    // At the fastest rate the cutter may move before the next write: the override in effect, or
    // the largest rise allowed this step.
    const double rate = std::min(
        std::max(last_output_ * panel, last_desired_ + options_.max_rise_per_s * period), 1.5);
    const double horizon = horizon_s(rate, period);
    bool any_engaged = false;
    double feedforward = limits_.max_override;
    for (const VirtualLoad& s : input.upcoming) {
      if (s.t_nominal_s - now.t_nominal_s > horizon) break;
      if (!s.engaged) continue;
      any_engaged = true;
      feedforward = std::min(feedforward, required_override(s));
    }
    out.feedforward_override = feedforward;
    const double clamped = std::clamp(feedforward, limits_.min_override, limits_.max_override);
    out.clamped_min = feedforward < limits_.min_override;
    out.clamped_max = feedforward > limits_.max_override;
    if (!now.engaged && !any_engaged) {
      mode = ControlMode::kAir;
      desired = limits_.air_override;
      out.clamped_min = out.clamped_max = false;
    } else if (!now.engaged) {
      mode = ControlMode::kApproach;
      desired = std::min(limits_.entry_override, clamped);
    } else if (in_entry) {
      mode = ControlMode::kEntry;
      desired = std::min(limits_.entry_override, clamped);
    } else {
      desired = clamped;
    }
  } else {
    // Feedback only: no virtual model, so no air/approach knowledge: without load it holds the
    // entry override (it cannot tell air from the material ahead).
    if (!measured_in_cut) {
      mode = ControlMode::kEntry;
      integrator_ = limits_.entry_override;
      last_desired_ = limits_.entry_override;
      desired = integrator_;
    } else {
      const double gain = std::min(period / options_.feedback_time_constant_s, 1.0);
      integrator_ += gain * (measured_required - integrator_);
      out.clamped_min = integrator_ < limits_.min_override;
      out.clamped_max = integrator_ > limits_.max_override;
      integrator_ = std::clamp(integrator_, limits_.min_override, limits_.max_override);
      desired = integrator_;
    }
    out.feedforward_override = integrator_;
  }

  // Rises are rate-limited in material (decreases are not): the ratio estimate needs a few
  // measurements after an entry or a step down before the feedforward is trusted upwards.
  if (mode == ControlMode::kControl || mode == ControlMode::kEntry) {
    desired = std::min(
        desired, std::max(last_desired_, limits_.min_override) + options_.max_rise_per_s * period);
  }
  last_desired_ = desired;

  // Overload below the minimum override and the fixed stop floor (measurement based). The
  // episode ends only when a measurement needs clearly more than the minimum (hysteresis), not
  // when a step has no measurement.
  const bool cutting_mode = mode == ControlMode::kControl || mode == ControlMode::kEntry;
  const bool overload =
      cutting_mode && measured_required >= 0.0 && measured_required < limits_.min_override;
  const bool overload_over =
      !cutting_mode || (measured_required >= 0.0 &&
                        measured_required >= limits_.min_override * (1.0 + kOverloadHysteresis));
  if (overload) {
    if (overload_since_s_ < 0.0) overload_since_s_ = input.t_s;
    const bool lasting = input.t_s - overload_since_s_ >= limits_.overload_delay_s;
    if (lasting && !overload_reported_) {
      overload_reported_ = true;
      out.reaction = limits_.overload_reaction;
    }
    if (lasting) mode = ControlMode::kOverload;
    stop_floor_count_ = measured_required < limits_.stop_floor_override ? stop_floor_count_ + 1 : 0;
    if (stop_floor_count_ >= options_.stop_floor_confirmations && !stop_reported_) {
      stop_reported_ = true;
      out.reaction = Reaction::kNcStop;
      out.stop_floor = true;
      mode = ControlMode::kOverload;
    }
  } else {
    stop_floor_count_ = 0;
  }
  if (!overload && overload_over) {
    overload_since_s_ = -1.0;
    overload_reported_ = false;
    stop_reported_ = false;
  }

  // The panel: never push above it when turned down; divide by it when turned up.
  double written = desired;
  if (yield) {
    written = std::min(desired / std::max(panel, kMinOverrideForPanel), 1.0);
    if (mode != ControlMode::kOverload) mode = ControlMode::kOperatorYield;
  } else if (panel > 1.0 + kPanelUpTolerance) {
    written = desired / panel;
  }
  written = std::clamp(written, 0.0, 1.5);
  out.mode = mode;
  out.override = written;
  {
    const double o = written * panel;
    const double sensitivity = now.gain_per_m * now.feed_per_tooth_m;
    out.predicted_load = now.engaged ? ratio_ * ((now.load - sensitivity) + sensitivity * o) : 0.0;
  }
  remember_written(written);
  return out;
}

}  // namespace drivecal::afc
