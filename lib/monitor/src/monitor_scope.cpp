#include "drivecal/monitor/monitor_scope.hpp"

#include <cmath>
#include <numbers>

#include "drivecal/core/error.hpp"

namespace drivecal::monitor {
namespace {

struct SignalInfo {
  const char* name;
  const char* unit;
  const char* channel;  // virtual-tnc's channel
  const char* label;
  std::uint32_t plc_address;
  bool required;
};

constexpr std::uint32_t kNone = lsv2::kNoSignalParameter;

// In MonitorSignal order.
constexpr std::array<SignalInfo, kMonitorSignalCount> kSignals = {{
    {"current_X", "A", "I ist", "X", kNone, true},
    {"current_Y", "A", "I ist", "Y", kNone, true},
    {"current_Z", "A", "I ist", "Z", kNone, true},
    {"spindle_current", "A", "I ist", "S", kNone, true},
    {"velocity_X", "rad/s", "n ist", "X", kNone, true},
    {"velocity_Y", "rad/s", "n ist", "Y", kNone, true},
    {"velocity_Z", "rad/s", "n ist", "Z", kNone, true},
    {"spindle_speed", "rad/s", "n ist", "S", kNone, true},
    {"position_X", "m", "s ist", "X", kNone, true},
    {"position_Y", "m", "s ist", "Y", kNone, true},
    {"position_Z", "m", "s ist", "Z", kNone, true},
    {"spindle_angle", "rad", "s ist", "S", kNone, false},
    {"block_number", "1", "PLC", "D", 1000, true},
    {"dyn_force_X", "N", "F dyn", "X", kNone, false},
    {"dyn_force_Y", "N", "F dyn", "Y", kNone, false},
    {"cutting_torque", "N*m", "M cut", "", kNone, false},
}};

int index_of_dataset(const std::string& name) {
  for (std::size_t i = 0; i < kSignals.size(); ++i) {
    if (name == kSignals[i].name) return static_cast<int>(i);
  }
  return -1;
}

bool is_angle_unit(const std::string& u) { return u == "deg" || u == "°" || u == "rad"; }

bool is_torque_unit(const std::string& u) { return u == "Nm" || u == "N*m" || u == "N·m"; }

}  // namespace

const char* signal_name(MonitorSignal signal) noexcept {
  return kSignals[static_cast<std::size_t>(signal)].name;
}
const char* signal_unit(MonitorSignal signal) noexcept {
  return kSignals[static_cast<std::size_t>(signal)].unit;
}

acquire::ScopeLayout default_monitor_scope_layout() {
  acquire::ScopeLayout layout;
  for (const SignalInfo& s : kSignals) {
    layout.sources.push_back({s.name, s.unit, s.channel, s.label, s.plc_address, s.required});
  }
  return layout;
}

double monitor_unit_factor(const std::string& from_unit, const std::string& to_unit) {
  if (is_angle_unit(from_unit) || is_angle_unit(to_unit)) {
    if (!is_angle_unit(from_unit) || !is_angle_unit(to_unit)) {
      throw InputError("cannot convert '" + from_unit + "' into '" + to_unit + "'", "scope signal");
    }
    const auto to_rad = [](const std::string& u) {
      return u == "rad" ? 1.0 : std::numbers::pi / 180.0;
    };
    return to_rad(from_unit) / to_rad(to_unit);
  }
  if (is_torque_unit(from_unit) || is_torque_unit(to_unit)) {
    if (!is_torque_unit(from_unit) || !is_torque_unit(to_unit)) {
      throw InputError("cannot convert '" + from_unit + "' into '" + to_unit + "'", "scope signal");
    }
    return 1.0;
  }
  return acquire::unit_factor(from_unit, to_unit);
}

MonitorScope::MonitorScope(const acquire::ScopeLayout& layout,
                           const std::vector<lsv2::ChannelDescription>& channels)
    : layout_(layout) {
  column_.fill(-1);
  factor_.fill(1.0);
  for (std::size_t i = 0; i < layout_.sources.size(); ++i) {
    if (index_of_dataset(layout_.sources[i].dataset) < 0) {
      throw InputError("unknown signal '" + layout_.sources[i].dataset + "'",
                       "monitor scope layout sources[" + std::to_string(i) + "].dataset",
                       "the monitor reads the datasets of docs/monitor.md, \"Scope\"");
    }
  }
  const auto resolved = acquire::resolve_scope_layout(layout_, channels);
  for (const auto& r : resolved) {
    const int which = index_of_dataset(layout_.sources[r.source].dataset);
    if (column_[static_cast<std::size_t>(which)] >= 0) {
      throw InputError("signal '" + layout_.sources[r.source].dataset + "' given twice",
                       "monitor scope layout");
    }
    column_[static_cast<std::size_t>(which)] = static_cast<int>(signals_.size());
    signals_.push_back(r.signal);
  }
  for (std::size_t i = 0; i < kMonitorSignalCount; ++i) {
    if (kSignals[i].required && column_[i] < 0) {
      throw InputError(std::string("the scope layout has no signal '") + kSignals[i].name + "'",
                       "monitor scope layout", "the monitor needs every required signal");
    }
  }
  if (signals_.size() > kMaxMonitorScopeSignals) {
    throw InputError("the layout selects " + std::to_string(signals_.size()) +
                         " signals, the control streams at most " +
                         std::to_string(kMaxMonitorScopeSignals),
                     "monitor scope layout");
  }
}

void MonitorScope::set_stream_units(const std::vector<lsv2client::ScopeSignalInfo>& infos) {
  if (infos.size() != signals_.size()) {
    throw InputError("the stream has " + std::to_string(infos.size()) + " signals, expected " +
                         std::to_string(signals_.size()),
                     "monitor scope");
  }
  for (std::size_t i = 0; i < kMonitorSignalCount; ++i) {
    const int c = column_[i];
    if (c < 0) continue;
    try {
      factor_[i] = monitor_unit_factor(infos[static_cast<std::size_t>(c)].unit, kSignals[i].unit);
    } catch (const InputError& e) {
      throw InputError(e.what_part(), std::string("scope signal '") + kSignals[i].name + "'",
                       "the control reports the unit in S_OP");
    }
  }
}

void MonitorScope::fill(const lsv2client::ScopeBlock& block, std::size_t k,
                        RawSample& out) const noexcept {
  const auto value = [&](MonitorSignal s) {
    const auto i = static_cast<std::size_t>(s);
    const int c = column_[i];
    if (c < 0) return 0.0;
    return block.values[static_cast<std::size_t>(c) * block.samples_per_signal + k] * factor_[i];
  };
  using S = MonitorSignal;
  out.current_A = {value(S::kCurrentX), value(S::kCurrentY), value(S::kCurrentZ)};
  out.velocity_rad_per_s = {value(S::kVelocityX), value(S::kVelocityY), value(S::kVelocityZ)};
  out.position_m = {value(S::kPositionX), value(S::kPositionY), value(S::kPositionZ)};
  out.spindle_current_A = value(S::kSpindleCurrent);
  out.spindle_speed_rad_per_s = value(S::kSpindleSpeed);
  out.has_spindle_angle = has(S::kSpindleAngle);
  out.spindle_angle_rad = value(S::kSpindleAngle);
  out.block_number = static_cast<std::int64_t>(std::llround(value(S::kBlockNumber)));
  out.has_dynamometer = has(S::kDynamometerX) && has(S::kDynamometerY);
  out.dynamometer_N = {value(S::kDynamometerX), value(S::kDynamometerY)};
  out.has_cutting_torque = has(S::kCuttingTorque);
  out.cutting_torque_Nm = value(S::kCuttingTorque);
}

void check_profile_fits_scope(const profile::Profile& profile, std::uint32_t interval_us,
                              const std::string& source) {
  const double stream_hz = 1e6 / static_cast<double>(interval_us);
  if (std::abs(profile.sample_rate_hz / stream_hz - 1.0) > 1e-6) {
    throw InputError("the profile is made for " + std::to_string(profile.sample_rate_hz) +
                         " Hz, the scope samples at " + std::to_string(stream_hz) + " Hz (" +
                         std::to_string(interval_us) + " µs)",
                     source + ": field 'sample_rate_hz'",
                     "refit the profile for the scope's rate (drivecal refit --sample-rate)");
  }
  for (const char* axis : {"X", "Y", "Z"}) {
    if (profile.axes.count(axis) == 0) {
      std::string present;
      for (const auto& [name, a] : profile.axes) present += (present.empty() ? "" : ", ") + name;
      throw InputError(
          std::string("the profile has no axis ") + axis, source + ": field 'axes." + axis + "'",
          "the monitor estimates the tool-tip force of X, Y and Z; the profile has " + present);
    }
  }
}

}  // namespace drivecal::monitor
