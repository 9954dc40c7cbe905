#pragma once
// Follows an axis that traverses at a constant feed, sample by sample from the recorded signals,
// so that an impulse capture asks for a hammer hit only on a constant-feed stretch with enough
// travel left before the next reversal (docs/capture-format.md, "Impulse runs").
//
// The plateau: the motor velocity, averaged over smoothing_s, within speed_tolerance of the
// commanded speed with one sign throughout. The position: the recorded position where the run has
// it, else the integral of Ω·l/(2π) from start_mm (a positive motor velocity moving the axis
// toward positive positions, as on virtual-tnc). The direction of travel on a plateau: the sign of
// the position change where the position is recorded, else that of the velocity.

#include <cstddef>
#include <optional>
#include <vector>

namespace drivecal::acquire {

struct TraverseMonitorOptions {
  double sample_rate_hz = 10000.0;
  double commanded_motor_speed_rad_per_s = 0.0;  // |Ω| at the traverse feed, > 0
  double lead_mm = 10.0;                         // l, for the position from the velocity
  double low_mm = -200.0;                        // reversal points of the traverse program
  double high_mm = 200.0;
  double start_mm = 0.0;          // axis position at the first sample
  double speed_tolerance = 0.03;  // plateau band, fraction of the commanded speed
  double smoothing_s = 0.02;      // moving average of the velocity (encoder counts at low speed)
  // Throws InputError naming the field ("TraverseMonitorOptions.<field>").
  void validate() const;
};

class TraverseMonitor {
 public:
  explicit TraverseMonitor(const TraverseMonitorOptions& options);

  // One sample: the motor velocity and, if the run records it, the measured position.
  void add(double velocity_rad_per_s, std::optional<double> position_mm) noexcept;
  // `samples` were lost (a gap in the scope stream): the plateau starts anew, an integrated
  // position carries on at the last velocity.
  void skip(std::size_t samples) noexcept;

  double time_s() const noexcept;  // of the last sample, from the first (0 before any)
  double position_mm() const noexcept { return position_mm_; }
  double smoothed_velocity_rad_per_s() const noexcept { return smoothed_rad_per_s_; }
  bool on_plateau() const noexcept { return on_plateau_; }
  double plateau_s() const noexcept;     // time on the current plateau, 0 off it
  int direction() const noexcept;        // of travel on the plateau: +1 / −1; 0 off it
  double remaining_mm() const noexcept;  // to the reversal point ahead; 0 off the plateau
  double remaining_s() const noexcept;   // remaining_mm at the commanded speed

 private:
  TraverseMonitorOptions options_;
  double feed_mm_per_s_ = 0.0;
  std::vector<double> ring_;  // the last samples of the velocity (smoothing window)
  std::size_t ring_next_ = 0;
  std::size_t ring_count_ = 0;
  double ring_sum_ = 0.0;
  std::size_t samples_ = 0;
  double last_velocity_rad_per_s_ = 0.0;
  double smoothed_rad_per_s_ = 0.0;
  double position_mm_ = 0.0;
  bool measured_position_ = false;
  bool on_plateau_ = false;
  std::size_t plateau_start_ = 0;  // sample index
  double plateau_sign_ = 0.0;
  double plateau_start_mm_ = 0.0;
};

}  // namespace drivecal::acquire
