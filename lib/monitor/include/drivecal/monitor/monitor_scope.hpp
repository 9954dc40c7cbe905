#pragma once
// The monitor's scope set-up (docs/monitor.md, "Scope"): which signals of the control it streams,
// how they become one RawSample per scope sample in SI units, and the checks that the profile fits
// the stream (sample rate, axes).
//
//   I ist X Y Z S   motor currents (A)            n ist X Y Z S   motor / spindle speeds (rad/s)
//   s ist X Y Z     tool-tip position (m)         s ist S         spindle angle (rad), optional
//   PLC D1000       NC block number               F dyn X Y       dynamometer (N), optional
//   M cut           true cutting torque (N·m), optional (validation only)
//
// At most 16 signals (the control's limit); optional signals the control lacks are left out.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drivecal/acquire/scope_layout.hpp"
#include "drivecal/lsv2/scope.hpp"
#include "drivecal/lsv2client/scope_stream.hpp"
#include "drivecal/profile/profile.hpp"

namespace drivecal::monitor {

// Every signal the monitor knows, in RawSample order. The names are the layout's dataset names.
enum class MonitorSignal : std::uint8_t {
  kCurrentX,
  kCurrentY,
  kCurrentZ,
  kSpindleCurrent,
  kVelocityX,
  kVelocityY,
  kVelocityZ,
  kSpindleSpeed,
  kPositionX,
  kPositionY,
  kPositionZ,
  kSpindleAngle,  // optional
  kBlockNumber,
  kDynamometerX,   // optional
  kDynamometerY,   // optional
  kCuttingTorque,  // optional
  kCount
};
inline constexpr std::size_t kMonitorSignalCount = static_cast<std::size_t>(MonitorSignal::kCount);
inline constexpr std::size_t kMaxMonitorScopeSignals = 16;

// Dataset name and SI unit of each signal ("current_X", "A"; "spindle_angle", "rad"; ...).
const char* signal_name(MonitorSignal signal) noexcept;
const char* signal_unit(MonitorSignal signal) noexcept;

// virtual-tnc's channels (an iTNC 530 as far as public facts go; docs/lsv2.md "Scope"). A JSON
// scope map (acquire::scope_layout_from_json, datasets named as signal_name()) names another
// control's; the spindle angle's unit may be "deg" or "rad".
acquire::ScopeLayout default_monitor_scope_layout();

// One scope sample in SI units (machine frame; positions of the tool tip in m).
struct RawSample {
  double t_s = 0.0;
  std::int64_t block_number = 0;
  std::array<double, 3> current_A{};
  std::array<double, 3> velocity_rad_per_s{};  // motor shaft
  std::array<double, 3> position_m{};
  double spindle_current_A = 0.0;
  double spindle_speed_rad_per_s = 0.0;  // signed (M3 positive)
  bool has_spindle_angle = false;
  double spindle_angle_rad = 0.0;  // measured, as the control gives it (may wrap)
  bool has_dynamometer = false;
  std::array<double, 2> dynamometer_N{};  // force on the workpiece, X Y
  bool has_cutting_torque = false;
  double cutting_torque_Nm = 0.0;
  // The first sample after a gap (link lost, blocks missing): the consumer resets its filters.
  bool after_gap = false;
};

// The layout resolved against a control's channel list, and after the stream is open the
// factors from the units the control reported (S_OP) to SI.
class MonitorScope {
 public:
  // InputError naming the signal when a required one is missing (listing the control's channels)
  // or the layout has more than kMaxMonitorScopeSignals after leaving out absent optional ones.
  MonitorScope(const acquire::ScopeLayout& layout,
               const std::vector<lsv2::ChannelDescription>& channels);

  // The signals to pass to Client::open_scope, in stream order.
  const std::vector<lsv2::ScopeSignal>& signals() const noexcept { return signals_; }
  bool has(MonitorSignal s) const noexcept { return column_[static_cast<std::size_t>(s)] >= 0; }

  // From the opened stream's signal infos (same order as signals()): unit factors to SI.
  // InputError naming the signal for a unit that cannot be converted.
  void set_stream_units(const std::vector<lsv2client::ScopeSignalInfo>& infos);

  // Sample k of a block into `out` (t_s and after_gap are the caller's). noexcept, no allocation.
  void fill(const lsv2client::ScopeBlock& block, std::size_t k, RawSample& out) const noexcept;

 private:
  acquire::ScopeLayout layout_;
  std::vector<lsv2::ScopeSignal> signals_;
  std::array<int, kMonitorSignalCount> column_{};     // stream column, −1 absent
  std::array<double, kMonitorSignalCount> factor_{};  // stream unit → SI
};

// Unit factor as acquire::unit_factor, plus angles ("deg", "°", "rad").
double monitor_unit_factor(const std::string& from_unit, const std::string& to_unit);

// The profile must fit the stream: its sample_rate_hz equal to 1e6/interval_us (InputError
// "<source>: field 'sample_rate_hz'") and axes X, Y, Z present ("axes.<A>"). The compensators'
// sample time is checked by the estimator (field 'axes.<A>.compensator.sample_time_s').
void check_profile_fits_scope(const profile::Profile& profile, std::uint32_t interval_us,
                              const std::string& source);

}  // namespace drivecal::monitor
