#pragma once
// One detection (docs/detection.md, "Events"): what the monitor logs and reacts to per tool
// (message, feed hold or NC stop, from the limits table).

#include <Eigen/Core>
#include <cstdint>

namespace drivecal::detect {

enum class EventType : std::uint8_t {
  kToothBreakage,  // one tooth period ≈ 0 and the next ≈ 2× the expected load
  kTipLoss,        // every tooth period ≈ 0 while the virtual model cuts
  kOverload,       // the revolution's load well above the expected one for several periods
  kWearLimit,      // the measured/virtual load ratio of a tool reached its wear limit
};

// Which signal the event was decided on.
enum class Channel : std::uint8_t {
  kTorque,     // estimated spindle torque
  kResultant,  // estimated tool-tip resultant force |F_xy|
  kCombined,   // the weighted mean of both normalised residuals
};

struct DetectionEvent {
  EventType type = EventType::kToothBreakage;
  Channel channel = Channel::kCombined;
  double t_s = 0.0;               // time of the sample that completed the evidence
  std::int64_t block_number = 0;  // NC block at that sample
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // tool tip at that sample
  int tool = 0;                                          // T number
  // Tooth period of the missing load, 0 … flutes − 1, counted in the measured spindle angle's
  // frame (period p spans angles [p, p + 1)·2π/N after the tool's angle origin, shifted by
  // the estimate's lag); -1 when not tooth-specific.
  int tooth = -1;
  double value = 0.0;      // the statistic: residual (dimensionless) or wear ratio
  double threshold = 0.0;  // the threshold it crossed
  // The last revolution's mean load, measured and expected (virtual at the override; for the
  // baseline its own previous revolution) in the event's channel unit (N·m or N; for kCombined
  // the torque's when available).
  double measured = 0.0;
  double expected = 0.0;
};

// "tooth_breakage", "tip_loss", "overload", "wear_limit".
const char* to_string(EventType type) noexcept;
// "torque", "resultant", "combined".
const char* to_string(Channel channel) noexcept;

}  // namespace drivecal::detect
