#include "drivecal/monitor/sample_processor.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/standard_tables.hpp"

namespace drivecal::monitor {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Below this virtual path speed the live/virtual speed ratio is not formed (standstill, dwell).
constexpr double kMinPathSpeed_m_per_s = 0.5e-3;
// |mean F_xy| of the virtual states above which the window's load level is measured as the ratio
// of the mean force vectors (below: air, the magnitude of the measured mean force vector).
constexpr double kMinVirtualForceForShape_N = 20.0;
// Chatter judgement: the virtual load is steady when it changes by at most this fraction over
// this many states (5 ms each by default).
constexpr double kSteadyChange = 0.05;
constexpr std::size_t kSteadyLagStates = 4;
// Motion transients (see process()): an axis's inertial force averaged over the last spindle
// revolution above the larger of kMotionTransientForce_N and kMotionTransientLoadFraction of the
// virtual mean resultant, or a change of the programmed path velocity vector above this between
// the aligned state and kTransientLookStates states past the live one; the judgements pause for
// the hold time after the last one. The estimate's error in a transient, J_e·(a − â), is at most
// the inertial force itself: below 10 % of the load it cannot reach the breakage detector's
// smallest threshold (θ_d = 25 % of the load, docs/detection.md).
constexpr double kMotionTransientForce_N = 30.0;
constexpr double kMotionTransientLoadFraction = 0.1;
// The revolution mean of the inertial force needs the motor velocities of one revolution: kept for
// revolutions up to this long (slower spindles: the mean over this time).
constexpr double kLongestMeanRevolution_s = 0.7;
constexpr double kMaxPathVelocityChange_m_per_s = 0.5e-3;
constexpr std::size_t kTransientLookStates = 4;
constexpr double kMotionTransientHold_s = 0.15;
// Revolutions after a baseline alarm until the baseline detector is re-armed.
constexpr double kBaselineRearmRevolutions = 3.0;
// The control window's inertial correction (close_window) takes the motor velocity at the span's
// ends as its moving average over this long: short, because a trailing average lags by half its
// length, and at a corner (1–2 kN of inertial force for ~20 ms) every ms of lag at an end is
// ~15 N on the window's mean. The velocity ripple of the cutting forces is negligible here
// (±200 N at the tooth frequency moves 1.5 t of axis by ~0.2 mm/s: ~3 N on a 100 ms mean).
constexpr double kWindowVelocityAverage_s = 0.0003;
// After a gap in the stream (the estimator restarts) the control windows within this long after
// the window that holds the gap carry no measurement.
constexpr double kGapSettle_s = 0.05;
// Validation ring: longest estimate delay handled, samples.
constexpr std::size_t kValidationRing = 4096;
// Band-limited validation: Q of the two sections of a 4th-order Butterworth low-pass
// (1/(2 cos(π/8)), 1/(2 cos(3π/8))), and the settling time after a reset in periods of the corner.
constexpr std::array<double, 2> kButterworth4Q = {0.54119610014619701, 1.3065629648763766};
constexpr double kBandSettlePeriods = 5.0;

// /signals columns the processor fills, in this order (standard ones first, then extras).
enum SignalColumn : std::size_t {
  kTime,
  kBlock,
  kTool,
  kX,
  kY,
  kZ,
  kSpindleSpeed,
  kSpindleAngle,
  kForceX,
  kForceY,
  kForceZ,
  kForceXUnc,
  kForceYUnc,
  kResultant,
  kSpindleTorque,
  kDynX,
  kDynY,
  kTrueTorque,
  kVirtualResultant,
  kVirtualTorque,
  kVirtualEngaged,
  kOverride,
  kStateIndex,
  kTrackStatus,
  kFeedRatio,
  kSignalColumnCount
};
constexpr std::array<std::string_view, kSignalColumnCount> kSignalColumnNames = {
    "time",
    "block",
    "tool",
    "x",
    "y",
    "z",
    "spindle_speed",
    "spindle_angle",
    "force_x",
    "force_y",
    "force_z",
    "force_x_uncompensated",
    "force_y_uncompensated",
    "resultant_xy",
    "spindle_torque",
    "dyn_force_x",
    "dyn_force_y",
    "true_spindle_torque",
    "virtual_resultant",
    "virtual_torque",
    "virtual_engaged",
    "override",
    "state_index",
    "track_status",
    "feed_ratio"};
// Averaged over the decimation window (the others are the window's last sample).
constexpr std::array<SignalColumn, 11> kAveraged = {
    kForceX,        kForceY, kForceZ, kForceXUnc,  kForceYUnc,   kResultant,
    kSpindleTorque, kDynX,   kDynY,   kTrueTorque, kSpindleSpeed};

enum EventColumn : std::size_t { kEvTime, kEvBlock, kEvX, kEvY, kEvZ, kEvTool, kEvTooth, kEvValue };
constexpr std::array<std::string_view, 8> kEventColumnNames = {"time", "block", "x",     "y",
                                                               "z",    "tool",  "tooth", "value"};

estimation::ForceEstimatorOptions estimator_options(const SampleProcessorOptions& o) {
  estimation::ForceEstimatorOptions e;
  e.axis_names = {"X", "Y", "Z"};
  e.sample_rate_hz = o.sample_rate_hz;
  e.axis = o.axis;
  e.spindle = o.spindle;
  return e;
}

double mean_delay_s(const estimation::ForceEstimator& e) {
  return 0.5 * (e.axis(0).compensated_delay_s() + e.axis(1).compensated_delay_s());
}

ProcessTrackerOptions tracker_options(const SampleProcessorOptions& o, double delay_s) {
  ProcessTrackerOptions t;
  t.sample_rate_hz = o.sample_rate_hz;
  t.estimate_delay_s = delay_s;
  t.max_delay_s = std::max(0.1, 2.0 * delay_s);
  t.max_path_deviation_m = o.max_path_deviation_m;
  return t;
}

chatter::ChatterDetectorOptions chatter_options(const SampleProcessorOptions& o) {
  chatter::ChatterDetectorOptions c = o.chatter;
  c.sample_rate_hz = o.sample_rate_hz;
  c.channels = 1;  // n ist S: docs/chatter.md, "What the monitor feeds it"
  return c;
}

MonitorEventKind kind_of(detect::EventType type) noexcept {
  switch (type) {
    case detect::EventType::kToothBreakage:
      return MonitorEventKind::kToothBreakage;
    case detect::EventType::kTipLoss:
      return MonitorEventKind::kTipLoss;
    case detect::EventType::kOverload:
      return MonitorEventKind::kOverload;
    case detect::EventType::kWearLimit:
      return MonitorEventKind::kWearLimit;
  }
  return MonitorEventKind::kOverload;
}

}  // namespace

detect::BreakageDetectorOptions default_breakage_options() {
  detect::BreakageDetectorOptions o;
  o.resultant_floor_N = kResultantNoiseFloor_N;
  return o;
}

detect::WearTrackerOptions default_wear_options() {
  detect::WearTrackerOptions o;
  o.resultant_floor_N = kResultantNoiseFloor_N;
  return o;
}

chatter::ChatterDetectorOptions default_chatter_options() {
  chatter::ChatterDetectorOptions o;
  o.snr_on *= 2.0;
  o.forced_ratio_on *= 2.0;
  return o;
}

void SampleProcessorOptions::validate(const std::string& where) const {
  if (!(sample_rate_hz > 0.0 && sample_rate_hz <= 1e6)) {
    throw InputError("must be in (0, 1e6] Hz", where + ".sample_rate_hz");
  }
  if (!(signals_rate_hz > 0.0 && signals_rate_hz <= sample_rate_hz)) {
    throw InputError("must be in (0, sample_rate_hz]", where + ".signals_rate_hz");
  }
  if (!(control_period_s >= 0.01 && control_period_s <= 1.0)) {
    throw InputError("must be in [0.01, 1] s", where + ".control_period_s");
  }
  if (!(path_speed_time_constant_s > 0.0 && path_speed_time_constant_s <= 1.0)) {
    throw InputError("must be in (0, 1] s", where + ".path_speed_time_constant_s");
  }
  if (estimate_delay_s && !(*estimate_delay_s >= 0.0 && *estimate_delay_s <= 0.2)) {
    throw InputError("must be in [0, 0.2] s", where + ".estimate_delay_s");
  }
  if (!(max_path_deviation_m > 0.0)) {
    throw InputError("must be > 0", where + ".max_path_deviation_m");
  }
  if (event_ring < 8) throw InputError("must be >= 8", where + ".event_ring");
}

std::vector<runlog::Column> SampleProcessor::extra_signal_columns() {
  return {{"state_index", "1"}, {"track_status", "1"}, {"feed_ratio", "1"}};
}

SampleProcessor::SampleProcessor(const profile::Profile& profile, const process::ProcessData& data,
                                 const SampleProcessorOptions& options, runlog::RunLogWriter* log,
                                 const std::string& profile_source)
    : data_(&data),
      options_((options.validate(), options)),
      estimator_(profile, estimator_options(options), nullptr, profile_source),
      delay_s_(options.estimate_delay_s.value_or(mean_delay_s(estimator_))),
      tracker_(data, tracker_options(options, delay_s_)),
      breakage_(options.breakage),
      baseline_(options.baseline),
      wear_(options.wear),
      has_spindle_(options.spindle.has_value()),
      events_(options.event_ring),
      log_(log) {
  if (options_.chatter_enabled) {
    chatter_ = std::make_unique<chatter::ChatterDetector>(chatter_options(options_));
    chatter_window_s_ = chatter_->options().window_samples / options_.sample_rate_hz;
  }
  for (int a = 0; a < 3; ++a) {
    force_per_torque_[a] = estimator_.axis(a).force_per_torque_N_per_Nm();
    inertia_force_per_acceleration_[static_cast<std::size_t>(a)] =
        estimator_.axis(a).inertia_kgm2() * force_per_torque_[a];
  }
  revolution_velocity_ring_.assign(
      static_cast<std::size_t>(std::ceil(kLongestMeanRevolution_s * options_.sample_rate_hz)) + 2,
      {0.0, 0.0, 0.0});
  window_velocity_ring_.assign(
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(kWindowVelocityAverage_s *
                                                                    options_.sample_rate_hz))),
      {0.0, 0.0, 0.0});
  tool_ = data.header.tool.id;
  flutes_ = data.header.tool.flutes;
  decimation_ = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(options_.sample_rate_hz / options_.signals_rate_hz)));
  window_samples_ = std::max<std::size_t>(
      1,
      static_cast<std::size_t>(std::lround(options_.control_period_s * options_.sample_rate_hz)));
  path_alpha_ =
      1.0 - std::exp(-1.0 / (options_.path_speed_time_constant_s * options_.sample_rate_hz));
  delay_samples_ = tracker_.delay_samples();
  for (int a = 0; a < 2; ++a) {
    axis_delay_samples_[a] = static_cast<std::size_t>(
        std::lround(estimator_.axis(a).compensated_delay_s() * options_.sample_rate_hz));
  }
  validation_delay_samples_ = std::max(axis_delay_samples_[0], axis_delay_samples_[1]);
  if (std::max(delay_samples_, validation_delay_samples_) + 1 >= kValidationRing) {
    throw InputError("the estimate's delay is longer than the validation ring",
                     "monitor options.estimate_delay_s");
  }
  block_first_t_s_.assign(data.blocks.size(), std::nan(""));
  dyn_ring_.assign(kValidationRing, {0.0, 0.0, 0.0});
  dyn_mask_ = kValidationRing - 1;
  // Band limit of the validation: the lower validated bandwidth of the feed axes X and Y.
  const double band_hz = std::min(profile.axis("X").validation.bandwidth_hz,
                                  profile.axis("Y").validation.bandwidth_hz);
  if (band_hz > 0.0 && band_hz < 0.5 * options_.sample_rate_hz) {
    validation_.band_limit_hz = band_hz;
    // Bilinear transform with the corner pre-warped: K = tan(π f_c / f_s).
    const double K = std::tan(std::numbers::pi * band_hz / options_.sample_rate_hz);
    for (std::size_t q = 0; q < 2; ++q) {
      const double n = 1.0 / (1.0 + K / kButterworth4Q[q] + K * K);
      Biquad& b = band_sections_[q];
      b.b0 = K * K * n;
      b.b1 = 2.0 * b.b0;
      b.b2 = b.b0;
      b.a1 = 2.0 * (K * K - 1.0) * n;
      b.a2 = (1.0 - K / kButterworth4Q[q] + K * K) * n;
    }
    band_settle_samples_ = static_cast<std::uint64_t>(
        std::ceil(kBandSettlePeriods * options_.sample_rate_hz / band_hz));
  }
  if (log_ != nullptr) {
    signals_table_ = log_->table(runlog::kSignalsTable);
    for (std::size_t c = 0; c < kSignalColumnCount; ++c) {
      signal_column_[c] = log_->column(signals_table_, kSignalColumnNames[c]);
    }
    signal_row_.assign(log_->spec(signals_table_).columns.size(), 0.0);
    signal_sum_.assign(kSignalColumnCount, 0.0);
    events_table_ = log_->table(runlog::kEventsTable);
    for (std::size_t c = 0; c < kEventColumnNames.size(); ++c) {
      event_column_[c] = log_->column(events_table_, kEventColumnNames[c]);
    }
    event_row_.assign(log_->spec(events_table_).columns.size(), 0.0);
  }
}

ControlWindow SampleProcessor::latest_window() const noexcept {
  std::lock_guard<std::mutex> lock(window_mutex_);
  return window_;
}

ValidationStats SampleProcessor::validation() const noexcept {
  ValidationStats v = validation_;
  if (v.samples > 0) {
    const double n = static_cast<double>(v.samples);
    v.feed_rms_error_N = std::sqrt(sum_err2_ / n);
    v.feed_rms_error_uncompensated_N = std::sqrt(sum_err2_unc_ / n);
    if (v.feed_peak_N > 0.0) {
      v.feed_nrms = v.feed_rms_error_N / v.feed_peak_N;
      v.feed_nrms_uncompensated = v.feed_rms_error_uncompensated_N / v.feed_peak_N;
    }
  }
  if (band_samples_ > 0) {
    const double n = static_cast<double>(band_samples_);
    v.feed_rms_error_band_limited_N = std::sqrt(sum_band_err2_ / n);
    v.feed_rms_error_uncompensated_band_limited_N = std::sqrt(sum_band_err2_unc_ / n);
    if (v.feed_peak_band_limited_N > 0.0) {
      v.feed_nrms_band_limited = v.feed_rms_error_band_limited_N / v.feed_peak_band_limited_N;
      v.feed_nrms_uncompensated_band_limited =
          v.feed_rms_error_uncompensated_band_limited_N / v.feed_peak_band_limited_N;
    }
  }
  if (v.torque_samples > 0) {
    v.torque_rms_error_Nm = std::sqrt(sum_torque_err2_ / static_cast<double>(v.torque_samples));
    if (v.torque_peak_Nm > 0.0) v.torque_nrms = v.torque_rms_error_Nm / v.torque_peak_Nm;
  }
  return v;
}

void SampleProcessor::emit(const MonitorEvent& event) noexcept {
  ++stats_.events;
  if (!events_.push(event)) ++stats_.events_dropped;
  if (log_ == nullptr) return;
  event_row_[event_column_[kEvTime]] = event.t_s;
  event_row_[event_column_[kEvBlock]] = static_cast<double>(event.block_number);
  event_row_[event_column_[kEvX]] = event.position_m.x() * 1e3;
  event_row_[event_column_[kEvY]] = event.position_m.y() * 1e3;
  event_row_[event_column_[kEvZ]] = event.position_m.z() * 1e3;
  event_row_[event_column_[kEvTool]] = event.tool;
  event_row_[event_column_[kEvTooth]] = event.tooth;
  event_row_[event_column_[kEvValue]] = event.value;
  const std::string_view texts[] = {to_string(event.kind), to_string(event.source)};
  if (!log_->push(events_table_, event_row_, texts)) ++stats_.log_rows_dropped;
}

void SampleProcessor::push_detection(const detect::DetectionEvent& e, EventSource source) noexcept {
  MonitorEvent m;
  m.kind = kind_of(e.type);
  m.source = source;
  m.t_s = e.t_s;
  m.block_number = e.block_number;
  m.position_m = e.position_m;
  m.tool = e.tool;
  m.tooth = e.tooth;
  m.value = e.value;
  m.threshold = e.threshold;
  emit(m);
}

void SampleProcessor::process(const RawSample& s) noexcept {
  ++stats_.samples;
  if (s.after_gap) {
    ++stats_.gaps;
    estimator_.reset();
    tracker_.reset();
    breakage_.reset();
    baseline_.reset();
    baseline_rearm_pending_ = false;
    if (chatter_) chatter_->reset();
    have_angle_ = false;
    have_position_ = false;
    revolution_velocity_count_ = 0;
    window_velocity_count_ = 0;
    window_velocity_sum_ = {};
    level_start_.velocity_valid = false;
    level_boundaries_ = 0;
    last_gap_t_s_ = s.t_s;
    dyn_count_ = 0;
    band_count_ = 0;
    band_state_ = {};
  }
  const double T = 1.0 / options_.sample_rate_hz;

  // ---- estimation (eqs. 1, 2, 5) ----
  estimation::ScopeSample in;
  for (std::size_t a = 0; a < 3; ++a) {
    in.axes[a].current_A = s.current_A[a];
    in.axes[a].velocity_rad_per_s = s.velocity_rad_per_s[a];
    in.position[a] = s.position_m[a] * 1e3;
  }
  in.spindle.current_A = s.spindle_current_A;
  in.spindle.velocity_rad_per_s = s.spindle_speed_rad_per_s;
  const estimation::ForceEstimate& e = estimator_.step(in);
  last_estimate_ = &e;
  bool valid = true;
  for (int a = 0; a < 3; ++a) valid = valid && e.axes[static_cast<std::size_t>(a)].valid;
  if (!valid) ++stats_.invalid_samples;
  const double resultant_N = std::hypot(e.tool_tip_force_N.x(), e.tool_tip_force_N.y());
  const bool torque_valid = has_spindle_ && e.has_spindle && e.spindle.valid;
  const double torque_Nm = torque_valid ? e.spindle.resisting_torque_Nm : 0.0;

  // ---- tracking ----
  const Eigen::Vector3d p(s.position_m[0], s.position_m[1], s.position_m[2]);
  const TrackedState& t = tracker_.track(s.block_number, p);
  if (t.found) ++stats_.located;
  if (t.off_path) ++stats_.off_path;
  if (t.status == TrackStatus::kUnknownBlock) ++stats_.unknown_block;
  if ((t.status == TrackStatus::kTracking || t.status == TrackStatus::kBlockWithoutStates ||
       t.status == TrackStatus::kOutsideBlock) &&
      t.block_index < block_first_t_s_.size() && std::isnan(block_first_t_s_[t.block_index])) {
    block_first_t_s_[t.block_index] = s.t_s;
  }
  const auto& st = data_->states;

  // ---- spindle angle (unwrapped) ----
  const double omega = std::abs(s.spindle_speed_rad_per_s);
  double angle = s.has_spindle_angle ? s.spindle_angle_rad : last_angle_rad_ + omega * T;
  if (!have_angle_) {
    have_angle_ = true;
    last_angle_rad_ = angle;
    unwrapped_rad_ = 0.0;
    revolution_start_rad_ = 0.0;
    tooth_start_rad_ = 0.0;
    revolution_peak_N_ = 0.0;
  } else {
    double d = angle - last_angle_rad_;
    if (s.has_spindle_angle) d = std::remainder(d, kTwoPi);
    unwrapped_rad_ += std::abs(d);
    last_angle_rad_ = angle;
  }

  // ---- live path speed and feed ratio ----
  if (have_position_) {
    const double v = (p - last_position_m_).norm() / T;
    path_speed_m_per_s_ += path_alpha_ * (v - path_speed_m_per_s_);
  } else {
    path_speed_m_per_s_ = 0.0;
    have_position_ = true;
  }
  last_position_m_ = p;
  double feed_ratio = effective_override_.load(std::memory_order_relaxed);
  if (t.aligned_found) {
    const std::size_t i = t.aligned_index;
    const double v_virtual = st.path_velocity_m_per_s[i];
    if (v_virtual > kMinPathSpeed_m_per_s) feed_ratio = path_speed_m_per_s_ / v_virtual;
    const double n_virtual = st.spindle_speed_rad_per_s[i];
    if (n_virtual > 0.0 && omega > 1.0) feed_ratio *= n_virtual / omega;
  }

  last_feed_ratio_ = feed_ratio;

  // ---- detectors ----
  detect::DetectorSample ds;
  ds.t_s = s.t_s;
  ds.block_number = s.block_number;
  ds.position_m = p;
  ds.tool = tool_;
  ds.flutes = flutes_;
  ds.spindle_angle_rad = angle;
  ds.spindle_speed_rad_per_s = omega;
  ds.feed_override = feed_ratio;
  ds.torque_valid = torque_valid;
  ds.torque_Nm = torque_Nm;
  ds.resultant_valid = valid;
  ds.resultant_N = resultant_N;
  if (t.aligned_found) {
    const std::size_t i = t.aligned_index;
    ds.reference.located = true;
    ds.reference.engaged = st.engaged[i] != 0;
    ds.reference.mean_torque_Nm = st.mean_torque_Nm[i];
    ds.reference.mean_resultant_N = st.mean_resultant_N[i];
    ds.reference.torque_gain_Nm_per_m = st.torque_gain_Nm_per_m[i];
    ds.reference.resultant_gain_N_per_m = st.resultant_gain_N_per_m[i];
    ds.reference.feed_per_tooth_m = st.feed_per_tooth_m[i];
  }
  // While chatter is detected the load pattern is the vibration's, not the virtual model's: the
  // breakage and wear judgements pause (hold). The reference keeps its engagement: marking the
  // cut as air would let the idle-torque learner take the cutting torque as the idle level.
  if (chatter_ && chatter_->in_chatter()) ds.hold = true;
  // Motion transients: while an axis accelerates the estimate carries J_e·(a − â) (the 10 Hz
  // differentiator's lag, docs/estimation.md §2), hundreds of N at a direction change. Where an
  // axis's inertial force averaged over the last spindle revolution, J_e·(Ω(t) − Ω(t − T_rev))/
  // T_rev·η·2π/l, or the programmed path velocity (virtual states between the aligned and a
  // little beyond the live one) changes, the judgements pause for kMotionTransientHold_s.
  // The mean over a revolution is blind to the table's vibration at the spindle frequency and its
  // harmonics: a broken tooth shakes the axes once per revolution (hundreds of N of inertial
  // force at 1000 rev/min), and a per-sample criterion would hold the very judgement that must
  // report it, for as long as the cut lasts.
  bool transient = false;
  {
    const std::size_t capacity = revolution_velocity_ring_.size();
    revolution_velocity_head_ = (revolution_velocity_head_ + 1) % capacity;
    for (std::size_t a = 0; a < 3; ++a)
      revolution_velocity_ring_[revolution_velocity_head_][a] = s.velocity_rad_per_s[a];
    if (revolution_velocity_count_ < capacity) ++revolution_velocity_count_;
    const double per_revolution =
        omega > 0.0 ? kTwoPi / (omega * T) : static_cast<double>(capacity);
    const std::size_t m = std::min<std::size_t>(
        revolution_velocity_count_ - 1,
        static_cast<std::size_t>(
            std::clamp(std::round(per_revolution), 1.0, static_cast<double>(capacity - 1))));
    const double limit_N =
        std::max(kMotionTransientForce_N, t.aligned_found ? kMotionTransientLoadFraction *
                                                                st.mean_resultant_N[t.aligned_index]
                                                          : 0.0);
    if (m > 0) {
      const auto& back =
          revolution_velocity_ring_[(revolution_velocity_head_ + capacity - m) % capacity];
      for (std::size_t a = 0; a < 3; ++a) {
        const double mean_acceleration_rad_per_s2 =
            (s.velocity_rad_per_s[a] - back[a]) / (static_cast<double>(m) * T);
        transient = transient || std::abs(inertia_force_per_acceleration_[a] *
                                          mean_acceleration_rad_per_s2) > limit_N;
      }
    }
  }
  if (t.aligned_found && t.found) {
    const std::size_t j = t.aligned_index;
    const std::size_t k = std::min(t.state_index + kTransientLookStates, st.size() - 1);
    const Eigen::Vector3d vj = st.path_direction[j] * st.path_velocity_m_per_s[j];
    const Eigen::Vector3d vk = st.path_direction[k] * st.path_velocity_m_per_s[k];
    transient = transient || (vk - vj).norm() > kMaxPathVelocityChange_m_per_s;
  }
  if (transient) transient_until_t_s_ = s.t_s + kMotionTransientHold_s;
  if (s.t_s < transient_until_t_s_) ds.hold = true;
  const detect::DetectorOutput& b = breakage_.push(ds);
  if (b.window_complete) {
    ++stats_.breakage_windows;
    if (b.judged) ++stats_.breakage_judged;
    ++stats_.breakage_skips[static_cast<std::size_t>(b.skip)];
  }
  if (b.has_event) push_detection(b.event, EventSource::kVirtualModel);
  // The baseline is a comparison, not a guard: re-armed kBaselineRearmRevolutions after each of
  // its alarms (as in lib/detect's comparison), so that a false alarm at an entry does not latch
  // it for the rest of the run and each episode counts once.
  if (baseline_rearm_pending_ && unwrapped_rad_ >= baseline_rearm_at_rad_) {
    baseline_.rearm();
    baseline_rearm_pending_ = false;
  }
  const detect::DetectorOutput& base = baseline_.push(ds);
  if (base.has_event) {
    push_detection(base.event, EventSource::kBaseline);
    baseline_rearm_pending_ = true;
    baseline_rearm_at_rad_ = unwrapped_rad_ + kTwoPi * kBaselineRearmRevolutions;
  }
  const detect::WearOutput& w = wear_.push(ds);
  if (w.has_event) push_detection(w.event, EventSource::kVirtualModel);
  if (chatter_) {
    chatter::ChatterSample cs;
    cs.t_s = s.t_s;
    // The spindle speed carries the tool-tip chatter (the feed drives' bandwidth does not reach
    // the tool-tip mode; docs/chatter.md section 4).
    cs.value[0] = s.spindle_speed_rad_per_s;
    cs.spindle_speed_rad_per_s = omega;
    cs.flutes = flutes_;
    // Judged only in a steady cut: engaged, and no change of the virtual load by more than
    // kSteadyChange over kSteadyLagStates states for at least one chatter window (entries,
    // exits and engagement steps are transients of the forced vibration, not chatter).
    if (t.aligned_found) {
      const std::size_t i = t.aligned_index;
      const std::size_t j = i >= kSteadyLagStates ? i - kSteadyLagStates : 0;
      const double a = st.mean_resultant_N[i], b0 = st.mean_resultant_N[j];
      if (std::abs(a - b0) > kSteadyChange * std::max({a, b0, 1.0}) || st.engaged[i] == 0) {
        last_unsteady_t_s_ = s.t_s;
      }
    } else {
      last_unsteady_t_s_ = s.t_s;
    }
    cs.judge = valid && s.t_s - last_unsteady_t_s_ >= chatter_window_s_;
    chatter_->push(cs);
    if (chatter_->event_started() || chatter_->event_ended()) {
      const chatter::ChatterEvent& ce = chatter_->event();
      MonitorEvent m;
      m.kind = chatter_->event_started() ? MonitorEventKind::kChatterStart
                                         : MonitorEventKind::kChatterEnd;
      m.t_s = s.t_s;
      m.block_number = s.block_number;
      m.position_m = p;
      m.tool = tool_;
      m.value = ce.peak_indicator;
      m.threshold = 1.0;
      m.frequency_hz = ce.dominant_frequency_hz;
      m.detail_s = ce.start_t_s;
      emit(m);
    }
  }

  // ---- control window ----
  revolution_peak_N_ = std::max(revolution_peak_N_, resultant_N);
  window_max_resultant_ = std::max(window_max_resultant_, resultant_N);
  if (unwrapped_rad_ - revolution_start_rad_ >= kTwoPi) {
    revolution_start_rad_ += kTwoPi * std::floor((unwrapped_rad_ - revolution_start_rad_) / kTwoPi);
    window_peak_sum_ += revolution_peak_N_;
    ++window_revolutions_;
    revolution_peak_N_ = 0.0;
  }
  window_resultant_sum_ += resultant_N;
  // The level is the uncompensated estimate's: its inertial term is exactly J_e·â (no compensator
  // after it), so close_window can replace it by the exact one; the compensator's job, the
  // structural dynamics above the drive's bandwidth, averages out of a 100 ms mean (unity gain
  // at DC).
  level_.force +=
      Eigen::Vector2d(e.tool_tip_uncompensated_force_N.x(), e.tool_tip_uncompensated_force_N.y());
  {
    std::array<double, 3>& oldest =
        window_velocity_ring_[window_velocity_count_ % window_velocity_ring_.size()];
    for (std::size_t a = 0; a < 3; ++a) {
      level_.inertia[a] += e.axes[a].inertia_torque_Nm * force_per_torque_[a];
      const double v = s.velocity_rad_per_s[a];
      window_velocity_sum_[a] +=
          v - (window_velocity_count_ >= window_velocity_ring_.size() ? oldest[a] : 0.0);
      oldest[a] = v;
    }
    ++window_velocity_count_;
  }
  if (t.aligned_found) {
    const std::size_t i = t.aligned_index;
    level_.virtual_mean += st.mean_resultant_N[i];
    level_.virtual_peak += st.peak_resultant_N[i];
    level_.virtual_force += Eigen::Vector2d(st.mean_force_N[i].x(), st.mean_force_N[i].y());
  }
  level_.samples += 1.0;
  if (flutes_ > 0 && unwrapped_rad_ - tooth_start_rad_ >= kTwoPi / flutes_) {
    const double pitch = kTwoPi / flutes_;
    tooth_start_rad_ += pitch * std::floor((unwrapped_rad_ - tooth_start_rad_) / pitch);
    LevelSums& mark = level_boundaries_ == 0 ? level_first_ : level_last_;
    mark = level_;
    mark.velocity_valid = window_velocity_count_ >= window_velocity_ring_.size();
    const double ring = static_cast<double>(window_velocity_ring_.size());
    for (std::size_t a = 0; a < 3; ++a) mark.velocity[a] = window_velocity_sum_[a] / ring;
    ++level_boundaries_;
  }
  window_torque_sum_ += torque_Nm;
  if (++window_count_ >= window_samples_) close_window(s);

  // ---- validation against the dynamometer / true torque ----
  dyn_ring_[dyn_count_ & dyn_mask_] = {s.dynamometer_N[0], s.dynamometer_N[1], s.cutting_torque_Nm};
  // The band-limited channels run on every sample (the filter needs the whole history), from the
  // first sample whose delayed dynamometer value exists.
  std::array<double, kBandChannels> band{};
  // Each axis's estimate is compared with the dynamometer delayed by that axis's own τ_c.
  const bool delayed_available = dyn_count_ >= validation_delay_samples_;
  const auto delayed_dyn = [&](int a) {
    return dyn_ring_[(dyn_count_ - axis_delay_samples_[a]) & dyn_mask_][a];
  };
  const bool band_on =
      validation_.band_limit_hz > 0.0 && s.has_dynamometer && delayed_available && valid;
  if (band_on) {
    const std::array<double, kBandChannels> raw = {e.tool_tip_force_N.x(),
                                                   e.tool_tip_force_N.y(),
                                                   e.tool_tip_uncompensated_force_N.x(),
                                                   e.tool_tip_uncompensated_force_N.y(),
                                                   delayed_dyn(0),
                                                   delayed_dyn(1)};
    for (std::size_t c = 0; c < kBandChannels; ++c) band[c] = band_limit(c, raw[c]);
    ++band_count_;
  }
  if (delayed_available && t.aligned_found && st.engaged[t.aligned_index] != 0 && valid) {
    const Eigen::Vector3d& dir = st.path_direction[t.aligned_index];
    const double norm = std::hypot(dir.x(), dir.y());
    if (s.has_dynamometer && norm > 0.5) {
      const double ux = dir.x() / norm, uy = dir.y() / norm;
      const double dyn = delayed_dyn(0) * ux + delayed_dyn(1) * uy;
      const double est = e.tool_tip_force_N.x() * ux + e.tool_tip_force_N.y() * uy;
      const double unc =
          e.tool_tip_uncompensated_force_N.x() * ux + e.tool_tip_uncompensated_force_N.y() * uy;
      ++validation_.samples;
      validation_.feed_peak_N = std::max(validation_.feed_peak_N, std::abs(dyn));
      sum_err2_ += (est - dyn) * (est - dyn);
      sum_err2_unc_ += (unc - dyn) * (unc - dyn);
      if (band_on && band_count_ > band_settle_samples_) {
        const double dyn_b = band[4] * ux + band[5] * uy;
        const double est_b = band[0] * ux + band[1] * uy;
        const double unc_b = band[2] * ux + band[3] * uy;
        ++band_samples_;
        validation_.feed_peak_band_limited_N =
            std::max(validation_.feed_peak_band_limited_N, std::abs(dyn_b));
        sum_band_err2_ += (est_b - dyn_b) * (est_b - dyn_b);
        sum_band_err2_unc_ += (unc_b - dyn_b) * (unc_b - dyn_b);
      }
    }
    if (s.has_cutting_torque && torque_valid) {
      // The spindle estimate has no compensator: compared with the undelayed true torque.
      const double truth = s.cutting_torque_Nm;
      ++validation_.torque_samples;
      validation_.torque_peak_Nm = std::max(validation_.torque_peak_Nm, std::abs(truth));
      sum_torque_err2_ += (torque_Nm - truth) * (torque_Nm - truth);
    }
  }
  ++dyn_count_;

  if (log_ != nullptr) log_signals(s, e, t);
}

double SampleProcessor::band_limit(std::size_t channel, double x) noexcept {
  double y = x;
  for (std::size_t q = 0; q < 2; ++q) {
    const Biquad& b = band_sections_[q];
    auto& w = band_state_[channel][q];
    const double out = b.b0 * y + w[0];
    w[0] = b.b1 * y - b.a1 * out + w[1];
    w[1] = b.b2 * y - b.a2 * out;
    y = out;
  }
  return y;
}

void SampleProcessor::close_window(const RawSample& s) noexcept {
  const TrackedState& t = tracker_.last();
  ControlWindow w;
  w.sequence = ++window_sequence_;
  w.t_s = s.t_s;
  w.block_number = s.block_number;
  w.tool = tool_;
  w.located = t.found;
  w.state_index = t.state_index;
  w.aligned_found = t.aligned_found;
  w.aligned_index = t.aligned_index;
  const double n = static_cast<double>(window_count_);
  w.has_resultant = true;
  w.mean_resultant_N = window_resultant_sum_ / n;
  // The peak of a noisy estimate is biased by the noise's extremes; where the virtual model cuts,
  // the measured peak is the window's mean resultant times the virtual peak/mean ratio
  // (the per-revolution shape of the load is the model's, its level the measurement's).
  w.raw_peak_resultant_N = window_revolutions_ > 0
                               ? window_peak_sum_ / window_revolutions_
                               : std::max(window_max_resultant_, revolution_peak_N_);
  w.peak_resultant_N = w.raw_peak_resultant_N;
  w.level_ratio = std::nan("");
  // The level's span: the whole tooth periods between the window's first and latest tooth-period
  // boundary; the whole window without two of them (spindle stopped, no flutes known).
  const auto velocity_now = [&] {
    LevelSums now = level_;
    now.velocity_valid = window_velocity_count_ >= window_velocity_ring_.size();
    const double ring = static_cast<double>(window_velocity_ring_.size());
    for (std::size_t a = 0; a < 3; ++a) now.velocity[a] = window_velocity_sum_[a] / ring;
    return now;
  };
  const LevelSums end = level_boundaries_ >= 2 ? level_last_ : velocity_now();
  const LevelSums& begin = level_boundaries_ >= 2 ? level_first_ : level_start_;
  const double span = end.samples - begin.samples;
  const Eigen::Vector2d virtual_force_sum = end.virtual_force - begin.virtual_force;
  const double virtual_force_N = span > 0.0 ? virtual_force_sum.norm() / span : 0.0;
  // The estimate's inertial term J_e·â lags the programmed motion (the differentiator, docs/
  // estimation.md §2): at a path corner the window carries J_e·(a − â), 1–2 kN for a few tens of
  // ms, which the vector mean keeps. Over the span, though, the mean of the true acceleration is
  // exact without differentiating: (Ω(end) − Ω(begin)) / span. So the span's force sum takes the
  // estimator's inertial force back out and the exact one in (the velocities at both ends as
  // moving averages over kWindowVelocityAverage_s). No virtual-model input: the measurement
  // stays the machine's.
  Eigen::Vector2d force_sum = end.force - begin.force;
  if (begin.velocity_valid && end.velocity_valid) {
    estimation::AxisForces correction;
    correction.count = 3;
    for (std::size_t a = 0; a < 3; ++a) {
      const double delta_velocity = end.velocity[a] - begin.velocity[a];
      correction.force_N[a] =
          (end.inertia[a] - begin.inertia[a]) -
          inertia_force_per_acceleration_[a] * delta_velocity * options_.sample_rate_hz;
    }
    const Eigen::Vector3d c = estimator_.kinematics().tool_tip_force_N(correction);
    force_sum += Eigen::Vector2d(c.x(), c.y());
  }
  if (virtual_force_N > kMinVirtualForceForShape_N) {
    // k = |mean F_xy measured| / |mean F_xy virtual|: zero-mean content (noise, the vibration at
    // entries and exits, chatter) averages out of the vector means, not out of mean |F|.
    w.level_ratio = force_sum.norm() / virtual_force_sum.norm();
    w.peak_resultant_N = w.level_ratio * (end.virtual_peak - begin.virtual_peak) / span;
    w.mean_resultant_N = w.level_ratio * (end.virtual_mean - begin.virtual_mean) / span;
  } else if (span > 0.0) {
    // Where the model has no load (air) there is no shape to scale: the load is the corrected
    // mean force vector's magnitude (a lower bound of the peak). The raw revolution peaks of the
    // estimate are its noise's extremes (200–600 N with no load at all) and, after rapid moves,
    // kN of inertial lag; they stay in raw_peak_resultant_N.
    w.peak_resultant_N = w.mean_resultant_N = force_sum.norm() / span;
  }
  w.has_torque = has_spindle_;
  w.mean_torque_Nm = window_torque_sum_ / n;
  // A window with a gap, or right after one, is no measurement: the estimator restarted in it
  // (its differentiator and compensator settle for a few tens of ms).
  if (s.t_s - last_gap_t_s_ < n / options_.sample_rate_hz + kGapSettle_s) {
    w.has_resultant = false;
    w.has_torque = false;
  }
  double ratio = effective_override_.load(std::memory_order_relaxed);
  if (t.aligned_found) {
    const double v_virtual = data_->states.path_velocity_m_per_s[t.aligned_index];
    if (v_virtual > kMinPathSpeed_m_per_s) ratio = path_speed_m_per_s_ / v_virtual;
  }
  w.feed_ratio = ratio;
  w.samples = stats_.samples;
  {
    std::lock_guard<std::mutex> lock(window_mutex_);
    window_ = w;
  }
  window_count_ = 0;
  window_resultant_sum_ = window_torque_sum_ = window_peak_sum_ = 0.0;
  level_start_ = velocity_now();
  level_start_.force.setZero();
  level_start_.virtual_force.setZero();
  level_start_.virtual_peak = level_start_.virtual_mean = level_start_.samples = 0.0;
  level_start_.inertia = {};
  level_ = LevelSums{};
  level_boundaries_ = 0;
  window_max_resultant_ = 0.0;
  window_revolutions_ = 0;
}

void SampleProcessor::log_signals(const RawSample& s, const estimation::ForceEstimate& e,
                                  const TrackedState& t) noexcept {
  const double values[kSignalColumnCount] = {
      s.t_s,
      static_cast<double>(s.block_number),
      static_cast<double>(tool_),
      s.position_m[0] * 1e3,
      s.position_m[1] * 1e3,
      s.position_m[2] * 1e3,
      s.spindle_speed_rad_per_s,
      unwrapped_rad_,
      e.tool_tip_force_N.x(),
      e.tool_tip_force_N.y(),
      e.tool_tip_force_N.z(),
      e.tool_tip_uncompensated_force_N.x(),
      e.tool_tip_uncompensated_force_N.y(),
      std::hypot(e.tool_tip_force_N.x(), e.tool_tip_force_N.y()),
      has_spindle_ && e.has_spindle ? e.spindle.resisting_torque_Nm : std::nan(""),
      s.has_dynamometer ? s.dynamometer_N[0] : std::nan(""),
      s.has_dynamometer ? s.dynamometer_N[1] : std::nan(""),
      s.has_cutting_torque ? s.cutting_torque_Nm : std::nan(""),
      t.aligned_found ? data_->states.mean_resultant_N[t.aligned_index] : std::nan(""),
      t.aligned_found ? data_->states.mean_torque_Nm[t.aligned_index] : std::nan(""),
      t.aligned_found ? static_cast<double>(data_->states.engaged[t.aligned_index]) : 0.0,
      effective_override_.load(std::memory_order_relaxed),
      t.found ? static_cast<double>(t.state_index) : -1.0,
      static_cast<double>(static_cast<int>(t.status)),
      last_feed_ratio_,
  };
  for (SignalColumn c : kAveraged) signal_sum_[c] += values[c];
  if (++decimation_count_ < decimation_) return;
  const double n = static_cast<double>(decimation_count_);
  for (std::size_t c = 0; c < kSignalColumnCount; ++c) signal_row_[signal_column_[c]] = values[c];
  for (SignalColumn c : kAveraged) {
    signal_row_[signal_column_[c]] = signal_sum_[c] / n;
    signal_sum_[c] = 0.0;
  }
  decimation_count_ = 0;
  if (!log_->push(signals_table_, signal_row_)) ++stats_.log_rows_dropped;
}

}  // namespace drivecal::monitor
