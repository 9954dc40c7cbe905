#include "drivecal/detect/baseline_detector.hpp"

#include <algorithm>
#include <cmath>

#include "drivecal/core/error.hpp"
#include "options_check.hpp"

namespace drivecal::detect {
namespace {
constexpr const char* kWhere = "baseline";
int type_index(EventType t) noexcept { return static_cast<int>(t); }
}  // namespace

void BaselineDetectorOptions::validate() const {
  periods.validate("baseline.periods");
  detail::require_range(torque_weight, 0.0, 1e6, kWhere, "torque_weight", "torque weight");
  detail::require_range(resultant_weight, 0.0, 1e6, kWhere, "resultant_weight", "resultant weight");
  if (!(use_torque && torque_weight > 0.0) && !(use_resultant && resultant_weight > 0.0)) {
    throw InputError("no channel is enabled with a positive weight", "baseline.use_torque",
                     "enable use_torque or use_resultant with a weight > 0");
  }
  detail::require_above(min_torque_Nm, 0.0, 1e6, kWhere, "min_torque_Nm", "in-material torque");
  detail::require_above(min_resultant_N, 0.0, 1e8, kWhere, "min_resultant_N",
                        "in-material resultant");
  detail::require_range(min_spindle_speed_rad_per_s, 0.0, 1e5, kWhere,
                        "min_spindle_speed_rad_per_s", "minimum spindle speed");
  detail::require_above(min_valid_fraction, 0.0, 1.0, kWhere, "min_valid_fraction",
                        "valid sample fraction");
  detail::require_above(breakage_range_threshold, 0.0, 10.0, kWhere, "breakage_range_threshold",
                        "breakage range threshold");
  detail::require_above(breakage_deficit_threshold, 0.0, 10.0, kWhere, "breakage_deficit_threshold",
                        "breakage deficit threshold");
  detail::require_above(breakage_excess_threshold, 0.0, 10.0, kWhere, "breakage_excess_threshold",
                        "breakage excess threshold");
  detail::require_above(tip_loss_threshold, 0.0, 10.0, kWhere, "tip_loss_threshold",
                        "tip loss threshold");
  if (max_torque_Nm) {
    detail::require_above(*max_torque_Nm, 0.0, 1e6, kWhere, "max_torque_Nm", "torque limit");
  }
  if (max_resultant_N) {
    detail::require_above(*max_resultant_N, 0.0, 1e8, kWhere, "max_resultant_N", "resultant limit");
  }
  detail::require_range(overload_windows, 1, 1000, kWhere, "overload_windows", "overload windows");
}

BaselineDetector::BaselineDetector(const BaselineDetectorOptions& options)
    : options_((options.validate(), options)), acc_(options.periods) {}

void BaselineDetector::rearm() noexcept {
  for (bool& l : latched_) l = false;
  overload_run_ = 0;
}

void BaselineDetector::reset() noexcept {
  acc_.reset();
  rearm();
  const std::int64_t windows = out_.windows, judged = out_.judged_windows, events = out_.events;
  out_ = DetectorOutput{};
  out_.windows = windows;
  out_.judged_windows = judged;
  out_.events = events;
}

const DetectorOutput& BaselineDetector::push(const DetectorSample& s) noexcept {
  out_.has_event = false;
  out_.window_complete = false;
  if (s.tool != tool_ || s.flutes != flutes_) {
    reset();
    tool_ = s.tool;
    flutes_ = s.flutes;
  }
  if (acc_.push(s, 0.0)) evaluate(s);
  return out_;
}

void BaselineDetector::raise(EventType type, Channel channel, const DetectorSample& s, int tooth,
                             double value, double threshold) noexcept {
  DetectionEvent& e = out_.event;
  e.type = type;
  e.channel = channel;
  e.t_s = s.t_s;
  e.block_number = s.block_number;
  e.position_m = s.position_m;
  e.tool = s.tool;
  e.tooth = tooth;
  e.value = value;
  e.threshold = threshold;
  const bool torque = channel != Channel::kResultant && out_.virtual_torque_Nm > 0.0;
  e.measured = torque ? out_.measured_torque_Nm : out_.measured_resultant_N;
  e.expected = torque ? out_.virtual_torque_Nm : out_.virtual_resultant_N;
  out_.has_event = true;
  ++out_.events;
  latched_[type_index(type)] = true;
  if (type == EventType::kTipLoss) {
    latched_[type_index(EventType::kToothBreakage)] = true;
    latched_[type_index(EventType::kOverload)] = true;
  }
}

void BaselineDetector::evaluate(const DetectorSample& s) noexcept {
  ++out_.windows;
  out_.window_complete = true;
  out_.judged = false;
  const int n = acc_.flutes();
  const int recent = std::max(n, 2);  // the periods judged (the last revolution)
  const int need = recent + n;        // and the reference revolution before them
  if (acc_.available() < need) {
    out_.skip = SkipReason::kWarmup;
    return;
  }
  double min_speed = acc_.period(0).min_speed_rad_per_s;
  for (int i = 0; i < need; ++i) {
    min_speed = std::min(min_speed, acc_.period(i).min_speed_rad_per_s);
  }
  auto load = [&](int c, int i) {
    const ToothPeriod& p = acc_.period(i);
    return c == 0 ? p.measured_torque_Nm : p.measured_resultant_N;
  };
  auto valid_at = [&](int c, int i) {
    const ToothPeriod& p = acc_.period(i);
    const int cs = c == 0 ? p.torque_samples : p.resultant_samples;
    return p.samples > 0 && cs >= options_.min_valid_fraction * p.samples;
  };
  struct Ch {
    bool enabled = false, valid = false, cutting = false;
    double reference = 0.0, last_rev = 0.0, weight = 0.0;
  };
  Ch ch[2];
  for (int c = 0; c < 2; ++c) {
    Ch& k = ch[c];
    k.enabled = c == 0 ? (options_.use_torque && options_.torque_weight > 0.0)
                       : (options_.use_resultant && options_.resultant_weight > 0.0);
    if (!k.enabled) continue;
    k.valid = true;
    double ref = 0.0, last = 0.0;
    for (int i = 0; i < need; ++i) {
      k.valid = k.valid && valid_at(c, i);
      if (i >= recent) ref += load(c, i);
      if (i < n) last += load(c, i);
    }
    k.reference = ref / n;
    k.last_rev = last / n;
    k.cutting = k.reference >= (c == 0 ? options_.min_torque_Nm : options_.min_resultant_N);
    k.weight = c == 0 ? options_.torque_weight : options_.resultant_weight;
  }
  out_.measured_torque_Nm = ch[0].last_rev;
  out_.virtual_torque_Nm = ch[0].reference;
  out_.measured_resultant_N = ch[1].last_rev;
  out_.virtual_resultant_N = ch[1].reference;
  // Overload from fixed limits.
  bool over = false;
  if (ch[0].valid && options_.max_torque_Nm && ch[0].last_rev > *options_.max_torque_Nm) {
    over = true;
  }
  if (ch[1].valid && options_.max_resultant_N && ch[1].last_rev > *options_.max_resultant_N) {
    over = true;
  }
  overload_run_ = over ? overload_run_ + 1 : 0;
  if (!ch[0].valid && !ch[1].valid) {
    out_.skip = SkipReason::kNoSignal;
    return;
  }
  if (min_speed < options_.min_spindle_speed_rad_per_s) {
    out_.skip = SkipReason::kSpindleSlow;
    return;
  }
  if (!latched_[type_index(EventType::kOverload)] && overload_run_ >= options_.overload_windows) {
    const bool torque = ch[0].valid && options_.max_torque_Nm.has_value();
    raise(EventType::kOverload, torque ? Channel::kTorque : Channel::kResultant, s, -1,
          torque ? ch[0].last_rev : ch[1].last_rev,
          torque ? *options_.max_torque_Nm : options_.max_resultant_N.value_or(0.0));
    return;
  }
  const bool use[2] = {ch[0].valid && ch[0].cutting, ch[1].valid && ch[1].cutting};
  if (!use[0] && !use[1]) {
    out_.skip = SkipReason::kBelowFloor;  // not in material by the fixed level
    return;
  }
  const Channel channel =
      use[0] && use[1] ? Channel::kCombined : (use[0] ? Channel::kTorque : Channel::kResultant);
  double wsum = 0.0;
  for (int c = 0; c < 2; ++c) {
    if (use[c]) wsum += ch[c].weight;
  }
  // (B2): residual of period i against the reference revolution's mean.
  auto residual = [&](int i) {
    double x = 0.0;
    for (int c = 0; c < 2; ++c) {
      if (use[c]) x += ch[c].weight * (load(c, i) - ch[c].reference) / ch[c].reference;
    }
    return x / wsum;
  };
  double r[2] = {residual(0), residual(1)};
  ++out_.judged_windows;
  out_.judged = true;
  out_.skip = SkipReason::kNone;
  out_.period_residual = r[0];
  {
    double wr = 0.0;
    for (int c = 0; c < 2; ++c) {
      if (use[c]) wr += ch[c].weight * (ch[c].last_rev - ch[c].reference) / ch[c].reference;
    }
    out_.revolution_residual = wr / wsum;
  }
  const double th_tip = options_.tip_loss_threshold;
  if (!latched_[type_index(EventType::kTipLoss)] && r[0] < -th_tip &&
      r[1] < -options_.breakage_deficit_threshold) {
    raise(EventType::kTipLoss, channel, s, -1, 0.5 * (r[0] + r[1]), -th_tip);
    return;
  }
  // (B3): each tooth period against the same tooth one and two revolutions earlier.
  for (int back = 1; back <= 2 && n >= 2; ++back) {
    if (latched_[type_index(EventType::kToothBreakage)]) break;
    if (acc_.available() < (back + 1) * n) break;
    bool ok = true;
    for (int c = 0; c < 2; ++c) {
      for (int i = 0; use[c] && i < (back + 1) * n; ++i) ok = ok && valid_at(c, i);
    }
    if (!ok) break;
    double d[kMaxFlutes] = {};
    for (int i = 0; i < n; ++i) {
      double x = 0.0;
      for (int c = 0; c < 2; ++c) {
        if (use[c]) x += ch[c].weight * (load(c, i) - load(c, i + back * n)) / ch[c].reference;
      }
      d[i] = x / wsum;
    }
    int lowest = 0;
    double d_max = d[0];
    for (int i = 1; i < n; ++i) {
      if (d[i] < d[lowest]) lowest = i;
      d_max = std::max(d_max, d[i]);
    }
    if (d_max - d[lowest] > options_.breakage_range_threshold &&
        d[lowest] < -options_.breakage_deficit_threshold &&
        (r[0] > -th_tip || d_max > options_.breakage_excess_threshold)) {
      raise(EventType::kToothBreakage, channel, s, acc_.period(lowest).tooth, d_max - d[lowest],
            options_.breakage_range_threshold);
      return;
    }
  }
  if (latched_[type_index(EventType::kTipLoss)]) out_.skip = SkipReason::kLatched;
}

}  // namespace drivecal::detect
