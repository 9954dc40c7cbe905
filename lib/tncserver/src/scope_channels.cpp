#include "drivecal/tncserver/scope_channels.hpp"

#include <algorithm>
#include <string>

#include "drivecal/lsv2/plc.hpp"

namespace drivecal::tncserver {
namespace {

using lsv2::ChannelType;
using lsv2::StatusCode;
namespace oem = lsv2::oem_plc;

constexpr double kMillimetreFactor = 1e-4;  // 0.1 um
constexpr double kFeedFactor = 1e-3;        // 0.001 mm/min
constexpr double kSpeedFactor = 1e-3;       // 0.001 rev/min
constexpr double kCurrentFactor = 1e-4;     // 0.1 mA
constexpr double kForceFactor = 1e-3;       // 1 mN
constexpr double kPlcFactor = 1.0;          // raw operand value
constexpr double kTorqueFactor = 1e-4;      // 0.1 mN·m
constexpr double kAngleFactor = 1e-4;       // 0.0001 degree

constexpr std::uint16_t kPlcChannel = 7;

ScopeSignalSpec spec(RingSignal s, std::string_view unit) {
  return ScopeSignalSpec{s, unit, ring_factor(s)};
}

std::vector<ScopeChannelSpec> build_channels() {
  using R = RingSignal;
  const std::monostate none;
  std::vector<ScopeChannelSpec> channels;
  // Label 4 S: the spindle's measured angle (encoder), as the 5-label channels place the spindle.
  channels.push_back({0,
                      "s ist",
                      ChannelType::kAxes,
                      kScopeBaseIntervalUs,
                      {"X", "Y", "Z", "-", "S"},
                      {spec(R::kPositionX, "mm"), spec(R::kPositionY, "mm"),
                       spec(R::kPositionZ, "mm"), none, spec(R::kSpindleAngle, "deg")}});
  channels.push_back(
      {1,
       "s soll",
       ChannelType::kAxes,
       kScopeBaseIntervalUs,
       {"X", "Y", "Z"},
       {spec(R::kSetpointX, "mm"), spec(R::kSetpointY, "mm"), spec(R::kSetpointZ, "mm")}});
  channels.push_back({2,
                      "v ist",
                      ChannelType::kAxes,
                      kScopeBaseIntervalUs,
                      {"X", "Y", "Z", "-", "S"},
                      {spec(R::kFeedX, "mm/min"), spec(R::kFeedY, "mm/min"),
                       spec(R::kFeedZ, "mm/min"), none, spec(R::kSpindleSpeed, "rev/min")}});
  channels.push_back({3,
                      "n ist",
                      ChannelType::kAxes,
                      kScopeBaseIntervalUs,
                      {"X", "Y", "Z", "-", "S"},
                      {spec(R::kMotorSpeedX, "rev/min"), spec(R::kMotorSpeedY, "rev/min"),
                       spec(R::kMotorSpeedZ, "rev/min"), none, spec(R::kSpindleSpeed, "rev/min")}});
  channels.push_back(
      {4,
       "I nom",
       ChannelType::kAxes,
       kScopeBaseIntervalUs,
       {"X", "Y", "Z", "-", "S"},
       {spec(R::kNominalCurrentX, "A"), spec(R::kNominalCurrentY, "A"),
        spec(R::kNominalCurrentZ, "A"), none, spec(R::kSpindleNominalCurrent, "A")}});
  channels.push_back({5,
                      "I ist",
                      ChannelType::kAxes,
                      kScopeBaseIntervalUs,
                      {"X", "Y", "Z", "-", "S"},
                      {spec(R::kActualCurrentX, "A"), spec(R::kActualCurrentY, "A"),
                       spec(R::kActualCurrentZ, "A"), none, spec(R::kSpindleActualCurrent, "A")}});
  channels.push_back({6,
                      "F hammer",
                      ChannelType::kSingle,
                      kScopeBaseIntervalUs,
                      {},
                      {spec(R::kHammerForce, "N")}});
  channels.push_back({kPlcChannel,
                      "PLC",
                      ChannelType::kPlc,
                      kScopeBaseIntervalUs,
                      {"M", "T", "C", "I", "O", "B", "W", "D", "IB", "IW", "ID", "OB", "OW", "OD"},
                      {}});
  channels.push_back(
      {8,
       "F dyn",
       ChannelType::kAxes,
       kScopeBaseIntervalUs,
       {"X", "Y", "Z"},
       {spec(R::kDynamometerX, "N"), spec(R::kDynamometerY, "N"), spec(R::kDynamometerZ, "N")}});
  channels.push_back({9,
                      "M cut",
                      ChannelType::kSingle,
                      kScopeBaseIntervalUs,
                      {},
                      {spec(R::kCuttingTorque, "Nm")}});
  return channels;
}

const std::vector<ScopeChannelSpec>& channels() {
  static const std::vector<ScopeChannelSpec> table = build_channels();
  return table;
}

constexpr std::array<std::uint32_t, 5> kIntervals = {100, 300, 600, 3000, 21000};

}  // namespace

double ring_factor(RingSignal signal) noexcept {
  using R = RingSignal;
  switch (signal) {
    case R::kPositionX:
    case R::kPositionY:
    case R::kPositionZ:
    case R::kSetpointX:
    case R::kSetpointY:
    case R::kSetpointZ:
      return kMillimetreFactor;
    case R::kFeedX:
    case R::kFeedY:
    case R::kFeedZ:
      return kFeedFactor;
    case R::kMotorSpeedX:
    case R::kMotorSpeedY:
    case R::kMotorSpeedZ:
    case R::kSpindleSpeed:
      return kSpeedFactor;
    case R::kNominalCurrentX:
    case R::kNominalCurrentY:
    case R::kNominalCurrentZ:
    case R::kActualCurrentX:
    case R::kActualCurrentY:
    case R::kActualCurrentZ:
    case R::kSpindleNominalCurrent:
    case R::kSpindleActualCurrent:
      return kCurrentFactor;
    case R::kHammerForce:
    case R::kDynamometerX:
    case R::kDynamometerY:
    case R::kDynamometerZ:
      return kForceFactor;
    case R::kCuttingTorque:
      return kTorqueFactor;
    case R::kSpindleAngle:
      return kAngleFactor;
    case R::kPlcBlockNumber:
    case R::kPlcFeedOverride:
    case R::kPlcSpindleOverride:
    case R::kPlcRapidOverride:
    case R::kPlcHeartbeat:
    case R::kCount:
      return kPlcFactor;
  }
  return kPlcFactor;
}

std::span<const ScopeChannelSpec> scope_channels() { return channels(); }

std::vector<lsv2::ChannelDescription> scope_channel_descriptions() {
  std::vector<lsv2::ChannelDescription> out;
  for (const ScopeChannelSpec& c : channels()) {
    lsv2::ChannelDescription d;
    d.channel = c.number;
    d.min_interval_us = c.min_interval_us;
    d.type = c.type;
    d.name = std::string(c.name);
    for (std::string_view l : c.labels) d.labels.emplace_back(l);
    out.push_back(std::move(d));
  }
  return out;
}

std::span<const std::uint32_t> supported_scope_intervals_us() noexcept { return kIntervals; }

bool is_supported_scope_interval(std::uint32_t interval_us) noexcept {
  return std::find(kIntervals.begin(), kIntervals.end(), interval_us) != kIntervals.end();
}

std::size_t max_scope_signals(std::size_t buffer_bytes) noexcept {
  // header (8) + sequence (4) + 134 n < buffer_bytes
  if (buffer_bytes <= 12 + lsv2::kScopeSignalBlockBytes) return 0;
  const std::size_t fit = (buffer_bytes - 13) / lsv2::kScopeSignalBlockBytes;
  return std::min(fit, kMaxScopeSignals);
}

std::variant<ScopeSignalSpec, lsv2::StatusCode> resolve_scope_signal(
    const lsv2::ScopeSignal& selection) {
  const auto& table = channels();
  const auto it = std::find_if(table.begin(), table.end(), [&](const ScopeChannelSpec& c) {
    return c.number == selection.channel;
  });
  if (it == table.end()) return StatusCode::kScopeChannelSelection;
  const ScopeChannelSpec& c = *it;
  switch (c.type) {
    case ChannelType::kSingle:
      return std::get<ScopeSignalSpec>(c.signals.front());
    case ChannelType::kAxes: {
      if (selection.signal >= c.signals.size()) return StatusCode::kScopeChannelSelection;
      const auto& s = c.signals[selection.signal];
      if (!std::holds_alternative<ScopeSignalSpec>(s)) return StatusCode::kScopeChannelSelection;
      return std::get<ScopeSignalSpec>(s);
    }
    case ChannelType::kPlc: {
      const std::uint16_t type = selection.signal;
      const std::uint32_t operand = selection.parameter;
      auto plc = [](RingSignal r) { return ScopeSignalSpec{r, "", kPlcFactor}; };
      if (type == lsv2::scope_plc_type::kD && operand == oem::kBlockNumberD) {
        return plc(RingSignal::kPlcBlockNumber);
      }
      if (type == lsv2::scope_plc_type::kW) {
        if (operand == oem::kFeedOverrideW) return plc(RingSignal::kPlcFeedOverride);
        if (operand == oem::kSpindleOverrideW) return plc(RingSignal::kPlcSpindleOverride);
        if (operand == oem::kRapidOverrideW) return plc(RingSignal::kPlcRapidOverride);
        if (operand == oem::kHeartbeatW) return plc(RingSignal::kPlcHeartbeat);
      }
      return StatusCode::kScopeChannelSelection;
    }
    default:
      return StatusCode::kScopeChannelSelection;
  }
}

}  // namespace drivecal::tncserver
