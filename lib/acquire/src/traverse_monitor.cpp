#include "drivecal/acquire/traverse_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::acquire {
namespace {

// The position change over the plateau that tells the direction of travel apart from
// the encoder's resolution and noise.
constexpr double kDirectionEvidence_mm = 0.05;

[[noreturn]] void fail_field(const std::string& field, const std::string& what) {
  throw InputError(what, "TraverseMonitorOptions." + field);
}

}  // namespace

void TraverseMonitorOptions::validate() const {
  const auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!finite_positive(sample_rate_hz)) fail_field("sample_rate_hz", "must be positive");
  if (!finite_positive(commanded_motor_speed_rad_per_s)) {
    fail_field("commanded_motor_speed_rad_per_s", "must be positive");
  }
  if (!finite_positive(lead_mm)) fail_field("lead_mm", "must be positive");
  if (!std::isfinite(low_mm) || !std::isfinite(high_mm) || !(high_mm > low_mm)) {
    fail_field("high_mm", "the reversal points must be finite with high_mm above low_mm");
  }
  if (!std::isfinite(start_mm)) fail_field("start_mm", "must be finite");
  if (!(speed_tolerance > 0.0 && speed_tolerance < 0.5)) {
    fail_field("speed_tolerance", "must be within (0, 0.5)");
  }
  if (!(smoothing_s >= 0.0 && smoothing_s <= 1.0)) {
    fail_field("smoothing_s", "must be within [0, 1] s");
  }
}

TraverseMonitor::TraverseMonitor(const TraverseMonitorOptions& options) : options_(options) {
  options_.validate();
  feed_mm_per_s_ =
      options_.commanded_motor_speed_rad_per_s * options_.lead_mm / (2.0 * std::numbers::pi);
  const auto n =
      static_cast<std::size_t>(std::llround(options_.smoothing_s * options_.sample_rate_hz));
  ring_.assign(std::max<std::size_t>(1, n), 0.0);
  position_mm_ = options_.start_mm;
}

void TraverseMonitor::add(double velocity_rad_per_s, std::optional<double> position_mm) noexcept {
  // Position: measured, else integrated (mm/s = Ω·l/(2π)).
  if (position_mm && std::isfinite(*position_mm)) {
    position_mm_ = *position_mm;
    measured_position_ = true;
  } else if (std::isfinite(velocity_rad_per_s)) {
    position_mm_ +=
        velocity_rad_per_s * options_.lead_mm / (2.0 * std::numbers::pi) / options_.sample_rate_hz;
  }
  if (std::isfinite(velocity_rad_per_s)) last_velocity_rad_per_s_ = velocity_rad_per_s;

  // Moving average over the ring.
  if (ring_count_ == ring_.size()) ring_sum_ -= ring_[ring_next_];
  ring_[ring_next_] = last_velocity_rad_per_s_;
  ring_sum_ += last_velocity_rad_per_s_;
  ring_next_ = (ring_next_ + 1) % ring_.size();
  ring_count_ = std::min(ring_count_ + 1, ring_.size());
  smoothed_rad_per_s_ = ring_sum_ / static_cast<double>(ring_count_);
  ++samples_;

  const double speed = options_.commanded_motor_speed_rad_per_s;
  const double sign = smoothed_rad_per_s_ > 0.0 ? 1.0 : -1.0;
  const bool in_band =
      ring_count_ == ring_.size() &&
      std::abs(std::abs(smoothed_rad_per_s_) - speed) <= options_.speed_tolerance * speed;
  if (in_band && on_plateau_ && sign == plateau_sign_) return;
  on_plateau_ = in_band;
  if (in_band) {
    plateau_start_ = samples_ - 1;
    plateau_sign_ = sign;
    plateau_start_mm_ = position_mm_;
  }
}

void TraverseMonitor::skip(std::size_t samples) noexcept {
  if (samples == 0) return;
  if (!measured_position_) {
    position_mm_ += static_cast<double>(samples) * last_velocity_rad_per_s_ * options_.lead_mm /
                    (2.0 * std::numbers::pi) / options_.sample_rate_hz;
  }
  samples_ += samples;
  ring_count_ = 0;
  ring_sum_ = 0.0;
  ring_next_ = 0;
  on_plateau_ = false;
}

double TraverseMonitor::time_s() const noexcept {
  return samples_ == 0 ? 0.0 : static_cast<double>(samples_ - 1) / options_.sample_rate_hz;
}

double TraverseMonitor::plateau_s() const noexcept {
  if (!on_plateau_) return 0.0;
  return static_cast<double>(samples_ - 1 - plateau_start_) / options_.sample_rate_hz;
}

int TraverseMonitor::direction() const noexcept {
  if (!on_plateau_) return 0;
  if (measured_position_) {
    const double moved = position_mm_ - plateau_start_mm_;
    if (std::abs(moved) >= kDirectionEvidence_mm) return moved > 0.0 ? 1 : -1;
  }
  return plateau_sign_ > 0.0 ? 1 : -1;
}

double TraverseMonitor::remaining_mm() const noexcept {
  const int d = direction();
  if (d == 0) return 0.0;
  return std::max(0.0, d > 0 ? options_.high_mm - position_mm_ : position_mm_ - options_.low_mm);
}

double TraverseMonitor::remaining_s() const noexcept { return remaining_mm() / feed_mm_per_s_; }

}  // namespace drivecal::acquire
