#include "drivecal/detect/wear_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "drivecal/core/error.hpp"
#include "options_check.hpp"

namespace drivecal::detect {
namespace {
constexpr const char* kWhere = "wear";
// Determinant of the weighted line fit below which the slope is not defined yet.
constexpr double kMinLineDeterminant = 1e-12;
}  // namespace

double ToolWearState::tracked() const noexcept {
  if (first_cut_done && first_cut_ratio > 0.0) return ratio_ewma / first_cut_ratio;
  return ratio_ewma;
}

double ToolWearState::time_to_limit_s() const noexcept {
  const double scale = first_cut_done && first_cut_ratio > 0.0 ? 1.0 / first_cut_ratio : 1.0;
  const double slope = slope_per_s * scale;
  if (slope <= 0.0) return -1.0;
  return std::max(0.0, (limit_ratio - tracked()) / slope);
}

void WearTrackerOptions::validate() const {
  periods.validate("wear.periods");
  idle_torque.validate("wear.idle_torque");
  detail::require_range(torque_weight, 0.0, 1e6, kWhere, "torque_weight", "torque weight");
  detail::require_range(resultant_weight, 0.0, 1e6, kWhere, "resultant_weight", "resultant weight");
  if (!(use_torque && torque_weight > 0.0) && !(use_resultant && resultant_weight > 0.0)) {
    throw InputError("no channel is enabled with a positive weight", "wear.use_torque",
                     "enable use_torque or use_resultant with a weight > 0");
  }
  detail::require_above(torque_floor_Nm, 0.0, 1e6, kWhere, "torque_floor_Nm", "torque floor");
  detail::require_above(resultant_floor_N, 0.0, 1e8, kWhere, "resultant_floor_N",
                        "resultant floor");
  detail::require_above(max_virtual_change, 0.0, 10.0, kWhere, "max_virtual_change",
                        "largest virtual load change");
  detail::require_range(guard_periods, 0, 4, kWhere, "guard_periods", "guard periods");
  detail::require_range(min_spindle_speed_rad_per_s, 0.0, 1e5, kWhere,
                        "min_spindle_speed_rad_per_s", "minimum spindle speed");
  detail::require_above(min_valid_fraction, 0.0, 1.0, kWhere, "min_valid_fraction",
                        "valid sample fraction");
  detail::require_above(default_limit_ratio, 0.0, 100.0, kWhere, "default_limit_ratio",
                        "wear limit ratio");
  for (std::size_t i = 0; i < limits.size(); ++i) {
    const std::string field = "limits[" + std::to_string(i) + "].limit_ratio";
    detail::require_above(limits[i].limit_ratio, 0.0, 100.0, kWhere, field.c_str(),
                          "wear limit ratio");
    for (std::size_t j = 0; j < i; ++j) {
      if (limits[j].tool == limits[i].tool) {
        throw InputError("tool " + std::to_string(limits[i].tool) + " is listed twice",
                         std::string(kWhere) + ".limits[" + std::to_string(i) + "].tool",
                         "give each tool one wear limit");
      }
    }
  }
  detail::require_above(ratio_time_constant_s, 0.0, 1e6, kWhere, "ratio_time_constant_s",
                        "ratio time constant (s)");
  detail::require_above(slope_time_constant_s, 0.0, 1e6, kWhere, "slope_time_constant_s",
                        "slope time constant (s)");
  detail::require_range(min_cut_time_s, 0.0, 1e6, kWhere, "min_cut_time_s",
                        "minimum cutting time (s)");
  detail::require_range(min_ratio, 0.0, 10.0, kWhere, "min_ratio", "smallest ratio counted");
  detail::require_above(first_cut_s, 0.0, 1e6, kWhere, "first_cut_s", "first cut time (s)");
  detail::require_range(max_tools, 1, 100000, kWhere, "max_tools", "tool capacity");
}

WearTracker::WearTracker(const WearTrackerOptions& options)
    : options_((options.validate(), options)),
      acc_(options.periods),
      idle_(options.idle_torque),
      tools_(static_cast<std::size_t>(options.max_tools)) {}

void WearTracker::reset() noexcept {
  acc_.reset();
  idle_.reset();
  tool_count_ = 0;
  current_tool_ = 0;
  current_flutes_ = 0;
  have_last_t_ = false;
  out_ = WearOutput{};
}

double WearTracker::limit_for(int tool) const noexcept {
  for (const ToolWearLimit& l : options_.limits) {
    if (l.tool == tool) return l.limit_ratio;
  }
  return options_.default_limit_ratio;
}

const ToolWearState* WearTracker::tool_state(int tool) const noexcept {
  for (int i = 0; i < tool_count_; ++i) {
    if (tools_[static_cast<std::size_t>(i)].tool == tool)
      return &tools_[static_cast<std::size_t>(i)];
  }
  return nullptr;
}

ToolWearState* WearTracker::find_or_add(int tool) noexcept {
  for (int i = 0; i < tool_count_; ++i) {
    if (tools_[static_cast<std::size_t>(i)].tool == tool)
      return &tools_[static_cast<std::size_t>(i)];
  }
  if (tool_count_ >= static_cast<int>(tools_.size())) return nullptr;
  ToolWearState& t = tools_[static_cast<std::size_t>(tool_count_++)];
  t = ToolWearState{};
  t.tool = tool;
  t.limit_ratio = limit_for(tool);
  return &t;
}

const WearOutput& WearTracker::push(const DetectorSample& s) noexcept {
  out_.has_event = false;
  out_.updated = false;
  if (s.tool != current_tool_ || s.flutes != current_flutes_) {
    acc_.reset();
    idle_.reset();
    current_tool_ = s.tool;
    current_flutes_ = s.flutes;
  }
  ToolWearState* state = find_or_add(s.tool);
  out_.tool = state;
  if (state == nullptr) {
    ++out_.tools_dropped;
    return out_;
  }
  double dt = 0.0;
  if (have_last_t_) dt = std::clamp(s.t_s - last_t_s_, 0.0, options_.periods.max_gap_s);
  have_last_t_ = true;
  last_t_s_ = s.t_s;
  const double idle = options_.use_torque ? idle_.update(s, dt) : 0.0;
  if (acc_.push(s, idle)) evaluate(s, *state);
  return out_;
}

void WearTracker::evaluate(const DetectorSample& s, ToolWearState& t) noexcept {
  const int n = acc_.flutes();
  const int need = n + options_.guard_periods;
  if (acc_.available() < need) return;
  for (int i = 0; i < need; ++i) {
    const ToothPeriod& p = acc_.period(i);
    if (!p.all_located || !p.all_engaged || p.any_held || p.samples == 0 ||
        p.min_speed_rad_per_s < options_.min_spindle_speed_rad_per_s) {
      return;
    }
  }
  double q = 0.0, wsum = 0.0;
  bool used[2] = {false, false};
  for (int c = 0; c < 2; ++c) {
    const bool enabled = c == 0 ? (options_.use_torque && options_.torque_weight > 0.0)
                                : (options_.use_resultant && options_.resultant_weight > 0.0);
    if (!enabled) continue;
    bool valid = true;
    double vsum = 0.0, msum = 0.0, vmin = 0.0, vmax = 0.0;
    for (int i = 0; i < need; ++i) {
      const ToothPeriod& p = acc_.period(i);
      const int cs = c == 0 ? p.torque_samples : p.resultant_samples;
      if (i < n && cs < options_.min_valid_fraction * p.samples) valid = false;
      const double lo = c == 0 ? p.virtual_torque_min_Nm : p.virtual_resultant_min_N;
      const double hi = c == 0 ? p.virtual_torque_max_Nm : p.virtual_resultant_max_N;
      vmin = i == 0 ? lo : std::min(vmin, lo);
      vmax = i == 0 ? hi : std::max(vmax, hi);
      if (i < n) {
        vsum += c == 0 ? p.virtual_torque_Nm : p.virtual_resultant_N;
        msum += c == 0 ? p.measured_torque_Nm : p.measured_resultant_N;
      }
    }
    const double expected = vsum / n;
    const double floor = c == 0 ? options_.torque_floor_Nm : options_.resultant_floor_N;
    if (!valid || expected < floor) continue;
    if (vmax - vmin > options_.max_virtual_change * expected) return;  // not steady
    const double w = c == 0 ? options_.torque_weight : options_.resultant_weight;
    q += w * (msum / n) / expected;
    wsum += w;
    used[c] = true;
  }
  if (wsum <= 0.0) return;
  q /= wsum;
  if (q < options_.min_ratio) return;
  // One judged window per tooth period: it advances the cutting time by that period.
  const ToothPeriod& p0 = acc_.period(0);
  const ToothPeriod& p1 = acc_.period(1 < acc_.available() ? 1 : 0);
  double dt = p0.t_end_s - p1.t_end_s;
  if (!(dt > 0.0)) dt = p0.t_end_s - p0.t_start_s;
  if (!(dt > 0.0)) return;
  t.cut_time_s += dt;
  ++t.revolutions;
  t.ratio = q;
  if (t.revolutions == 1) {
    t.ratio_ewma = q;
  } else {
    t.ratio_ewma += (1.0 - std::exp(-dt / options_.ratio_time_constant_s)) * (q - t.ratio_ewma);
  }
  // Exponentially weighted line q ≈ a + b t_c.
  const double lambda = std::exp(-dt / options_.slope_time_constant_s);
  const double tc = t.cut_time_s;
  t.sw = lambda * t.sw + dt;
  t.st = lambda * t.st + dt * tc;
  t.sq = lambda * t.sq + dt * q;
  t.stt = lambda * t.stt + dt * tc * tc;
  t.stq = lambda * t.stq + dt * tc * q;
  const double det = t.sw * t.stt - t.st * t.st;
  if (det > kMinLineDeterminant * std::max(1.0, t.sw * t.stt)) {
    t.slope_per_s = (t.sw * t.stq - t.st * t.sq) / det;
  }
  if (options_.relative_to_first_cut && !t.first_cut_done) {
    t.first_sum += q * dt;
    t.first_time += dt;
    if (t.first_time >= options_.first_cut_s) {
      t.first_cut_ratio = t.first_sum / t.first_time;
      t.first_cut_done = true;
    }
  }
  out_.updated = true;
  if (t.limit_reached || t.cut_time_s < options_.min_cut_time_s) return;
  if (options_.relative_to_first_cut && !t.first_cut_done) return;
  const double tracked = t.tracked();
  if (tracked >= t.limit_ratio) {
    t.limit_reached = true;
    DetectionEvent& e = out_.event;
    e.type = EventType::kWearLimit;
    e.channel = used[0] && used[1] ? Channel::kCombined
                                   : (used[0] ? Channel::kTorque : Channel::kResultant);
    e.t_s = s.t_s;
    e.block_number = s.block_number;
    e.position_m = s.position_m;
    e.tool = s.tool;
    e.tooth = -1;
    e.value = tracked;
    e.threshold = t.limit_ratio;
    e.measured = q;
    e.expected = 1.0;
    out_.has_event = true;
  }
}

}  // namespace drivecal::detect
