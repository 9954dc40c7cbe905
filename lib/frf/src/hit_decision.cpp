#include "drivecal/frf/hit_decision.hpp"

#include <cstdio>

namespace drivecal::frf {

std::string_view to_string(HitRejection reason) noexcept {
  switch (reason) {
    case HitRejection::kNone:
      return "accepted";
    case HitRejection::kOverload:
      return "overload";
    case HitRejection::kDoubleHit:
      return "double hit";
    case HitRejection::kTooWeak:
      return "too weak";
    case HitRejection::kPretriggerTooShort:
      return "pre-trigger too short";
    case HitRejection::kFollowsPreviousHit:
      return "too close after the previous hit";
    case HitRejection::kRecordTooShort:
      return "record too short after the hit";
    case HitRejection::kOverlapsNextHit:
      return "overlaps the next hit";
    case HitRejection::kResponseOutOfRange:
      return "response not finite";
    case HitRejection::kMotionReversal:
      return "axis reversed or stopped during the hit";
  }
  return "unknown";
}

std::string HitDecision::describe() const {
  char head[128];
  std::snprintf(head, sizeof head, "hit %zu at %.3f s, %.1f N: ", index, t_s, peak_N);
  std::string text = head;
  if (accepted) return text + "accepted" + (detail.empty() ? "" : " (" + detail + ")");
  text += "rejected: ";
  text += to_string(reason);
  if (!detail.empty()) text += " (" + detail + ")";
  return text;
}

}  // namespace drivecal::frf
