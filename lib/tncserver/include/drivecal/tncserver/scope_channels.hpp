#pragma once
// The remote-scope channels of the virtual iTNC (docs/lsv2.md, "virtual-tnc server").
//
// The simulation samples every scope signal at the 100 us base rate into a ring (SampleRing);
// this header names those ring signals and maps the channels R_OC lists onto them.
//
//   ch  name      type  labels       signal                           unit     factor
//   0   s ist     1     X Y Z - S    measured axis position           mm       1e-4
//                                    S: measured spindle angle        deg      1e-4
//                                    (encoder, in [0, 360))
//   1   s soll    1     X Y Z        interpolator setpoint            mm       1e-4
//   2   v ist     1     X Y Z - S    axis feed rate (from the motor   mm/min   1e-3
//                                    encoder and the screw lead);
//                                    S: spindle speed                 rev/min  1e-3
//   3   n ist     1     X Y Z - S    motor shaft speed (encoder)      rev/min  1e-3
//                                    (x 2*pi/60 = rad/s); S: spindle
//   4   I nom     1     X Y Z - S    nominal current (command of the  A        1e-4
//                                    velocity loop, noise-free)
//   5   I ist     1     X Y Z - S    measured current (noise, ADC)    A        1e-4
//   6   F hammer  0     -            impulse hammer, analog input     N        1e-3
//   7   PLC       2     M T C I O B  PLC operands; supported: D1000   -        1
//                       W D IB IW ID (NC block), W1010/W1012/W1014
//                       OB OW OD     (override words), W1016
//   8   F dyn     1     X Y Z        table dynamometer: force on the  N        1e-3
//                                    workpiece (cutting job; else 0)
//   9   M cut     0     -            true cutting torque on the       N·m      1e-4
//                                    spindle (cutting job; else 0)
// Intervals: 600, 3000 and 21000 us as on the real control, plus 100 and 300 us (extensions
// for 10 kHz captures); every channel's minimum interval is 100 us.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>
#include <vector>

#include "drivecal/lsv2/errors.hpp"
#include "drivecal/lsv2/scope.hpp"

namespace drivecal::tncserver {

// Every signal the ring holds, in frame order.
enum class RingSignal : std::uint8_t {
  kPositionX,
  kPositionY,
  kPositionZ,
  kSetpointX,
  kSetpointY,
  kSetpointZ,
  kFeedX,
  kFeedY,
  kFeedZ,
  kMotorSpeedX,
  kMotorSpeedY,
  kMotorSpeedZ,
  kNominalCurrentX,
  kNominalCurrentY,
  kNominalCurrentZ,
  kActualCurrentX,
  kActualCurrentY,
  kActualCurrentZ,
  kSpindleSpeed,
  kSpindleNominalCurrent,
  kSpindleActualCurrent,
  kHammerForce,
  kPlcBlockNumber,      // D1000
  kPlcFeedOverride,     // W1010
  kPlcSpindleOverride,  // W1012
  kPlcRapidOverride,    // W1014
  kPlcHeartbeat,        // W1016
  kDynamometerX,        // cutting: dynamometer, force on the workpiece
  kDynamometerY,
  kDynamometerZ,
  kCuttingTorque,  // cutting: true spindle torque of the cut
  kSpindleAngle,   // measured spindle angle (encoder), degrees in [0, 360)
  kCount
};
inline constexpr std::size_t kRingSignalCount = static_cast<std::size_t>(RingSignal::kCount);

// Base sampling interval of the ring.
inline constexpr std::uint32_t kScopeBaseIntervalUs = 100;

// A selectable scope signal: where its samples are and how the client scales them.
struct ScopeSignalSpec {
  RingSignal ring = RingSignal::kPositionX;
  std::string_view unit;  // <= 9 characters
  double factor = 1.0;    // physical = raw * factor; in [2^-15, 2)
};

// One R_OC channel.
struct ScopeChannelSpec {
  std::uint16_t number = 0;
  std::string_view name;
  lsv2::ChannelType type = lsv2::ChannelType::kAxes;
  std::uint16_t min_interval_us = kScopeBaseIntervalUs;
  std::vector<std::string_view> labels;  // type 1: per signal number ("-" = none)
  // Per label (type 1), the signal; type 0: exactly one entry.
  std::vector<std::variant<std::monostate, ScopeSignalSpec>> signals;
};

// Scale of each ring signal: raw = round(value / factor).
double ring_factor(RingSignal signal) noexcept;

// The channel table above, in channel-number order.
std::span<const ScopeChannelSpec> scope_channels();
// R_OC replies, one per channel.
std::vector<lsv2::ChannelDescription> scope_channel_descriptions();

// The intervals R_OP accepts.
std::span<const std::uint32_t> supported_scope_intervals_us() noexcept;
bool is_supported_scope_interval(std::uint32_t interval_us) noexcept;

// Most signals one R_OP may select (also limited by the negotiated buffer size: the S_OD
// reply, 4 + 134 n bytes plus the header, must fit).
inline constexpr std::size_t kMaxScopeSignals = 16;
std::size_t max_scope_signals(std::size_t buffer_bytes) noexcept;

// Resolves one R_OP selection; kScopeChannelSelection (83) for an unknown channel, signal
// or PLC operand.
std::variant<ScopeSignalSpec, lsv2::StatusCode> resolve_scope_signal(
    const lsv2::ScopeSignal& selection);

}  // namespace drivecal::tncserver
