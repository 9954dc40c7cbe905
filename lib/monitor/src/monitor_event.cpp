#include "drivecal/monitor/monitor_event.hpp"

namespace drivecal::monitor {

const char* to_string(MonitorEventKind kind) noexcept {
  switch (kind) {
    case MonitorEventKind::kToothBreakage:
      return "tooth_breakage";
    case MonitorEventKind::kTipLoss:
      return "tip_loss";
    case MonitorEventKind::kOverload:
      return "overload";
    case MonitorEventKind::kWearLimit:
      return "wear_limit";
    case MonitorEventKind::kChatterStart:
      return "chatter_start";
    case MonitorEventKind::kChatterEnd:
      return "chatter_end";
    case MonitorEventKind::kAfcOverload:
      return "afc_overload";
    case MonitorEventKind::kStopFloor:
      return "stop_floor";
    case MonitorEventKind::kFeedHold:
      return "feed_hold";
    case MonitorEventKind::kNcStop:
      return "nc_stop";
    case MonitorEventKind::kOperatorYield:
      return "operator_yield";
    case MonitorEventKind::kLinkLost:
      return "link_lost";
    case MonitorEventKind::kLinkRestored:
      return "link_restored";
  }
  return "unknown";
}

const char* to_string(EventSource source) noexcept {
  switch (source) {
    case EventSource::kVirtualModel:
      return "virtual";
    case EventSource::kBaseline:
      return "baseline";
    case EventSource::kController:
      return "control";
    case EventSource::kLink:
      return "link";
  }
  return "unknown";
}

}  // namespace drivecal::monitor
