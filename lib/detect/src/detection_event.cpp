#include "drivecal/detect/detection_event.hpp"

namespace drivecal::detect {

const char* to_string(EventType type) noexcept {
  switch (type) {
    case EventType::kToothBreakage:
      return "tooth_breakage";
    case EventType::kTipLoss:
      return "tip_loss";
    case EventType::kOverload:
      return "overload";
    case EventType::kWearLimit:
      return "wear_limit";
  }
  return "unknown";
}

const char* to_string(Channel channel) noexcept {
  switch (channel) {
    case Channel::kTorque:
      return "torque";
    case Channel::kResultant:
      return "resultant";
    case Channel::kCombined:
      return "combined";
  }
  return "unknown";
}

}  // namespace drivecal::detect
