#include "drivecal/detect/breakage_detector.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "drivecal/core/error.hpp"
#include "options_check.hpp"

namespace drivecal::detect {
namespace {
constexpr const char* kWhere = "breakage";

int type_index(EventType t) noexcept { return static_cast<int>(t); }
}  // namespace

const char* to_string(SkipReason reason) noexcept {
  switch (reason) {
    case SkipReason::kNone:
      return "none";
    case SkipReason::kWarmup:
      return "warmup";
    case SkipReason::kNoSignal:
      return "no_signal";
    case SkipReason::kNotLocated:
      return "not_located";
    case SkipReason::kAir:
      return "air";
    case SkipReason::kVirtualChanging:
      return "virtual_changing";
    case SkipReason::kBelowFloor:
      return "below_floor";
    case SkipReason::kSpindleSlow:
      return "spindle_slow";
    case SkipReason::kLatched:
      return "latched";
    case SkipReason::kHeld:
      return "held";
  }
  return "unknown";
}

void BreakageDetectorOptions::validate() const {
  periods.validate("breakage.periods");
  idle_torque.validate("breakage.idle_torque");
  detail::require_range(torque_weight, 0.0, 1e6, kWhere, "torque_weight", "torque weight");
  detail::require_range(resultant_weight, 0.0, 1e6, kWhere, "resultant_weight", "resultant weight");
  if (!(use_torque && torque_weight > 0.0) && !(use_resultant && resultant_weight > 0.0)) {
    throw InputError("no channel is enabled with a positive weight", "breakage.use_torque",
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
  detail::require_above(breakage_range_threshold, 0.0, 10.0, kWhere, "breakage_range_threshold",
                        "breakage range threshold");
  detail::require_above(breakage_deficit_threshold, 0.0, 10.0, kWhere, "breakage_deficit_threshold",
                        "breakage deficit threshold");
  detail::require_above(breakage_excess_threshold, 0.0, 10.0, kWhere, "breakage_excess_threshold",
                        "breakage excess threshold");
  detail::require_above(tip_loss_threshold, 0.0, 10.0, kWhere, "tip_loss_threshold",
                        "tip loss threshold");
  detail::require_above(overload_threshold, 0.0, 100.0, kWhere, "overload_threshold",
                        "overload threshold");
  detail::require_range(overload_windows, 1, 1000, kWhere, "overload_windows", "overload windows");
  detail::require_range(reference_max_age_s, 0.0, 3600.0, kWhere, "reference_max_age_s",
                        "reference pattern age");
}

BreakageDetector::BreakageDetector(const BreakageDetectorOptions& options)
    : options_((options.validate(), options)), acc_(options.periods), idle_(options.idle_torque) {}

void BreakageDetector::rearm() noexcept {
  for (bool& l : latched_) l = false;
  overload_run_ = 0;
  reference_valid_ = false;  // the acknowledged state is the new normal
}

void BreakageDetector::reset() noexcept {
  acc_.reset();
  idle_.reset();
  rearm();
  have_last_t_ = false;
  const std::int64_t windows = out_.windows, judged = out_.judged_windows, events = out_.events;
  out_ = DetectorOutput{};
  out_.windows = windows;
  out_.judged_windows = judged;
  out_.events = events;
}

const DetectorOutput& BreakageDetector::push(const DetectorSample& s) noexcept {
  out_.has_event = false;
  out_.window_complete = false;
  if (s.tool != tool_ || s.flutes != flutes_) {
    reset();
    tool_ = s.tool;
    flutes_ = s.flutes;
  }
  double dt = 0.0;
  if (have_last_t_) dt = std::clamp(s.t_s - last_t_s_, 0.0, options_.periods.max_gap_s);
  have_last_t_ = true;
  last_t_s_ = s.t_s;
  const double idle = options_.use_torque ? idle_.update(s, dt) : 0.0;
  out_.idle_torque_Nm = idle;
  if (acc_.push(s, idle)) evaluate(s);
  return out_;
}

void BreakageDetector::raise(EventType type, Channel channel, const DetectorSample& s, int tooth,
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
  const bool torque = channel != Channel::kResultant;
  e.measured = torque ? out_.measured_torque_Nm : out_.measured_resultant_N;
  e.expected = torque ? out_.virtual_torque_Nm : out_.virtual_resultant_N;
  if (channel == Channel::kCombined && out_.virtual_torque_Nm <= 0.0) {
    e.measured = out_.measured_resultant_N;
    e.expected = out_.virtual_resultant_N;
  }
  out_.has_event = true;
  ++out_.events;
  latched_[type_index(type)] = true;
  if (type == EventType::kTipLoss) {  // nothing cuts any more: nothing else to report
    latched_[type_index(EventType::kToothBreakage)] = true;
    latched_[type_index(EventType::kOverload)] = true;
  }
}

bool BreakageDetector::previous_revolution_steady(int n, int back, const bool judged[2],
                                                  double torque_scale,
                                                  double resultant_scale) const noexcept {
  const int need = (back + 1) * n + options_.guard_periods;
  if (acc_.available() < need) return false;
  double lo[2] = {0.0, 0.0}, hi[2] = {0.0, 0.0};
  for (int i = 0; i < need; ++i) {
    const ToothPeriod& p = acc_.period(i);
    if (!p.all_located || !p.all_engaged || p.any_held || p.samples == 0 ||
        p.min_speed_rad_per_s < options_.min_spindle_speed_rad_per_s) {
      return false;
    }
    if (i < (back + 1) * n) {
      if (judged[0] && p.torque_samples < options_.min_valid_fraction * p.samples) return false;
      if (judged[1] && p.resultant_samples < options_.min_valid_fraction * p.samples) return false;
    }
    const double tl = p.virtual_torque_min_Nm, th = p.virtual_torque_max_Nm;
    const double rl = p.virtual_resultant_min_N, rh = p.virtual_resultant_max_N;
    lo[0] = i == 0 ? tl : std::min(lo[0], tl);
    hi[0] = i == 0 ? th : std::max(hi[0], th);
    lo[1] = i == 0 ? rl : std::min(lo[1], rl);
    hi[1] = i == 0 ? rh : std::max(hi[1], rh);
  }
  if (judged[0] && hi[0] - lo[0] > options_.max_virtual_change * torque_scale) return false;
  if (judged[1] && hi[1] - lo[1] > options_.max_virtual_change * resultant_scale) return false;
  return true;
}

void BreakageDetector::evaluate(const DetectorSample& s) noexcept {
  ++out_.windows;
  out_.window_complete = true;
  out_.judged = false;
  const int n = acc_.flutes();
  const int window = std::max(n, 2);
  const int need = window + options_.guard_periods;
  if (acc_.available() < need) {
    out_.skip = SkipReason::kWarmup;
    return;
  }
  // The virtual model decides whether this revolution can be judged.
  bool located = true, engaged = true, held = false;
  double min_speed = acc_.period(0).min_speed_rad_per_s;
  for (int i = 0; i < need; ++i) {
    const ToothPeriod& p = acc_.period(i);
    located = located && p.all_located && p.samples > 0;
    engaged = engaged && p.all_engaged;
    held = held || p.any_held;
    min_speed = std::min(min_speed, p.min_speed_rad_per_s);
  }
  // Per channel: valid samples, revolution means, scale (D2), change of the virtual load.
  struct Ch {
    bool valid = false, above_floor = false, steady = false;
    double scale = 0.0, weight = 0.0, measured = 0.0, expected = 0.0;
  };
  Ch ch[2];
  for (int c = 0; c < 2; ++c) {
    const bool enabled = c == 0 ? (options_.use_torque && options_.torque_weight > 0.0)
                                : (options_.use_resultant && options_.resultant_weight > 0.0);
    if (!enabled) continue;
    bool valid = true;
    double vsum = 0.0, msum = 0.0, vmin = 0.0, vmax = 0.0;
    int count = 0;
    for (int i = 0; i < need; ++i) {
      const ToothPeriod& p = acc_.period(i);
      const int cs = c == 0 ? p.torque_samples : p.resultant_samples;
      if (i < window && (p.samples == 0 || cs < options_.min_valid_fraction * p.samples)) {
        valid = false;
      }
      const double lo = c == 0 ? p.virtual_torque_min_Nm : p.virtual_resultant_min_N;
      const double hi = c == 0 ? p.virtual_torque_max_Nm : p.virtual_resultant_max_N;
      vmin = i == 0 ? lo : std::min(vmin, lo);
      vmax = i == 0 ? hi : std::max(vmax, hi);
      if (i < n) {
        vsum += c == 0 ? p.virtual_torque_Nm : p.virtual_resultant_N;
        msum += c == 0 ? p.measured_torque_Nm : p.measured_resultant_N;
        ++count;
      }
    }
    Ch& k = ch[c];
    k.valid = valid;
    k.expected = vsum / count;
    k.measured = msum / count;
    const double floor = c == 0 ? options_.torque_floor_Nm : options_.resultant_floor_N;
    k.above_floor = k.expected >= floor;
    k.scale = std::max(k.expected, floor);
    k.steady = (vmax - vmin) <= options_.max_virtual_change * k.scale;
    k.weight = c == 0 ? options_.torque_weight : options_.resultant_weight;
  }
  out_.measured_torque_Nm = ch[0].measured;
  out_.virtual_torque_Nm = ch[0].expected;
  out_.measured_resultant_N = ch[1].measured;
  out_.virtual_resultant_N = ch[1].expected;

  bool any_valid = false, any_above = false, any_changing = false;
  for (const Ch& k : ch) {
    any_valid = any_valid || k.valid;
    any_above = any_above || (k.valid && k.above_floor);
    any_changing = any_changing || (k.valid && k.above_floor && !k.steady);
  }
  SkipReason skip = SkipReason::kNone;
  if (!located) {
    skip = SkipReason::kNotLocated;
  } else if (!engaged) {
    skip = SkipReason::kAir;
  } else if (held) {
    skip = SkipReason::kHeld;
  } else if (min_speed < options_.min_spindle_speed_rad_per_s) {
    skip = SkipReason::kSpindleSlow;
  } else if (!any_valid) {
    skip = SkipReason::kNoSignal;
  } else if (!any_above) {
    skip = SkipReason::kBelowFloor;
  } else if (any_changing) {
    skip = SkipReason::kVirtualChanging;
  }
  if (skip != SkipReason::kNone) {
    out_.skip = skip;
    overload_run_ = 0;
    return;
  }
  // Residuals (D3), (D4).
  bool judged_ch[2];
  double wsum = 0.0;
  for (int c = 0; c < 2; ++c) {
    judged_ch[c] = ch[c].valid && ch[c].above_floor;
    if (judged_ch[c]) wsum += ch[c].weight;
  }
  double r[ToothPeriodAccumulator::kMaxPeriods] = {};
  double rev = 0.0;
  for (int i = 0; i < window; ++i) {
    const ToothPeriod& p = acc_.period(i);
    double x = 0.0;
    if (judged_ch[0]) {
      x += ch[0].weight * (p.measured_torque_Nm - p.virtual_torque_Nm) / ch[0].scale;
    }
    if (judged_ch[1]) {
      x += ch[1].weight * (p.measured_resultant_N - p.virtual_resultant_N) / ch[1].scale;
    }
    r[i] = x / wsum;
    if (i < n) rev += r[i];
  }
  rev /= n;
  ++out_.judged_windows;
  out_.judged = true;
  out_.skip = SkipReason::kNone;
  out_.period_residual = r[0];
  out_.revolution_residual = rev;
  const Channel channel = judged_ch[0] && judged_ch[1]
                              ? Channel::kCombined
                              : (judged_ch[0] ? Channel::kTorque : Channel::kResultant);

  const double th_tip = options_.tip_loss_threshold;
  if (!latched_[type_index(EventType::kTipLoss)] && r[0] < -th_tip &&
      r[1] < -options_.breakage_deficit_threshold) {
    raise(EventType::kTipLoss, channel, s, -1, 0.5 * (r[0] + r[1]), -th_tip);
    return;
  }
  // One empty period while the rest of the revolution cut as expected and the virtual model
  // stays engaged and steady ahead (lookahead): the tooth of that period is gone (a second
  // empty period then raises the tip loss).
  if (n >= 2 && !latched_[type_index(EventType::kToothBreakage)] && r[0] < -th_tip) {
    const ToothPeriod& p0 = acc_.period(0);
    bool rest_normal = true;
    double rest_max = r[1];
    for (int i = 1; i < n; ++i) {
      rest_normal = rest_normal && r[i] > -options_.breakage_deficit_threshold;
      rest_max = std::max(rest_max, r[i]);
    }
    bool ahead = p0.ahead_engaged;
    if (judged_ch[0]) {
      ahead = ahead &&
              p0.ahead_min_torque_Nm >= ch[0].expected - options_.max_virtual_change * ch[0].scale;
    }
    if (judged_ch[1]) {
      ahead = ahead && p0.ahead_min_resultant_N >=
                           ch[1].expected - options_.max_virtual_change * ch[1].scale;
    }
    if (rest_normal && ahead) {
      raise(EventType::kToothBreakage, channel, s, p0.tooth, rest_max - r[0],
            options_.breakage_range_threshold);
      return;
    }
  }
  // The breakage conditions on the changes d_i of the revolution's tooth periods (D5, D6): the
  // index of the lowest, or −1.
  const auto breakage_in = [&](const double* d) {
    int lowest = 0;
    double d_max = d[0];
    for (int i = 1; i < n; ++i) {
      if (d[i] < d[lowest]) lowest = i;
      d_max = std::max(d_max, d[i]);
    }
    const bool broken = d_max - d[lowest] > options_.breakage_range_threshold &&
                        d[lowest] < -options_.breakage_deficit_threshold &&
                        (r[0] > -th_tip || d_max > options_.breakage_excess_threshold);
    return std::pair<int, double>{broken ? lowest : -1, d_max - d[lowest]};
  };
  // Whether this revolution repeats the one before it (then it becomes the reference of (D6)).
  bool repeats = false;
  // The tooth-period pattern against the same teeth one and two revolutions earlier (the tool's
  // runout pattern cancels; two back catches an onset spread over two revolutions):
  // d_i = r_i − r_{i+kN}, k = 1, 2, each when the virtual model was steady over k+1 revolutions.
  for (int back = 1; back <= 2; ++back) {
    if (n < 2 || latched_[type_index(EventType::kToothBreakage)] ||
        !previous_revolution_steady(n, back, judged_ch, ch[0].scale, ch[1].scale)) {
      break;
    }
    double d[kMaxFlutes] = {};
    for (int i = 0; i < n; ++i) {
      const ToothPeriod& q = acc_.period(i + back * n);
      double x = 0.0;
      if (judged_ch[0]) {
        x += ch[0].weight * (q.measured_torque_Nm - q.virtual_torque_Nm) / ch[0].scale;
      }
      if (judged_ch[1]) {
        x += ch[1].weight * (q.measured_resultant_N - q.virtual_resultant_N) / ch[1].scale;
      }
      d[i] = r[i] - x / wsum;
    }
    const auto [lowest, range] = breakage_in(d);
    if (lowest >= 0) {
      raise(EventType::kToothBreakage, channel, s, acc_.period(lowest).tooth, range,
            options_.breakage_range_threshold);
      return;
    }
    if (back == 1) {
      repeats = true;
      for (int i = 0; i < n; ++i) {
        repeats = repeats && std::abs(d[i]) < options_.breakage_deficit_threshold;
      }
    }
  }
  // (D6) Against the reference pattern, when it is young enough and was taken at this load scale
  // on the same channels.
  bool reference_usable = reference_valid_ && n >= 2 &&
                          !latched_[type_index(EventType::kToothBreakage)] &&
                          s.t_s - reference_t_s_ <= options_.reference_max_age_s;
  for (int c = 0; c < 2; ++c) {
    reference_usable = reference_usable && reference_channels_[c] == judged_ch[c] &&
                       (!judged_ch[c] || std::abs(ch[c].scale - reference_scale_[c]) <=
                                             options_.max_virtual_change * ch[c].scale);
  }
  if (reference_usable) {
    double d[kMaxFlutes] = {};
    for (int i = 0; i < n; ++i) d[i] = r[i] - reference_r_[acc_.period(i).tooth];
    const auto [lowest, range] = breakage_in(d);
    if (lowest >= 0) {
      raise(EventType::kToothBreakage, channel, s, acc_.period(lowest).tooth, range,
            options_.breakage_range_threshold);
      return;
    }
  }
  if (repeats) {
    reference_valid_ = true;
    reference_t_s_ = s.t_s;
    for (int i = 0; i < n; ++i) reference_r_[acc_.period(i).tooth] = r[i];
    for (int c = 0; c < 2; ++c) {
      reference_channels_[c] = judged_ch[c];
      reference_scale_[c] = ch[c].scale;
    }
  }
  overload_run_ = rev > options_.overload_threshold ? overload_run_ + 1 : 0;
  if (!latched_[type_index(EventType::kOverload)] && overload_run_ >= options_.overload_windows) {
    raise(EventType::kOverload, channel, s, -1, rev, options_.overload_threshold);
    return;
  }
  if (latched_[type_index(EventType::kTipLoss)]) out_.skip = SkipReason::kLatched;
}

}  // namespace drivecal::detect
