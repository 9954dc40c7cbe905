#pragma once
// The comparison detector without the virtual model (docs/detection.md, "Baseline"; issue 5 §4):
// fixed thresholds on the same tooth-period loads, relative to the tool's own recent load, as a
// monitor without a virtual reference would do it. At every tooth-period boundary:
//
//   W     = max(N, 2) periods judged (the last revolution), i < W
//   L̄_c   = mean of the N periods before them (the reference revolution)               (B1)
//   cutting when L̄_c >= min_load_c (fixed "in material" level per channel)
//   r_c,i = (L_m,c,i − L̄_c) / L̄_c,   r_i = Σ_c w_c r_c,i / Σ_c w_c                      (B2)
//
//   d_i   = Σ_c w_c (L_m,c,i − L_m,c,i+kN) / L̄_c / Σ_c w_c, k = 1, 2  (the same tooth one and
//           two revolutions earlier, the classic first difference of tooth-period loads)  (B3)
//   tooth breakage: max_i d_i − min_i d_i > θ_A, min_i d_i < −θ_d, (r_0 > −θ_tip or
//                   max_i d_i > θ_e) (i < N);
//   tip loss: r_0 < −θ_tip and r_1 < −θ_d;
//   overload: the last revolution's mean above a fixed max_*, overload_windows times running.
//
// It catches the same breakages as BreakageDetector, but any drop of the load that the program
// causes (an exit by retraction, a step to a smaller engagement, an interrupted cut, a lower
// feed override) looks like a breakage or a lost tip to it: that is the comparison. Same
// DetectorOutput (its virtual_* fields hold L̄). push() is noexcept and allocates nothing.

#include <optional>

#include "drivecal/detect/breakage_detector.hpp"

namespace drivecal::detect {

struct BaselineDetectorOptions {
  ToothPeriodAccumulatorOptions periods;
  bool use_torque = true;
  bool use_resultant = true;
  double torque_weight = 1.0;
  double resultant_weight = 1.0;
  double min_torque_Nm = 1.0;  // in material when the reference revolution's mean is above
  double min_resultant_N = 100.0;
  double min_spindle_speed_rad_per_s = 10.0;
  double min_valid_fraction = 0.9;
  // θ_A: the range max_i d_i − min_i d_i of the revolution's tooth-period changes d_i
  double breakage_range_threshold = 0.35;
  double breakage_deficit_threshold = 0.25;  // θ_d: and min_i d_i < −θ_d
  // θ_e: and either r_0 > −θ_tip or max_i d_i > θ_e (the double chip of the next tooth)
  double breakage_excess_threshold = 0.35;
  double tip_loss_threshold = 0.6;      // θ_tip
  std::optional<double> max_torque_Nm;  // overload limit (absent: no overload check)
  std::optional<double> max_resultant_N;
  int overload_windows = 3;

  void validate() const;  // InputError naming the field ("baseline.<field>")
};

class BaselineDetector {
 public:
  explicit BaselineDetector(const BaselineDetectorOptions& options = {});

  const DetectorOutput& push(const DetectorSample& sample) noexcept;
  void rearm() noexcept;
  void reset() noexcept;
  const DetectorOutput& output() const noexcept { return out_; }
  const BaselineDetectorOptions& options() const noexcept { return options_; }

 private:
  void evaluate(const DetectorSample& sample) noexcept;
  void raise(EventType type, Channel channel, const DetectorSample& s, int tooth, double value,
             double threshold) noexcept;

  BaselineDetectorOptions options_;
  ToothPeriodAccumulator acc_;
  DetectorOutput out_;
  int tool_ = 0;
  int flutes_ = 0;
  bool latched_[4] = {false, false, false, false};
  int overload_run_ = 0;
};

}  // namespace drivecal::detect
