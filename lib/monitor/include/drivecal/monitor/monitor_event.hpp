#pragma once
// What the monitor reports (docs/monitor.md, "Events"): detections of the per-sample stage
// (breakage, tip loss, overload, wear, chatter; the baseline detector's beside them), the control
// stage's reactions, and the health of the link. Fixed-size: events travel through SPSC rings.

#include <Eigen/Core>
#include <cstdint>

namespace drivecal::monitor {

enum class MonitorEventKind : std::uint8_t {
  kToothBreakage,
  kTipLoss,
  kOverload,  // from the breakage detector (revolution load far above the virtual)
  kWearLimit,
  kChatterStart,
  kChatterEnd,
  kAfcOverload,    // the feed controller: at the minimum override and still above the reference
  kStopFloor,      // the feed controller: the required override is below the stop floor
  kFeedHold,       // reaction: override 0 written
  kNcStop,         // reaction: NC stop requested
  kOperatorYield,  // the panel was turned down: the controller yields
  kLinkLost,       // scope stream or override link lost
  kLinkRestored,
};
inline constexpr int kMonitorEventKindCount = 13;

// "tooth_breakage", "tip_loss", "overload", "wear_limit", "chatter_start", "chatter_end",
// "afc_overload", "stop_floor", "feed_hold", "nc_stop", "operator_yield", "link_lost",
// "link_restored".
const char* to_string(MonitorEventKind kind) noexcept;

enum class EventSource : std::uint8_t {
  kVirtualModel,  // the detectors with the virtual reference (they react)
  kBaseline,      // the baseline detector (no virtual model; logged for comparison, no reaction)
  kController,    // the feed controller / reactions
  kLink,          // receiver / override link
};
const char* to_string(EventSource source) noexcept;  // "virtual", "baseline", "control", "link"

struct MonitorEvent {
  MonitorEventKind kind = MonitorEventKind::kToothBreakage;
  EventSource source = EventSource::kVirtualModel;
  double t_s = 0.0;  // scope time of the sample that completed the evidence
  std::int64_t block_number = 0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  int tool = 0;
  int tooth = -1;             // breakage: the tooth period, else −1
  double value = 0.0;         // residual, ratio, indicator, override … (see docs)
  double threshold = 0.0;     // what it crossed (0 if none)
  double frequency_hz = 0.0;  // chatter: dominant frequency
  double detail_s = 0.0;      // link: the duration of the outage (restored), chatter: start time
};

}  // namespace drivecal::monitor
