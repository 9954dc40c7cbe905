#include "drivecal/frf/frf_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "decay.hpp"
#include "drivecal/capture/format.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/frf/windows.hpp"
#include "drivecal/physics/drive.hpp"
#include "fft.hpp"
#include "robust_stats.hpp"

namespace drivecal::frf {
namespace {

// Fewest samples a noise record must hold to be used at all.
constexpr std::size_t kMinNoiseSamples = 64;
// Longest Welch segment of the output noise PSD.
constexpr std::size_t kMaxNoiseSegment = 4096;
// Automatic window: at most the shortest spacing of consecutive hits, leaving out spacings below
// this fraction of the median (so that one re-hit does not shorten every window).
constexpr double kOutlierSpacingFraction = 0.5;

std::size_t samples_of(double seconds, double rate_hz) {
  return static_cast<std::size_t>(std::llround(seconds * rate_hz));
}

std::size_t next_power_of_two(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

std::size_t largest_power_of_two_at_most(std::size_t n) {
  std::size_t p = 1;
  while (p * 2 <= n) p <<= 1;
  return p;
}

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, a, b, c);
  return buffer;
}

double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double mean_of(std::span<const double> v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

// Mean of the samples [begin, end) of `v`.
double mean_over(const std::vector<double>& v, std::size_t begin, std::size_t end) {
  return mean_of(std::span<const double>(v).subspan(begin, end - begin));
}

// Interval [begin, end) before hit `k` over which its pre-hit mean is taken.
struct Interval {
  std::size_t begin = 0, end = 0;
  std::size_t size() const { return end - begin; }
};

Interval pre_hit_interval(const std::vector<ForceHit>& hits, std::size_t k, std::size_t pre_mean,
                          std::size_t guard) {
  const ForceHit& hit = hits[k];
  const std::size_t lo = k > 0 ? hits[k - 1].group_end : 0;
  Interval iv;
  iv.end = hit.pulse_begin > guard ? hit.pulse_begin - guard : 0;
  iv.begin = iv.end > pre_mean ? iv.end - pre_mean : 0;
  iv.begin = std::max(iv.begin, lo);
  if (iv.begin >= iv.end) {  // fall back to whatever lies between the previous hit and the pulse
    iv.begin = std::min(lo, hit.pulse_begin);
    iv.end = hit.pulse_begin;
  }
  return iv;
}

// Welch estimate (Hann, 50 % overlap, per-segment mean removed) of the mean one-sided PSD of
// v[begin, end) over (0, fs/2), in units²/Hz.
double mean_noise_psd(const std::vector<double>& v, Interval iv, double fs) {
  const std::size_t len = largest_power_of_two_at_most(std::min(iv.size(), kMaxNoiseSegment));
  detail::RealFft fft(len);
  std::vector<double> hann(len);
  double w2 = 0.0;
  for (std::size_t i = 0; i < len; ++i) {
    hann[i] = 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(i) /
                                    static_cast<double>(len)));
    w2 += hann[i] * hann[i];
  }
  const std::size_t hop = std::max<std::size_t>(1, len / 2);
  double sum = 0.0;
  std::size_t lines = 0;
  for (std::size_t s = iv.begin; s + len <= iv.end; s += hop) {
    const double m = mean_over(v, s, s + len);
    auto in = fft.input();
    for (std::size_t i = 0; i < len; ++i) in[i] = hann[i] * (v[s + i] - m);
    fft.execute();
    const auto out = fft.output();
    for (std::size_t k = 1; k < len / 2; ++k) {
      sum += 2.0 * std::norm(out[k]) / (fs * w2);
      ++lines;
    }
  }
  return lines ? sum / static_cast<double>(lines) : 0.0;
}

double std_over(const std::vector<double>& v, Interval iv) {
  const double m = mean_over(v, iv.begin, iv.end);
  double ss = 0.0;
  for (std::size_t i = iv.begin; i < iv.end; ++i) ss += (v[i] - m) * (v[i] - m);
  return iv.size() > 1 ? std::sqrt(ss / static_cast<double>(iv.size() - 1)) : 0.0;
}

// The part of `iv` next to its end (from_end) or its start over which the axis moves steadily:
// Ω, averaged over `smoothing` samples, within max(band_floor, 5 % of |Ω_ref|) of Ω_ref, its mean
// over the first such average at that end, less `settle` samples where the unsteady part is cut
// off (the structure rings after a start as after a hit). A drive's current over a start or a
// reversal carries the acceleration torque, the step of the friction and that ringing, which are
// no measurement noise.
constexpr double kSteadyBandFraction = 0.05;

Interval steady_part(const std::vector<double>& velocity, Interval iv, bool from_end,
                     std::size_t smoothing, std::size_t settle, double band_floor) {
  if (iv.size() < smoothing) return iv;
  std::vector<double> prefix(iv.size() + 1, 0.0);
  for (std::size_t i = 0; i < iv.size(); ++i) prefix[i + 1] = prefix[i] + velocity[iv.begin + i];
  const auto mean_at = [&](std::size_t first) {  // mean of the `smoothing` samples from first
    return (prefix[first + smoothing] - prefix[first]) / static_cast<double>(smoothing);
  };
  const std::size_t last_first = iv.size() - smoothing;
  const double reference = mean_at(from_end ? last_first : 0);
  const double band = std::max(band_floor, kSteadyBandFraction * std::abs(reference));
  if (from_end) {
    std::size_t begin = last_first;
    while (begin > 0 && std::abs(mean_at(begin - 1) - reference) <= band) --begin;
    if (begin > 0) begin = std::min(iv.size(), begin + smoothing + settle);
    return {iv.begin + begin, iv.end};
  }
  std::size_t first = 0;
  while (first < last_first && std::abs(mean_at(first + 1) - reference) <= band) ++first;
  std::size_t end = first + smoothing;
  if (first < last_first) end = end > smoothing + settle ? end - smoothing - settle : 0;
  return {iv.begin, iv.begin + end};
}

// The motion rule (docs/frf.md, "Hits on a moving axis") over [begin, end): the first sample at
// which Ω, averaged over `smoothing` samples ending there, has fallen below `fraction` of the
// pre-hit speed |v0| in v0's direction, and the slowest such mean in that direction over the
// whole span (negative: the axis reversed); nullopt if the speed held.
struct SpeedLoss {
  std::size_t first_sample = 0;
  double slowest_rad_per_s = 0;  // signed, the smoothed velocity furthest against v0's direction
};

std::optional<SpeedLoss> first_speed_loss(const std::vector<double>& velocity, std::size_t begin,
                                          std::size_t end, std::size_t smoothing, double v0,
                                          double fraction) {
  const double direction = v0 > 0.0 ? 1.0 : -1.0;
  const double limit = fraction * std::abs(v0);
  double sum = 0.0;
  std::size_t count = 0;
  std::optional<SpeedLoss> loss;
  for (std::size_t i = begin; i < end; ++i) {
    sum += velocity[i];
    ++count;
    if (count > smoothing) {
      sum -= velocity[i - smoothing];
      --count;
    }
    if (count < smoothing) continue;
    const double mean = sum / static_cast<double>(count);
    if (!loss && direction * mean < limit) loss = SpeedLoss{i, mean};
    if (loss && direction * mean < direction * loss->slowest_rad_per_s) {
      loss->slowest_rad_per_s = mean;
    }
  }
  return loss;
}

}  // namespace

const char* to_string(FrequencyLimit limit) noexcept {
  switch (limit) {
    case FrequencyLimit::kInputRolloff:
      return "hammer spectrum roll-off";
    case FrequencyLimit::kSampleRateFraction:
      return "fraction of the sample rate";
    case FrequencyLimit::kUserLimit:
      return "max_frequency_hz";
  }
  return "unknown";
}

void ImpulseRecord::validate() const {
  const std::string where = source.empty() ? std::string("impulse record") : source;
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    throw InputError("sample rate must be positive", where + ": sample_rate_hz");
  }
  if (!std::isfinite(start_time_s)) {
    throw InputError("start time must be finite", where + ": start_time_s");
  }
  if (hammer_force_N.size() != motor_torque_Nm.size()) {
    throw InputError("hammer force (" + std::to_string(hammer_force_N.size()) +
                         " samples) and motor torque (" + std::to_string(motor_torque_Nm.size()) +
                         " samples) differ in length",
                     where);
  }
  if (hammer_force_N.empty()) throw InputError("the record is empty", where);
  if (!motor_velocity_rad_per_s.empty()) {
    if (motor_velocity_rad_per_s.size() != hammer_force_N.size()) {
      throw InputError("motor velocity (" + std::to_string(motor_velocity_rad_per_s.size()) +
                           " samples) and hammer force (" + std::to_string(hammer_force_N.size()) +
                           " samples) differ in length",
                       where + ": motor_velocity_rad_per_s", "leave it empty when unknown");
    }
    for (std::size_t i = 0; i < motor_velocity_rad_per_s.size(); ++i) {
      if (!std::isfinite(motor_velocity_rad_per_s[i])) {
        throw InputError("motor velocity sample " + std::to_string(i) + " is not finite",
                         where + ": motor_velocity_rad_per_s");
      }
    }
  }
  if (!(screw_lead_mm > 0.0) || !std::isfinite(screw_lead_mm)) {
    throw InputError("screw lead must be positive", where + ": screw_lead_mm");
  }
  if (!(efficiency > 0.0 && efficiency <= 1.0)) {
    throw InputError("efficiency must be within (0, 1]", where + ": efficiency");
  }
}

HitAnalysis analyse_hits(const ImpulseRecord& record, const FrfOptions& options) {
  options.validate();
  record.validate();
  const double fs = record.sample_rate_hz;
  const std::size_t n = record.hammer_force_N.size();
  const HitScan scan = find_hits(record.hammer_force_N, fs, options.hits);
  const auto& y = record.motor_torque_Nm;

  HitAnalysis a;
  a.force_baseline_N = scan.baseline_N;
  a.force_noise_std_N = scan.noise_std_N;
  a.detection_threshold_N = scan.threshold_N;
  a.pretrigger_samples = samples_of(options.pretrigger_s, fs);
  const std::size_t pre = a.pretrigger_samples;
  const std::size_t pre_mean = samples_of(options.pre_hit_mean_s, fs);
  const std::size_t guard =
      samples_of(options.force_window_margin_s, fs) + samples_of(options.force_window_taper_s, fs);
  const auto& hits = scan.hits;

  // Output noise record: before the first hit's pre-hit interval, else after the last hit; with a
  // velocity series only its part where the axis moves steadily.
  const std::size_t smoothing =
      std::max<std::size_t>(1, samples_of(options.motion_smoothing_s, fs));
  const auto& velocity = record.motor_velocity_rad_per_s;
  const auto steady = [&](Interval iv, bool from_end) {
    return velocity.empty() ? iv
                            : steady_part(velocity, iv, from_end, smoothing,
                                          samples_of(options.noise_settle_s, fs),
                                          options.moving_velocity_rad_per_s);
  };
  Interval noise;
  bool noise_found = false;
  const std::size_t min_noise =
      std::max(kMinNoiseSamples, samples_of(options.min_noise_record_s, fs));
  if (hits.empty()) {
    noise = steady({0, n}, true);
    noise_found = noise.size() >= min_noise;
  } else {
    const Interval first = pre_hit_interval(hits, 0, pre_mean, guard);
    const std::size_t end =
        std::min(first.begin, hits[0].pulse_begin > pre ? hits[0].pulse_begin - pre : 0);
    noise = steady({0, end}, true);
    if (noise.size() >= min_noise) {
      noise_found = true;
    } else {
      const std::size_t tail =
          std::min(n, hits.back().group_end + samples_of(options.max_window_length_s, fs));
      noise = steady({tail, n}, false);
      noise_found = noise.size() >= min_noise;
    }
  }
  double noise_variance = 0.0;
  if (noise_found) {
    a.output_noise_std_Nm = std_over(y, noise);
    noise_variance = a.output_noise_std_Nm * a.output_noise_std_Nm;
    a.noise_record_begin = noise.begin;
    a.noise_record_end = noise.end;
  } else {
    a.warnings.push_back(
        "no quiet record before the first hit or after the last one: output "
        "noise not measured");
  }

  // Response decay of the hits whose force is usable, on a common length up to the next hit.
  const std::size_t max_window = samples_of(options.max_window_length_s, fs);
  std::vector<std::vector<double>> responses;
  std::vector<double> areas;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const ForceHit& h = hits[k];
    if (h.overload || h.double_hit || h.too_weak) continue;
    std::size_t end = std::min(n, h.pulse_begin + max_window);
    if (k + 1 < hits.size()) {
      const std::size_t next = hits[k + 1].pulse_begin;
      end = std::min(end, next > pre ? next - pre : 0);
    }
    if (end <= h.pulse_begin + 16) continue;
    const Interval iv = pre_hit_interval(hits, k, pre_mean, guard);
    const double m = iv.size() ? mean_over(y, iv.begin, iv.end) : y[h.pulse_begin];
    const double mf =
        iv.size() ? mean_over(record.hammer_force_N, iv.begin, iv.end) : scan.baseline_N;
    std::vector<double> segment(y.begin() + static_cast<std::ptrdiff_t>(h.pulse_begin),
                                y.begin() + static_cast<std::ptrdiff_t>(end));
    bool finite = true;
    for (double& v : segment) {
      v -= m;
      finite = finite && std::isfinite(v);
    }
    if (!finite) continue;
    double area = 0.0;
    for (std::size_t i = h.pulse_begin; i < h.pulse_end; ++i) area += record.hammer_force_N[i] - mf;
    responses.push_back(std::move(segment));
    areas.push_back(area / fs);
  }
  // A common length: the lower median; shorter responses (hits close to the next) are left out.
  if (!responses.empty()) {
    std::vector<std::size_t> lengths;
    for (const auto& r : responses) lengths.push_back(r.size());
    std::sort(lengths.begin(), lengths.end());
    const std::size_t common = lengths[(lengths.size() - 1) / 2];
    std::vector<std::vector<double>> kept;
    std::vector<double> kept_areas;
    for (std::size_t k = 0; k < responses.size(); ++k) {
      if (responses[k].size() < common) continue;
      responses[k].resize(common);
      kept.push_back(std::move(responses[k]));
      kept_areas.push_back(areas[k]);
    }
    responses = std::move(kept);
    areas = std::move(kept_areas);
  }
  a.response_decay_time_constant_s =
      detail::decay_time_constant_s(responses, areas, fs, noise_variance);

  // Analysis window.
  if (options.window_length_s) {
    a.window_automatic = false;
    a.window_samples = std::max<std::size_t>(pre + 2, samples_of(*options.window_length_s, fs));
  } else {
    std::size_t cap = max_window;
    if (hits.size() >= 2) {
      std::vector<double> spacing;
      for (std::size_t k = 0; k + 1 < hits.size(); ++k) {
        spacing.push_back(static_cast<double>(hits[k + 1].pulse_begin - hits[k].pulse_begin));
      }
      // The shortest spacing that is not an outlier (a re-hit closer than half the median
      // spacing is rejected anyway): every regular pair keeps its window.
      const double typical = quantile(spacing, 0.5);
      double shortest = typical;
      for (double d : spacing) {
        if (d >= kOutlierSpacingFraction * typical) shortest = std::min(shortest, d);
      }
      cap = std::min(cap, static_cast<std::size_t>(shortest) + pre);
    }
    const std::size_t min_window = samples_of(options.min_window_length_s, fs);
    std::size_t desired = cap;
    if (a.response_decay_time_constant_s) {
      desired = samples_of(options.decay_time_constants * *a.response_decay_time_constant_s, fs);
    } else {
      a.warnings.push_back("response decay not measurable: window set to its upper limit");
    }
    desired = std::max(desired, min_window);
    if (desired > cap) {
      if (cap < min_window) {
        a.warnings.push_back(
            format("hits are only %.3f s apart: window shorter than "
                   "min_window_length_s (%.3f s)",
                   static_cast<double>(cap) / fs, options.min_window_length_s));
      }
      desired = cap;
    }
    const std::size_t p = next_power_of_two(desired);
    a.window_samples = std::max<std::size_t>(pre + 2, p <= cap ? p : desired);
  }
  a.window_length_s = static_cast<double>(a.window_samples) / fs;
  if (a.response_decay_time_constant_s) {
    const double needed = options.decay_time_constants * *a.response_decay_time_constant_s;
    if (a.window_length_s < needed) {
      a.warnings.push_back(format(
          "window %.3f s is shorter than %.0f response decay time "
          "constants (τ = %.4f s): the exponential window carries the "
          "truncation",
          a.window_length_s, options.decay_time_constants, *a.response_decay_time_constant_s));
    }
  }

  // Decisions.
  const std::size_t win = a.window_samples;
  std::size_t standstill_accepted = 0;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const ForceHit& h = hits[k];
    HitDecision d;
    d.index = k + 1;
    d.trigger_sample = h.trigger_sample;
    d.t_s = record.start_time_s + static_cast<double>(h.trigger_sample) / fs;
    d.peak_N = h.peak_N;
    d.pulse_begin = h.pulse_begin;
    d.pulse_end = h.pulse_end;
    d.pulse_width_s = static_cast<double>(h.pulse_end - h.pulse_begin) / fs;
    d.centroid_s = record.start_time_s + h.centroid_sample / fs;
    d.pulses = h.pulses;
    d.flat_samples = h.flat_samples;
    d.force_snr = scan.noise_std_N > 0.0 ? std::abs(h.peak_N) / scan.noise_std_N : HUGE_VAL;
    const auto reject = [&d](HitRejection reason, std::string detail) {
      d.reason = reason;
      d.detail = std::move(detail);
    };
    const bool has_next = k + 1 < hits.size();
    const std::size_t s0 = h.pulse_begin >= pre ? h.pulse_begin - pre : 0;
    if (!velocity.empty()) {
      const Interval iv = pre_hit_interval(hits, k, pre_mean, guard);
      const double v0 = iv.size() ? mean_over(velocity, iv.begin, iv.end) : velocity[s0];
      d.pre_hit_velocity_rad_per_s = v0;
      d.at_standstill = std::abs(v0) <= options.moving_velocity_rad_per_s;
    }
    if (h.overload) {
      reject(
          HitRejection::kOverload,
          std::to_string(h.flat_samples) + " samples at " +
              format("%.1f N", h.peak_N + scan.baseline_N) +
              (options.hits.full_scale_N ? format(", full scale %.1f N", *options.hits.full_scale_N)
                                         : std::string()));
    } else if (h.double_hit) {
      reject(HitRejection::kDoubleHit,
             format("second pulse %.1f ms later, %.0f %% of the first",
                    1e3 * h.second_pulse_delay_s, 100.0 * h.second_pulse_ratio));
    } else if (h.too_weak) {
      reject(HitRejection::kTooWeak,
             format("peak %.2f N below %.0f × the force noise σ = %.3f N", std::abs(h.peak_N),
                    options.hits.min_peak_snr, scan.noise_std_N));
    } else if (h.pulse_begin < pre) {
      reject(HitRejection::kPretriggerTooShort,
             format("the record starts %.4f s before the pulse, the pre-trigger is %.4f s",
                    static_cast<double>(h.pulse_begin) / fs, options.pretrigger_s));
    } else if (k > 0 && hits[k - 1].group_end > s0) {
      reject(HitRejection::kPretriggerTooShort,
             format("the previous hit's force ends %.4f s before the pulse, the pre-trigger is "
                    "%.4f s",
                    static_cast<double>(h.pulse_begin -
                                        std::min(h.pulse_begin, hits[k - 1].group_end)) /
                        fs,
                    options.pretrigger_s));
    } else if (k > 0 && h.pulse_begin - hits[k - 1].pulse_begin < win - pre) {
      reject(HitRejection::kFollowsPreviousHit,
             format("%.3f s after the previous hit, whose response rings on for the window of "
                    "%.3f s",
                    static_cast<double>(h.pulse_begin - hits[k - 1].pulse_begin) / fs,
                    static_cast<double>(win - pre) / fs));
    } else if (s0 + win > n) {
      reject(
          HitRejection::kRecordTooShort,
          format("the record ends %.3f s after the pulse, the window needs %.3f s",
                 static_cast<double>(n - h.pulse_begin) / fs, static_cast<double>(win - pre) / fs));
    } else if (has_next && hits[k + 1].pulse_begin < s0 + win) {
      reject(HitRejection::kOverlapsNextHit,
             format("next hit %.3f s later, the window needs %.3f s",
                    static_cast<double>(hits[k + 1].pulse_begin - h.pulse_begin) / fs,
                    static_cast<double>(win - pre) / fs));
    } else {
      const bool finite = std::all_of(y.begin() + static_cast<std::ptrdiff_t>(s0),
                                      y.begin() + static_cast<std::ptrdiff_t>(s0 + win),
                                      [](double v) { return std::isfinite(v); });
      std::optional<SpeedLoss> loss;
      if (finite && d.pre_hit_velocity_rad_per_s && !d.at_standstill) {
        loss = first_speed_loss(velocity, h.pulse_begin, s0 + win, smoothing,
                                *d.pre_hit_velocity_rad_per_s, options.min_speed_fraction);
      }
      if (!finite) {
        reject(HitRejection::kResponseOutOfRange,
               "a motor torque sample in the window is not finite");
      } else if (loss) {
        const double v0 = *d.pre_hit_velocity_rad_per_s;
        const double after_s = static_cast<double>(loss->first_sample - h.pulse_begin) / fs;
        // Reversed: clearly moving the other way, beyond what noise at a stop shows.
        const bool reversed = -loss->slowest_rad_per_s * v0 > options.min_speed_fraction * v0 * v0;
        reject(HitRejection::kMotionReversal,
               reversed ? format("pre-hit velocity %.2f rad/s, reversed to %.2f rad/s from %.3f s "
                                 "after the hit",
                                 v0, loss->slowest_rad_per_s, after_s)
                        : format("pre-hit velocity %.2f rad/s, down to %.0f %% of it from %.3f s "
                                 "after the hit",
                                 v0, std::max(0.0, 100.0 * loss->slowest_rad_per_s / v0), after_s));
      } else {
        d.accepted = true;
        ++a.accepted;
        if (d.at_standstill) {
          d.detail = "axis at standstill";
          ++standstill_accepted;
        }
      }
    }
    a.hits.push_back(std::move(d));
  }
  if (standstill_accepted > 0) {
    a.warnings.push_back(std::to_string(standstill_accepted) +
                         (standstill_accepted == 1 ? " hit" : " hits") +
                         " at standstill: pre-sliding friction may carry part of the blow and "
                         "lower |G| below the modes; traverse the axis slowly during the hits "
                         "(docs/frf.md)");
  }
  a.force_scan = scan;
  return a;
}

FrfResult estimate_frf(const ImpulseRecord& record, const FrfOptions& options) {
  HitAnalysis a = analyse_hits(record, options);
  const std::string where = record.source.empty() ? std::string("impulse record") : record.source;
  if (a.hits.empty()) {
    throw InputError("no hammer hit found in the hammer force", where,
                     format("detection threshold %.3f N above the baseline; check the force "
                            "channel and its sign",
                            a.detection_threshold_N));
  }
  if (a.accepted == 0) {
    std::string reasons;
    for (const auto& d : a.hits) {
      if (!reasons.empty()) reasons += "; ";
      reasons += "hit " + std::to_string(d.index) + " " + std::string(to_string(d.reason));
      if (!d.detail.empty()) reasons += " (" + d.detail + ")";
    }
    throw InputError("none of the " + std::to_string(a.hits.size()) + " hits is usable: " + reasons,
                     where,
                     "record more hits, without double hits or overloads, with quiet time "
                     "between them");
  }

  const double fs = record.sample_rate_hz;
  const double dt = 1.0 / fs;
  const std::size_t win = a.window_samples;
  std::size_t nfft = next_power_of_two(win);
  if (options.fft_length) {
    if (*options.fft_length < win) {
      throw InputError("fft_length " + std::to_string(*options.fft_length) +
                           " is shorter than the window of " + std::to_string(win) + " samples",
                       "FrfOptions.fft_length", "leave it unset for the next power of two");
    }
    nfft = *options.fft_length;
  }

  FrfResult r;
  r.options = options;
  r.window_samples = win;
  r.pretrigger_samples = a.pretrigger_samples;
  r.window_length_s = a.window_length_s;
  r.window_automatic = a.window_automatic;
  r.fft_length = nfft;
  r.frequency_resolution_hz = fs / static_cast<double>(nfft);
  r.response_decay_time_constant_s = a.response_decay_time_constant_s;
  r.force_baseline_N = a.force_baseline_N;
  r.force_noise_std_N = a.force_noise_std_N;
  r.detection_threshold_N = a.detection_threshold_N;
  r.output_noise_std_Nm = a.output_noise_std_Nm;
  r.warnings = a.warnings;

  const double tau = exponential_tau_s(a.window_length_s, options.exponential_final_value);
  const std::vector<double> w_exp = exponential_window(win, fs, tau);
  // T_c = F·l/(2π·η) (contract eq. 2).
  const double torque_per_newton =
      physics::torque_from_force_Nm(1.0, record.screw_lead_mm, record.efficiency);
  const std::size_t margin = samples_of(options.force_window_margin_s, fs);
  const std::size_t taper = samples_of(options.force_window_taper_s, fs);
  const std::size_t pre = a.pretrigger_samples;
  const std::size_t pre_mean = samples_of(options.pre_hit_mean_s, fs);

  const HitScan& scan = a.force_scan;
  const std::size_t bins = nfft / 2 + 1;
  std::vector<double> sxx(bins, 0.0), syy(bins, 0.0);
  std::vector<std::complex<double>> sxy(bins, 0.0);
  detail::RealFft fft_x(nfft), fft_y(nfft);
  std::size_t averages = 0;
  for (std::size_t k = 0; k < a.hits.size(); ++k) {
    if (!a.hits[k].accepted) continue;
    const ForceHit& h = scan.hits[k];
    const std::size_t s0 = h.pulse_begin - pre;
    const Interval iv = pre_hit_interval(scan.hits, k, pre_mean, margin + taper);
    const double mean_f =
        iv.size() ? mean_over(record.hammer_force_N, iv.begin, iv.end) : scan.baseline_N;
    const double mean_y = iv.size() ? mean_over(record.motor_torque_Nm, iv.begin, iv.end)
                                    : record.motor_torque_Nm[h.pulse_begin];
    const std::size_t flat_begin = h.pulse_begin - margin - s0;
    const std::size_t flat_end = std::min(win, h.pulse_end + margin - s0);
    const std::vector<double> w_force = force_window(win, flat_begin, flat_end, taper);
    auto x = fft_x.input();
    auto yv = fft_y.input();
    std::fill(x.begin(), x.end(), 0.0);
    std::fill(yv.begin(), yv.end(), 0.0);
    for (std::size_t i = 0; i < win; ++i) {
      x[i] = w_force[i] * w_exp[i] * torque_per_newton * (record.hammer_force_N[s0 + i] - mean_f);
      yv[i] = w_exp[i] * (record.motor_torque_Nm[s0 + i] - mean_y);
    }
    fft_x.execute();
    fft_y.execute();
    const auto xs = fft_x.output();
    const auto ys = fft_y.output();
    for (std::size_t b = 0; b < bins; ++b) {
      sxx[b] += std::norm(xs[b]);
      syy[b] += std::norm(ys[b]);
      sxy[b] += std::conj(xs[b]) * ys[b];
    }
    ++averages;
  }
  // One-sided energy spectral densities 2·|Δt·X|² averaged over the hits.
  const double esd = 2.0 * dt * dt / static_cast<double>(averages);
  for (std::size_t b = 0; b < bins; ++b) {
    sxx[b] *= esd;
    syy[b] *= esd;
    sxy[b] *= esd;
  }

  // Frequency range.
  const double df = r.frequency_resolution_hz;
  double f_max = options.max_frequency_fraction * fs;
  r.frequency_limit = FrequencyLimit::kSampleRateFraction;
  const double rolloff = std::pow(10.0, -options.input_rolloff_dB / 10.0);
  const double reference = sxx[0] > 0.0 ? sxx[0] : *std::max_element(sxx.begin(), sxx.end());
  for (std::size_t b = 1; b < bins; ++b) {
    if (sxx[b] < rolloff * reference) {
      r.input_rolloff_frequency_hz = static_cast<double>(b) * df;
      const double last_line = static_cast<double>(b - 1) * df;
      if (last_line < f_max) {
        f_max = last_line;
        r.frequency_limit = FrequencyLimit::kInputRolloff;
      }
      break;
    }
  }
  if (options.max_frequency_hz && *options.max_frequency_hz < f_max) {
    f_max = *options.max_frequency_hz;
    r.frequency_limit = FrequencyLimit::kUserLimit;
  }
  r.max_frequency_hz = f_max;

  FrfData& frf = r.frf;
  frf.sample_rate_hz = fs;
  frf.averages = averages;
  frf.exponential_window_tau_s = tau;
  for (std::size_t b = 1; b < bins && static_cast<double>(b) * df <= f_max * (1.0 + 1e-12); ++b) {
    frf.frequency_hz.push_back(static_cast<double>(b) * df);
    const std::complex<double> h1 = sxy[b] / sxx[b];
    const std::complex<double> h2 =
        std::abs(sxy[b]) > 0.0 ? syy[b] / std::conj(sxy[b]) : std::complex<double>(HUGE_VAL, 0.0);
    frf.h1.push_back(h1);
    frf.h2.push_back(h2);
    const double denominator = sxx[b] * syy[b];
    frf.coherence.push_back(
        denominator > 0.0 ? std::clamp(std::norm(sxy[b]) / denominator, 0.0, 1.0) : 0.0);
    r.input_energy_spectrum.push_back(sxx[b]);
    r.output_energy_spectrum.push_back(syy[b]);
  }
  if (frf.frequency_hz.empty()) {
    throw InputError("the frequency range holds no line", where,
                     format("Δf = %.4f Hz, upper limit %.2f Hz, set by the ", df, f_max) +
                         to_string(r.frequency_limit));
  }

  // Output noise PSD.
  if (a.noise_record_end > a.noise_record_begin) {
    frf.output_noise_psd =
        mean_noise_psd(record.motor_torque_Nm, {a.noise_record_begin, a.noise_record_end}, fs);
  }
  r.hits = std::move(a.hits);
  return r;
}

std::string FrfResult::brief_report() const {
  std::ostringstream out;
  std::size_t accepted = 0;
  for (const auto& h : hits) accepted += h.accepted ? 1 : 0;
  out << "hits: " << hits.size() << " found, " << accepted << " accepted\n";
  for (const auto& h : hits) out << "  " << h.describe() << "\n";
  char line[320];
  std::size_t moving = 0, standing = 0;
  double slowest = HUGE_VAL, fastest = 0.0;
  for (const auto& h : hits) {
    if (!h.accepted || !h.pre_hit_velocity_rad_per_s) continue;
    if (h.at_standstill) {
      ++standing;
      continue;
    }
    ++moving;
    slowest = std::min(slowest, std::abs(*h.pre_hit_velocity_rad_per_s));
    fastest = std::max(fastest, std::abs(*h.pre_hit_velocity_rad_per_s));
  }
  if (moving > 0) {
    std::snprintf(line, sizeof line,
                  "axis motion: %zu accepted hits while moving (|Ω| %.2f … %.2f rad/s), %zu at "
                  "standstill\n",
                  moving, slowest, fastest, standing);
    out << line;
  } else if (standing > 0) {
    std::snprintf(line, sizeof line, "axis motion: all %zu accepted hits at standstill\n",
                  standing);
    out << line;
  }
  std::snprintf(line, sizeof line,
                "window %.4f s (%s, %zu samples), FFT length %zu, Δf = %.4f Hz, range up to "
                "%.1f Hz (%s)\n",
                window_length_s, window_automatic ? "automatic" : "given", window_samples,
                fft_length, frequency_resolution_hz, max_frequency_hz, to_string(frequency_limit));
  out << line;
  if (response_decay_time_constant_s) {
    std::snprintf(line, sizeof line, "response decay time constant %.4f s\n",
                  *response_decay_time_constant_s);
    out << line;
  }
  std::snprintf(
      line, sizeof line,
      "exponential window τ = %.4f s (damping correction ζ = ζ_id − 1/(ω_n·τ)); force noise "
      "σ = %.3f N; output noise σ = %.3g N·m, PSD %.3g (N·m)²/Hz\n",
      frf.exponential_window_tau_s, force_noise_std_N, output_noise_std_Nm, frf.output_noise_psd);
  out << line;
  for (const auto& w : warnings) out << "warning: " << w << "\n";
  return out.str();
}

ImpulseRecord impulse_record(const capture::Run& run, const capture::AxisParameters& axis) {
  const std::string where = "run " + run.name;
  if (run.kind != capture::RunKind::kImpulse) {
    throw InputError("not an impulse run (kind " + std::string(capture::to_string(run.kind)) + ")",
                     where);
  }
  axis.validate(run.axis.empty() ? where : run.axis);
  const auto& current = run.dataset(capture::kCurrent).values;
  const auto& force = run.dataset(capture::kHammerForce).values;
  ImpulseRecord record;
  record.source = where;
  record.sample_rate_hz = run.sample_rate_hz;
  if (run.has_dataset(capture::kTime) && !run.dataset(capture::kTime).values.empty()) {
    record.start_time_s = run.dataset(capture::kTime).values.front();
  }
  record.hammer_force_N = force;
  if (run.has_dataset(capture::kVelocity)) {
    record.motor_velocity_rad_per_s = run.dataset(capture::kVelocity).values;
  }
  record.motor_torque_Nm.resize(current.size());
  std::transform(current.begin(), current.end(), record.motor_torque_Nm.begin(),
                 [&axis](double i) { return axis.torque_constant_Nm_per_A * i; });  // T_m = K_t·i
  record.screw_lead_mm = axis.screw_lead_mm;
  record.efficiency = axis.efficiency;
  return record;
}

FrfResult estimate_frf(const capture::Run& run, const capture::AxisParameters& axis,
                       const FrfOptions& options) {
  return estimate_frf(impulse_record(run, axis), options);
}

}  // namespace drivecal::frf
