#pragma once
// What the FRF estimation decided about each hammer hit of an impulse record (docs/frf.md,
// "Hit rejection"), so that a wizard can say "hit 3 rejected: double hit".

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace drivecal::frf {

// Why a hit was not averaged, in the order the rules are checked (the first that applies wins).
enum class HitRejection {
  kNone,                // accepted
  kOverload,            // several samples at one full-scale value (flat top): the force is clipped
  kDoubleHit,           // a second pulse follows within the hit (the hammer bounced)
  kTooWeak,             // the peak is below the noise-relative threshold
  kPretriggerTooShort,  // the record starts (or the previous hit ends) inside the pre-trigger
  kFollowsPreviousHit,  // the previous hit is less than a window earlier: its response rings on
  kRecordTooShort,      // the record ends before the analysis window does
  kOverlapsNextHit,     // the next hit starts inside this hit's analysis window
  kResponseOutOfRange,  // the response holds a non-finite sample inside the window
  kMotionReversal,      // the axis moved before the hit and reversed or (nearly) stopped within
                        // the window: the friction changed from sliding to sticking mid-response
};

// "accepted", "overload", "double hit", "too weak", "pre-trigger too short",
// "too close after the previous hit", "record too short after the hit", "overlaps the next hit",
// "response not finite", "axis reversed or stopped during the hit".
std::string_view to_string(HitRejection reason) noexcept;

struct HitDecision {
  std::size_t index = 0;  // 1-based, in record order
  double t_s = 0;         // time of the trigger (first threshold crossing) on the record's clock
  double peak_N = 0;      // signed peak of the hammer force above the record's baseline
  bool accepted = false;
  HitRejection reason = HitRejection::kNone;
  std::string detail;  // the numbers behind the reason, e.g. "second pulse 4.1 ms later, 31 %"

  // Details of the force pulse.
  std::size_t trigger_sample = 0;  // first sample above the detection threshold
  std::size_t pulse_begin = 0;     // first sample of the main pulse's support
  std::size_t pulse_end = 0;       // one past its last sample
  double pulse_width_s = 0;        // (pulse_end − pulse_begin) / fs
  double centroid_s = 0;           // force-weighted mean time of the main pulse (sub-sample)
  std::size_t pulses = 1;          // pulses of the same polarity grouped into this hit
  std::size_t flat_samples = 0;    // samples at the pulse's extreme value (overload test)
  double force_snr = 0;            // |peak| / force noise σ (infinite when noise-free)

  // Motion of the axis (only when the record has a motor velocity series): the mean velocity
  // over the pre-hit span, and whether the axis stood still then (|mean| at most
  // FrfOptions::moving_velocity_rad_per_s; such a hit is accepted with detail "axis at
  // standstill", and FrfResult::warnings says what that costs).
  std::optional<double> pre_hit_velocity_rad_per_s;
  bool at_standstill = false;

  // "hit 3 at 12.503 s, 412.0 N: rejected: double hit (second pulse 4.1 ms later, 31 %)";
  // "hit 1 at 2.000 s, 1480.2 N: accepted (axis at standstill)".
  std::string describe() const;
};

}  // namespace drivecal::frf
