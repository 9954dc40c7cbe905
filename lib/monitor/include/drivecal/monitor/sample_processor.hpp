#pragma once
// The per-sample stage of the monitor (docs/monitor.md, "Pipeline"): for every scope sample
//
//   force estimation (lib/estimation)  →  tracking on the virtual process (ProcessTracker)
//   →  detectors (lib/detect breakage / baseline / wear, lib/chatter)  →  control window
//   accumulators  →  decimated run-log rows (lib/runlog)  →  validation statistics (F dyn)
//
// Everything is sized in the constructor; process() is noexcept and allocates nothing (tests
// check it with the allocation counter). Events go into an SPSC ring for the control stage;
// every control period a ControlWindow is published for it (a mutex held for the copy only).

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "drivecal/chatter/chatter_detector.hpp"
#include "drivecal/detect/baseline_detector.hpp"
#include "drivecal/detect/breakage_detector.hpp"
#include "drivecal/detect/wear_tracker.hpp"
#include "drivecal/estimation/force_estimator.hpp"
#include "drivecal/monitor/monitor_event.hpp"
#include "drivecal/monitor/monitor_scope.hpp"
#include "drivecal/monitor/process_tracker.hpp"
#include "drivecal/monitor/spsc_ring.hpp"
#include "drivecal/process/process_data.hpp"
#include "drivecal/profile/profile.hpp"
#include "drivecal/runlog/run_log_writer.hpp"

namespace drivecal::monitor {

// The breakage detector as the monitor runs it: lib/detect's defaults with the resultant channel's
// floor at kResultantNoiseFloor_N. The sensorless |F_xy| carries ~100–150 N RMS of noise at 10 kHz
// on virtual-tnc with a refit profile (the compensator's noise gain ~5); below that level the
// force channel is not judged (the spindle torque still is).
inline constexpr double kResultantNoiseFloor_N = 150.0;
detect::BreakageDetectorOptions default_breakage_options();
// The wear tracker likewise (resultant floor kResultantNoiseFloor_N). run_monitor() also turns its
// resultant channel off when a spindle torque is estimated: the mean of |F_xy| of a noisy
// estimate is biased upward (E|F + n| > |F|), the torque is not.
detect::WearTrackerOptions default_wear_options();
// The chatter detector as the monitor runs it (on n ist S): lib/chatter's defaults with both
// thresholds doubled (snr_on 40, forced_ratio_on 0.2). On virtual-tnc, stable cuts gave
// indicators up to 1.6 with the library defaults (afc_steps.nc, 2000 rev/min), scripted chatter
// 34–120.
chatter::ChatterDetectorOptions default_chatter_options();

struct SampleProcessorOptions {
  double sample_rate_hz = 10000.0;  // the scope rate; must be the profile's
  // The spindle (profile "spindle" section or the command line); absent: no spindle torque.
  std::optional<estimation::SpindleParameters> spindle;
  estimation::AxisEstimatorOptions axis;
  // ProcessTrackerOptions::estimate_delay_s is set from the estimator's compensated delay
  // unless this is given.
  std::optional<double> estimate_delay_s;
  double max_path_deviation_m = 2e-3;
  // The detectors' options with the monitor's defaults (above):
  // floors and thresholds set for the sensorless estimate's noise.
  detect::BreakageDetectorOptions breakage = default_breakage_options();
  detect::BaselineDetectorOptions baseline;
  detect::WearTrackerOptions wear = default_wear_options();
  bool chatter_enabled = true;
  // sample_rate_hz and channels are set by the processor (1: the spindle speed n ist S).
  chatter::ChatterDetectorOptions chatter = default_chatter_options();
  double signals_rate_hz = 1000.0;  // /signals rows (decimated by boxcar means)
  double control_period_s = 0.1;    // ControlWindow period
  // Time constant of the live path speed (position difference quotient), s.
  double path_speed_time_constant_s = 0.02;
  std::size_t event_ring = 256;

  void validate(const std::string& where = "monitor options") const;
};

// What the control stage gets every control period (published by the processing thread).
struct ControlWindow {
  std::uint64_t sequence = 0;  // windows since start (0: none yet)
  double t_s = 0.0;            // time of the window's last sample
  std::int64_t block_number = 0;
  int tool = 0;
  bool located = false;         // the live state is known
  std::size_t state_index = 0;  // the state at the cutter now (for the lookahead)
  bool aligned_found = false;   // the state the window's estimate belongs to
  std::size_t aligned_index = 0;
  bool has_resultant = false;
  // The controlled "peak resultant": where the aligned virtual states cut (|mean F_xy| of the
  // states > 20 N), level_ratio · their mean peak_resultant_N, with level_ratio = |Σ F_xy
  // estimated| / |Σ mean_force_xy virtual| over the whole tooth periods of the window (vector
  // means: zero-mean noise and vibration average out), Σ F_xy estimated from the uncompensated
  // estimate with its inertial term at the exact mean acceleration (close_window); else (air)
  // |Σ F_xy estimated| / samples. mean_resultant_N likewise.
  double peak_resultant_N = 0.0;
  double raw_peak_resultant_N = 0.0;  // mean of the revolution peaks of |F_xy| in the window
  double level_ratio = 0.0;           // NaN in air
  double mean_resultant_N = 0.0;      // see above
  bool has_torque = false;
  double mean_torque_Nm = 0.0;
  double feed_ratio = 1.0;    // live path speed / virtual path speed (f_t,actual / f_t,virtual)
  std::uint64_t samples = 0;  // samples processed since start
};

// Validation against the control's dynamometer / true torque (when it has them), over samples
// whose aligned virtual state is engaged (docs/monitor.md, "Validation").
struct ValidationStats {
  std::uint64_t samples = 0;
  double feed_peak_N = 0.0;       // max |F_dyn · d| (d the path direction)
  double feed_rms_error_N = 0.0;  // compensated estimate vs the dynamometer delayed by τ_c
  double feed_rms_error_uncompensated_N = 0.0;
  double feed_nrms = 0.0;  // rms error / peak
  double feed_nrms_uncompensated = 0.0;
  // The same comparison on the band the estimate claims (docs/monitor.md, "Validation"): the
  // estimate's and the delayed dynamometer's X/Y components through one 4th-order Butterworth
  // low-pass at band_limit_hz = the lower of the X and Y profiles' validation.bandwidth_hz; peak
  // and errors of the filtered signals. band_limit_hz = 0 (and the rest 0): no bandwidth known.
  double band_limit_hz = 0.0;
  double feed_peak_band_limited_N = 0.0;
  double feed_rms_error_band_limited_N = 0.0;
  double feed_rms_error_uncompensated_band_limited_N = 0.0;
  double feed_nrms_band_limited = 0.0;
  double feed_nrms_uncompensated_band_limited = 0.0;
  std::uint64_t torque_samples = 0;
  double torque_peak_Nm = 0.0;
  double torque_rms_error_Nm = 0.0;
  double torque_nrms = 0.0;
};

struct ProcessorStats {
  std::uint64_t samples = 0;
  std::uint64_t invalid_samples = 0;  // the estimator refused a value (not finite)
  std::uint64_t gaps = 0;             // after_gap samples (resets)
  std::uint64_t located = 0;          // samples whose state was found
  std::uint64_t off_path = 0;
  std::uint64_t unknown_block = 0;
  std::uint64_t events = 0;
  std::uint64_t events_dropped = 0;  // event ring full
  std::uint64_t log_rows_dropped = 0;
  std::uint64_t breakage_judged = 0;  // revolutions the breakage detector judged
  std::uint64_t breakage_windows = 0;
  // Completed tooth periods per detect::SkipReason (index kNone: judged), for the summary's
  // account of why revolutions were not judged.
  std::array<std::uint64_t, detect::kSkipReasonCount> breakage_skips{};
};

class SampleProcessor {
 public:
  // Builds the estimator (InputError naming the profile field), the tracker, the detectors.
  // `log` may be null; otherwise the processor pushes /signals and /events rows to it (the
  // tables of runlog::signals_table() and events_table(), plus the columns of extra_signal_
  // columns()). `data` and `log` must outlive the processor.
  SampleProcessor(const profile::Profile& profile, const process::ProcessData& data,
                  const SampleProcessorOptions& options, runlog::RunLogWriter* log = nullptr,
                  const std::string& profile_source = "profile");

  // One scope sample. noexcept, no allocation.
  void process(const RawSample& sample) noexcept;

  // The newest control window (any thread; a copy).
  ControlWindow latest_window() const noexcept;
  // Events for the control stage (consumer: one thread).
  SpscRing<MonitorEvent>& events() noexcept { return events_; }
  // Pushes an event from the processing thread's side (and logs it). noexcept.
  void emit(const MonitorEvent& event) noexcept;

  // The override in effect (read back by the control stage), logged in /signals.
  void set_effective_override(double fraction) noexcept {
    effective_override_.store(fraction, std::memory_order_relaxed);
  }

  const estimation::ForceEstimator& estimator() const noexcept { return estimator_; }
  const ProcessTracker& tracker() const noexcept { return tracker_; }
  const ProcessorStats& stats() const noexcept { return stats_; }
  // The wear tracker's tool states (read once processing has stopped).
  std::span<const detect::ToolWearState> wear_states() const noexcept { return wear_.tools(); }
  ValidationStats validation() const noexcept;
  bool has_spindle_torque() const noexcept { return has_spindle_; }
  double estimate_delay_s() const noexcept { return delay_s_; }
  const detect::DetectorOutput& breakage_output() const noexcept { return breakage_.output(); }
  const estimation::ForceEstimate& last_estimate() const noexcept { return *last_estimate_; }
  // Scope time of the first sample seen in each block of the program (by block index); NaN for
  // blocks not reached. Written by the processing thread: read it after the run.
  const std::vector<double>& block_first_seen_t_s() const noexcept { return block_first_t_s_; }
  // Extra /signals columns the processor writes beyond runlog::signals_table()'s.
  static std::vector<runlog::Column> extra_signal_columns();

 private:
  void log_signals(const RawSample& s, const estimation::ForceEstimate& e,
                   const TrackedState& t) noexcept;
  void close_window(const RawSample& s) noexcept;
  double band_limit(std::size_t channel, double x) noexcept;  // one step of the low-pass
  void push_detection(const detect::DetectionEvent& e, EventSource source) noexcept;

  const process::ProcessData* data_;
  SampleProcessorOptions options_;
  estimation::ForceEstimator estimator_;
  double delay_s_ = 0.0;
  ProcessTracker tracker_;
  detect::BreakageDetector breakage_;
  detect::BaselineDetector baseline_;
  detect::WearTracker wear_;
  std::unique_ptr<chatter::ChatterDetector> chatter_;
  double chatter_window_s_ = 0.0, last_unsteady_t_s_ = -1e9;
  double transient_until_t_s_ = -1e9;
  // Motor velocities of the last revolution (at most kLongestMeanRevolution_s), for the
  // revolution mean of the inertial force (with inertia_force_per_acceleration_).
  std::vector<std::array<double, 3>> revolution_velocity_ring_;
  std::size_t revolution_velocity_head_ = 0, revolution_velocity_count_ = 0;
  // Re-arming of the baseline detector after its alarms (unwrapped spindle angle).
  bool baseline_rearm_pending_ = false;
  double baseline_rearm_at_rad_ = 0.0;
  std::array<double, 3> force_per_torque_{};
  bool has_spindle_ = false;
  SpscRing<MonitorEvent> events_;
  runlog::RunLogWriter* log_;
  runlog::TableId signals_table_ = 0, events_table_ = 0;
  std::vector<double> signal_row_, signal_sum_;
  std::array<std::size_t, 32> signal_column_{};
  std::vector<double> event_row_;
  std::array<std::size_t, 8> event_column_{};
  std::size_t decimation_ = 10, decimation_count_ = 0;
  const estimation::ForceEstimate* last_estimate_ = nullptr;
  std::atomic<double> effective_override_{1.0};

  // Spindle angle (unwrapped) and revolutions.
  bool have_angle_ = false;
  double last_angle_rad_ = 0.0, unwrapped_rad_ = 0.0, revolution_start_rad_ = 0.0;
  double revolution_peak_N_ = 0.0;
  // Live path speed.
  bool have_position_ = false;
  Eigen::Vector3d last_position_m_ = Eigen::Vector3d::Zero();
  double path_speed_m_per_s_ = 0.0, path_alpha_ = 0.0, last_feed_ratio_ = 1.0;
  // Control window.
  std::size_t window_samples_ = 1000, window_count_ = 0;
  double window_resultant_sum_ = 0.0, window_torque_sum_ = 0.0, window_peak_sum_ = 0.0;
  double window_max_resultant_ = 0.0;
  // The control window's level (close_window): sums since the window began, and as they were at
  // the window's start and at its first and latest tooth-period boundary. The level is formed
  // over the whole tooth periods between those boundaries: the estimate's force varies over a
  // tooth period, the virtual states' mean force does not, so a fractional tooth period in the
  // window biases the measured level (100 ms = 13⅓ tooth periods at 2000 rev/min, four flutes:
  // ±2–4 % per window).
  struct LevelSums {
    Eigen::Vector2d force = Eigen::Vector2d::Zero();          // Σ F_xy estimated, N
    Eigen::Vector2d virtual_force = Eigen::Vector2d::Zero();  // Σ mean F_xy of the aligned states
    double virtual_peak = 0.0, virtual_mean = 0.0;            // Σ peak / mean |F_xy| virtual
    std::array<double, 3> inertia{};  // Σ J_e·â·η·2π/l per axis (the estimator's inertial force)
    std::array<double, 3> velocity{};  // Ω here, moving average over window_velocity_ring_
    bool velocity_valid = false;
    double samples = 0.0;
  };
  LevelSums level_, level_start_, level_first_, level_last_;
  int level_boundaries_ = 0;      // tooth-period boundaries in the window so far
  double last_gap_t_s_ = -1e9;    // the latest after_gap sample (the estimator was reset)
  double tooth_start_rad_ = 0.0;  // unwrapped angle of the current tooth period's start
  // J_e·η·2π/l per axis (N per rad/s²), and the motor velocity's moving average for the window's
  // inertial correction (close_window).
  std::array<double, 3> inertia_force_per_acceleration_{};
  std::vector<std::array<double, 3>> window_velocity_ring_;
  std::array<double, 3> window_velocity_sum_{};
  std::size_t window_velocity_count_ = 0;
  int window_revolutions_ = 0;
  std::uint64_t window_sequence_ = 0;
  mutable std::mutex window_mutex_;  // held for the copy only (10 Hz)
  ControlWindow window_;
  // Validation: the dynamometer and true torque delayed by the estimate's lag.
  std::vector<std::array<double, 3>> dyn_ring_;
  std::size_t dyn_mask_ = 0, delay_samples_ = 0;
  // The validation's delay of the dynamometer per feed axis (X, Y): each axis's own estimate delay
  // τ_c (a profile whose X and Y compensators differ in bandwidth has two), and the longer one.
  std::array<std::size_t, 2> axis_delay_samples_{};
  std::size_t validation_delay_samples_ = 0;
  std::uint64_t dyn_count_ = 0;
  double sum_err2_ = 0.0, sum_err2_unc_ = 0.0, sum_torque_err2_ = 0.0;
  // Band-limited validation: a cascade of two biquads (direct form II transposed) per channel;
  // channels: estimate x/y, uncompensated x/y, delayed dynamometer x/y.
  struct Biquad {
    double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
  };
  static constexpr std::size_t kBandChannels = 6;
  std::array<Biquad, 2> band_sections_{};
  std::array<std::array<std::array<double, 2>, 2>, kBandChannels> band_state_{};
  std::uint64_t band_count_ = 0;  // samples through the filter since the last reset
  std::uint64_t band_settle_samples_ = 0;
  double sum_band_err2_ = 0.0, sum_band_err2_unc_ = 0.0;
  std::uint64_t band_samples_ = 0;
  ValidationStats validation_;
  ProcessorStats stats_;
  std::vector<double> block_first_t_s_;
  int tool_ = 0, flutes_ = 0;
};

}  // namespace drivecal::monitor
