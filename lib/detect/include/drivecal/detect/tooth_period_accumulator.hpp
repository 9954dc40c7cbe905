#pragma once
// Tooth-period aggregates of the measured and the virtual load, cut by the measured spindle
// angle (docs/detection.md, "Tooth periods"). Shared by the detectors and the wear tracker.
//
// The unwrapped spindle angle φ is cut into B bins per tooth period (N·B per revolution). Every
// sample adds its measured torque/resultant, the virtual reference at the sample's override and
// the reference's flags to the bin it falls in. Tooth periods are groups of B consecutive bins;
// where a period starts is chosen from the data: at the bin boundary where the tooth-averaged
// load profile of the last revolution is smallest (the gap between two teeth's passes), so that
// each period holds one whole tooth pass whatever the lag of the estimate and the angle origin.
// The phase is chosen again at every boundary, for the next one (hysteresis: phase_hysteresis),
// and a period is B/2 + 1 … 3B/2 bins long while the phase moves.
// push() reports when a period ended; periods are then available newest first.
//
// push() is noexcept and allocates nothing (storage is sized in the constructor).

#include <cstdint>
#include <vector>

#include "drivecal/detect/detector_sample.hpp"

namespace drivecal::detect {

struct ToothPeriodAccumulatorOptions {
  int bins_per_tooth = 8;  // B, 1 … kMaxBinsPerTooth
  // A gap in t_s longer than this (lost samples, reconnection) restarts the accumulation.
  double max_gap_s = 0.005;
  // Relative improvement of the profile cost needed to move the period boundary (hysteresis
  // against noise moving it back and forth).
  double phase_hysteresis = 0.1;

  void validate(const char* where) const;  // InputError naming `where`.<field>
};

// Aggregates of one tooth period (means over its samples).
struct ToothPeriod {
  int samples = 0;                    // samples in the period
  int torque_samples = 0;             // of which with a valid torque
  int resultant_samples = 0;          // of which with a valid resultant
  int empty_bins = 0;                 // bins without a sample (a jump in angle)
  double measured_torque_Nm = 0.0;    // mean of the valid samples (0 if none)
  double measured_resultant_N = 0.0;  // mean of the valid samples (0 if none)
  double virtual_torque_Nm = 0.0;     // mean of VirtualReference::torque_at(override)
  double virtual_resultant_N = 0.0;
  double virtual_torque_min_Nm = 0.0, virtual_torque_max_Nm = 0.0;
  double virtual_resultant_min_N = 0.0, virtual_resultant_max_N = 0.0;
  bool all_located = false;  // every sample had a located reference
  bool all_engaged = false;  // every sample's reference was engaged
  bool any_held = false;     // a sample had DetectorSample::hold (the caller paused judging)
  // Every sample had a lookahead that was engaged (VirtualReference::ahead_*), and the smallest
  // lookahead loads (at the override).
  bool ahead_engaged = false;
  double ahead_min_torque_Nm = 0.0, ahead_min_resultant_N = 0.0;
  double min_speed_rad_per_s = 0.0;
  double t_start_s = 0.0, t_end_s = 0.0;  // first and last sample
  int tooth = 0;                          // period index in the spindle angle frame, 0 … N−1
};

class ToothPeriodAccumulator {
 public:
  static constexpr int kMaxBinsPerTooth = 16;
  // Periods kept (newest first): enough for three revolutions and a guard of a few periods.
  static constexpr int kMaxPeriods = 3 * kMaxFlutes + 4;

  explicit ToothPeriodAccumulator(const ToothPeriodAccumulatorOptions& options = {});

  // Adds one sample; `torque_offset_Nm` is subtracted from its torque (an idle level). Returns
  // true when this sample started a new tooth period: periods() then holds the completed ones.
  // A sample with flutes outside 1 … kMaxFlutes or a non-finite angle restarts and returns false.
  bool push(const DetectorSample& sample, double torque_offset_Nm) noexcept;

  // Completed periods available now (after a true push), at most kMaxPeriods.
  int available() const noexcept { return available_periods_; }
  // Period by age: 0 is the newest completed period; age < available().
  const ToothPeriod& period(int age) const noexcept { return periods_[age]; }
  int flutes() const noexcept { return flutes_; }
  int bins_per_tooth() const noexcept { return bins_per_tooth_; }
  // Completed periods since the last restart (counts every boundary).
  std::int64_t period_count() const noexcept { return period_count_; }
  std::int64_t restarts() const noexcept { return restarts_; }

  void reset() noexcept;

 private:
  struct Bin {
    int samples = 0, torque_samples = 0, resultant_samples = 0;
    double torque_sum = 0.0, resultant_sum = 0.0;
    double virtual_torque_sum = 0.0, virtual_resultant_sum = 0.0;
    double vt_min = 0.0, vt_max = 0.0, vr_min = 0.0, vr_max = 0.0;
    bool all_located = true, all_engaged = true, ahead_engaged = true, any_held = false;
    double ahead_t = 0.0, ahead_r = 0.0;
    double min_speed = 0.0;
    double t_start = 0.0, t_end = 0.0;
    std::int64_t index = 0;  // global bin index g = floor(φ / Δ_bin)
  };

  void restart(const DetectorSample& sample) noexcept;
  void close_bin() noexcept;
  void open_bin(std::int64_t index) noexcept;
  void add_to_bin(const DetectorSample& sample, double torque_offset_Nm) noexcept;
  int choose_boundary() noexcept;
  void build_periods(std::int64_t next_bin) noexcept;
  const Bin& bin_at(std::int64_t index) const noexcept;

  ToothPeriodAccumulatorOptions options_;
  int bins_per_tooth_ = 8;
  int flutes_ = 0;
  int bins_per_rev_ = 0;
  double bin_angle_rad_ = 0.0;
  bool started_ = false;
  double last_angle_rad_ = 0.0;
  double phi_rad_ = 0.0;  // unwrapped angle (absolute increments)
  double last_t_s_ = 0.0;
  std::vector<Bin> ring_;  // closed bins by global index modulo capacity
  Bin current_;
  std::int64_t first_bin_ = 0;    // first bin since the restart
  std::int64_t closed_bins_ = 0;  // number of closed bins since the restart
  int boundary_ = 0;              // chosen boundary phase b* in 0 … B−1
  std::vector<double> profile_;   // B entries
  std::vector<ToothPeriod> periods_;
  int available_periods_ = 0;
  std::int64_t period_count_ = 0;
  std::int64_t restarts_ = 0;
  std::int64_t next_boundary_bin_ = 0;  // global bin index where the next period begins
};

}  // namespace drivecal::detect
