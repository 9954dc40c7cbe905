#include "drivecal/detect/tooth_period_accumulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "options_check.hpp"

namespace drivecal::detect {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Loads below this (relative to the profile's mean) count as zero in the boundary choice.
constexpr double kTinyLoad = 1e-12;
}  // namespace

void ToothPeriodAccumulatorOptions::validate(const char* where) const {
  detail::require_range(bins_per_tooth, 1, ToothPeriodAccumulator::kMaxBinsPerTooth, where,
                        "bins_per_tooth", "bins per tooth period");
  detail::require_above(max_gap_s, 0.0, 10.0, where, "max_gap_s", "longest gap between samples");
  detail::require_range(phase_hysteresis, 0.0, 1.0, where, "phase_hysteresis",
                        "boundary hysteresis");
}

ToothPeriodAccumulator::ToothPeriodAccumulator(const ToothPeriodAccumulatorOptions& options)
    : options_((options.validate("periods"), options)),
      bins_per_tooth_(options.bins_per_tooth),
      ring_(static_cast<std::size_t>((kMaxPeriods + 2) * options.bins_per_tooth)),
      profile_(static_cast<std::size_t>(options.bins_per_tooth), 0.0),
      periods_(static_cast<std::size_t>(kMaxPeriods)) {}

void ToothPeriodAccumulator::reset() noexcept {
  started_ = false;
  flutes_ = 0;
  available_periods_ = 0;
  closed_bins_ = 0;
  period_count_ = 0;
}

const ToothPeriodAccumulator::Bin& ToothPeriodAccumulator::bin_at(
    std::int64_t index) const noexcept {
  const auto n = static_cast<std::int64_t>(ring_.size());
  return ring_[static_cast<std::size_t>(((index % n) + n) % n)];
}

void ToothPeriodAccumulator::restart(const DetectorSample& sample) noexcept {
  ++restarts_;
  started_ = true;
  flutes_ = sample.flutes;
  bins_per_rev_ = flutes_ * bins_per_tooth_;
  bin_angle_rad_ = kTwoPi / bins_per_rev_;
  phi_rad_ = sample.spindle_angle_rad - kTwoPi * std::floor(sample.spindle_angle_rad / kTwoPi);
  last_angle_rad_ = sample.spindle_angle_rad;
  last_t_s_ = sample.t_s;
  const auto g = static_cast<std::int64_t>(std::floor(phi_rad_ / bin_angle_rad_));
  // The bin the accumulation starts in is partial: periods use whole bins only, from g + 1.
  first_bin_ = g + 1;
  closed_bins_ = 0;
  available_periods_ = 0;
  period_count_ = 0;
  boundary_ = static_cast<int>(((g + 1) % bins_per_tooth_ + bins_per_tooth_) % bins_per_tooth_);
  next_boundary_bin_ = first_bin_ + bins_per_tooth_;
  open_bin(g);
}

void ToothPeriodAccumulator::open_bin(std::int64_t index) noexcept {
  current_ = Bin{};
  current_.index = index;
}

void ToothPeriodAccumulator::add_to_bin(const DetectorSample& s, double torque_offset_Nm) noexcept {
  Bin& b = current_;
  const VirtualReference& r = s.reference;
  const double vt = r.torque_at(s.feed_override);
  const double vr = r.resultant_at(s.feed_override);
  const double gain_scale = (s.feed_override - 1.0) * r.feed_per_tooth_m;
  const double at = std::max(0.0, r.ahead_min_torque_Nm + r.torque_gain_Nm_per_m * gain_scale);
  const double ar = std::max(0.0, r.ahead_min_resultant_N + r.resultant_gain_N_per_m * gain_scale);
  if (b.samples == 0) {
    b.ahead_t = at;
    b.ahead_r = ar;
    b.t_start = s.t_s;
    b.vt_min = b.vt_max = vt;
    b.vr_min = b.vr_max = vr;
    b.min_speed = s.spindle_speed_rad_per_s;
  }
  ++b.samples;
  b.t_end = s.t_s;
  if (s.torque_valid && std::isfinite(s.torque_Nm)) {
    ++b.torque_samples;
    b.torque_sum += s.torque_Nm - torque_offset_Nm;
  }
  if (s.resultant_valid && std::isfinite(s.resultant_N)) {
    ++b.resultant_samples;
    b.resultant_sum += s.resultant_N;
  }
  b.virtual_torque_sum += vt;
  b.virtual_resultant_sum += vr;
  b.vt_min = std::min(b.vt_min, vt);
  b.vt_max = std::max(b.vt_max, vt);
  b.vr_min = std::min(b.vr_min, vr);
  b.vr_max = std::max(b.vr_max, vr);
  b.all_located = b.all_located && r.located;
  b.all_engaged = b.all_engaged && r.located && r.engaged;
  b.any_held = b.any_held || s.hold;
  b.ahead_engaged = b.ahead_engaged && r.ahead_known && r.ahead_engaged;
  b.ahead_t = std::min(b.ahead_t, at);
  b.ahead_r = std::min(b.ahead_r, ar);
  b.min_speed = std::min(b.min_speed, s.spindle_speed_rad_per_s);
}

void ToothPeriodAccumulator::close_bin() noexcept {
  const auto n = static_cast<std::int64_t>(ring_.size());
  ring_[static_cast<std::size_t>(((current_.index % n) + n) % n)] = current_;
  if (current_.index >= first_bin_) ++closed_bins_;
}

int ToothPeriodAccumulator::choose_boundary() noexcept {
  const int B = bins_per_tooth_;
  if (closed_bins_ < bins_per_rev_) return boundary_;
  const std::int64_t last = current_.index;  // the bin just closed
  // Channel means over the last revolution, to weigh torque and resultant alike.
  double t_sum = 0.0, r_sum = 0.0;
  for (std::int64_t g = last - bins_per_rev_ + 1; g <= last; ++g) {
    const Bin& b = bin_at(g);
    if (b.torque_samples > 0) t_sum += std::abs(b.torque_sum / b.torque_samples);
    if (b.resultant_samples > 0) r_sum += std::abs(b.resultant_sum / b.resultant_samples);
  }
  const double t_scale = t_sum > kTinyLoad ? bins_per_rev_ / t_sum : 0.0;
  const double r_scale = r_sum > kTinyLoad ? bins_per_rev_ / r_sum : 0.0;
  std::fill(profile_.begin(), profile_.end(), 0.0);
  for (std::int64_t g = last - bins_per_rev_ + 1; g <= last; ++g) {
    const Bin& b = bin_at(g);
    double x = 0.0;
    if (b.torque_samples > 0) x += t_scale * (b.torque_sum / b.torque_samples);
    if (b.resultant_samples > 0) x += r_scale * (b.resultant_sum / b.resultant_samples);
    profile_[static_cast<std::size_t>(((g % B) + B) % B)] += x;
  }
  if (B == 1) return 0;
  // Cost of a boundary before bin b: the load of the two bins around it.
  auto cost = [&](int b) {
    return profile_[static_cast<std::size_t>((b - 1 + B) % B)] +
           profile_[static_cast<std::size_t>(b)];
  };
  int best = boundary_;
  double best_cost = cost(boundary_);
  const double keep_cost = best_cost;
  for (int b = 0; b < B; ++b) {
    const double c = cost(b);
    if (c < best_cost) {
      best_cost = c;
      best = b;
    }
  }
  if (best != boundary_ && best_cost < keep_cost * (1.0 - options_.phase_hysteresis)) {
    boundary_ = best;
  }
  return boundary_;
}

void ToothPeriodAccumulator::build_periods(std::int64_t next_bin) noexcept {
  const int B = bins_per_tooth_;
  const std::int64_t whole = (next_bin - first_bin_) / B;
  const std::int64_t cap = std::min<std::int64_t>(kMaxPeriods, 3 * std::max(flutes_, 2) + 4);
  available_periods_ = static_cast<int>(std::min(whole, cap));
  for (int i = 0; i < available_periods_; ++i) {
    ToothPeriod& p = periods_[static_cast<std::size_t>(i)];
    p = ToothPeriod{};
    p.all_located = true;
    p.all_engaged = true;
    p.ahead_engaged = true;
    const std::int64_t g0 = next_bin - static_cast<std::int64_t>(i + 1) * B;
    double ts = 0.0, rs = 0.0, vts = 0.0, vrs = 0.0;
    bool first = true;
    for (std::int64_t g = g0; g < g0 + B; ++g) {
      const Bin& b = bin_at(g);
      if (b.samples == 0) {
        ++p.empty_bins;
        continue;
      }
      if (first) {
        p.t_start_s = b.t_start;
        p.virtual_torque_min_Nm = b.vt_min;
        p.virtual_torque_max_Nm = b.vt_max;
        p.virtual_resultant_min_N = b.vr_min;
        p.virtual_resultant_max_N = b.vr_max;
        p.min_speed_rad_per_s = b.min_speed;
        p.ahead_min_torque_Nm = b.ahead_t;
        p.ahead_min_resultant_N = b.ahead_r;
        first = false;
      }
      p.t_end_s = b.t_end;
      p.samples += b.samples;
      p.torque_samples += b.torque_samples;
      p.resultant_samples += b.resultant_samples;
      ts += b.torque_sum;
      rs += b.resultant_sum;
      vts += b.virtual_torque_sum;
      vrs += b.virtual_resultant_sum;
      p.virtual_torque_min_Nm = std::min(p.virtual_torque_min_Nm, b.vt_min);
      p.virtual_torque_max_Nm = std::max(p.virtual_torque_max_Nm, b.vt_max);
      p.virtual_resultant_min_N = std::min(p.virtual_resultant_min_N, b.vr_min);
      p.virtual_resultant_max_N = std::max(p.virtual_resultant_max_N, b.vr_max);
      p.all_located = p.all_located && b.all_located;
      p.all_engaged = p.all_engaged && b.all_engaged;
      p.any_held = p.any_held || b.any_held;
      p.ahead_engaged = p.ahead_engaged && b.ahead_engaged;
      p.ahead_min_torque_Nm = std::min(p.ahead_min_torque_Nm, b.ahead_t);
      p.ahead_min_resultant_N = std::min(p.ahead_min_resultant_N, b.ahead_r);
      p.min_speed_rad_per_s = std::min(p.min_speed_rad_per_s, b.min_speed);
    }
    if (p.samples == 0) {
      p.all_located = false;
      p.all_engaged = false;
      p.ahead_engaged = false;
    } else {
      p.virtual_torque_Nm = vts / p.samples;
      p.virtual_resultant_N = vrs / p.samples;
    }
    if (p.torque_samples > 0) p.measured_torque_Nm = ts / p.torque_samples;
    if (p.resultant_samples > 0) p.measured_resultant_N = rs / p.resultant_samples;
    const std::int64_t start_in_rev =
        ((g0 + B / 2) % bins_per_rev_ + bins_per_rev_) % bins_per_rev_;
    p.tooth = static_cast<int>(start_in_rev / B) % flutes_;
  }
}

bool ToothPeriodAccumulator::push(const DetectorSample& s, double torque_offset_Nm) noexcept {
  if (s.flutes < 1 || s.flutes > kMaxFlutes || !std::isfinite(s.spindle_angle_rad) ||
      !std::isfinite(s.t_s)) {
    if (started_) reset();
    return false;
  }
  if (!started_ || s.flutes != flutes_ || s.t_s - last_t_s_ > options_.max_gap_s ||
      s.t_s < last_t_s_) {
    restart(s);
    add_to_bin(s, torque_offset_Nm);
    return false;
  }
  const double d = std::remainder(s.spindle_angle_rad - last_angle_rad_, kTwoPi);
  last_angle_rad_ = s.spindle_angle_rad;
  last_t_s_ = s.t_s;
  phi_rad_ += std::abs(d);
  const auto g = static_cast<std::int64_t>(std::floor(phi_rad_ / bin_angle_rad_));
  bool boundary = false;
  if (g != current_.index) {
    const std::int64_t capacity = static_cast<std::int64_t>(ring_.size());
    if (g - current_.index >= capacity / 2) {  // a jump of many bins: start over
      restart(s);
      add_to_bin(s, torque_offset_Nm);
      return false;
    }
    const int B = bins_per_tooth_;
    while (current_.index < g) {
      close_bin();
      const std::int64_t next = current_.index + 1;
      if (next >= next_boundary_bin_) {
        build_periods(next);
        ++period_count_;
        boundary = true;
        // The next boundary: at the chosen phase, so that the next period is B/2 + 1 … 3B/2
        // bins long (a moving phase never skips periods).
        const int b_star = choose_boundary();
        std::int64_t cand = next + B / 2 + 1;
        cand += ((b_star - cand) % B + B) % B;
        next_boundary_bin_ = cand;
      }
      open_bin(next);
    }
  }
  add_to_bin(s, torque_offset_Nm);
  return boundary;
}

}  // namespace drivecal::detect
