#include "drivecal/compensator/measured_validation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "drivecal/compensator/frequency_response.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::compensator {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// γ² is clamped into [kMinCoherence, 1 − kCoherenceMargin] for (V2): γ² = 1 (a noise-free line)
// would give an infinite weight, γ² = 0 a division by zero.
constexpr double kMinCoherence = 1e-6;
constexpr double kCoherenceMargin = 1e-9;

}  // namespace

void MeasuredValidationOptions::validate() const {
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw InputError("must be in (0, 1)", "MeasuredValidationOptions.tolerance");
  }
  if (!(smoothing_relative_width >= 0.0 && smoothing_relative_width <= 0.5)) {
    throw InputError("must be in [0, 0.5]", "MeasuredValidationOptions.smoothing_relative_width");
  }
  if (!(max_smoothing_relative_width >= smoothing_relative_width &&
        max_smoothing_relative_width <= 0.5)) {
    throw InputError("must be in [smoothing_relative_width, 0.5]",
                     "MeasuredValidationOptions.max_smoothing_relative_width");
  }
  if (!(max_start_hz >= 0.0) || !std::isfinite(max_start_hz)) {
    throw InputError("must be finite and ≥ 0", "MeasuredValidationOptions.max_start_hz");
  }
  if (min_lines < 1) throw InputError("must be at least 1", "MeasuredValidationOptions.min_lines");
  if (!(max_relative_error > 0.0) || !std::isfinite(max_relative_error)) {
    throw InputError("must be positive and finite", "MeasuredValidationOptions.max_relative_error");
  }
  if (!(significance >= 0.0) || !std::isfinite(significance)) {
    throw InputError("must be finite and ≥ 0", "MeasuredValidationOptions.significance");
  }
  if (!std::isfinite(channel_delay_s)) {
    throw InputError("must be finite", "MeasuredValidationOptions.channel_delay_s");
  }
}

std::string MeasuredValidation::brief_report() const {
  std::ostringstream out;
  out << "measured bandwidth " << bandwidth_hz << " Hz (|C·H1| within the band";
  if (left_band) {
    out << "; leaves it at " << first_outside_hz << " Hz with " << magnitude_at_first_outside;
  } else {
    out << " up to the end of the reliable data";
  }
  out << "); reliable data " << reliable_min_hz << "-" << reliable_max_hz << " Hz, "
      << lines_checked << " lines checked, worst deviation " << worst_deviation;
  return out.str();
}

MeasuredFrfCheck::MeasuredFrfCheck(const frf::FrfData& measured, const modal::ModalModel& fit,
                                   double max_frequency_hz,
                                   const MeasuredValidationOptions& options)
    : options_(options) {
  options.validate();
  const std::size_t n = measured.frequency_hz.size();
  if (measured.h1.size() != n || measured.coherence.size() != n) {
    throw InputError("frequency, H1 and coherence differ in length", "MeasuredFrfCheck: measured");
  }
  const double sigma_w = options.correct_exponential_window && measured.exponential_window_tau_s > 0
                             ? 1.0 / measured.exponential_window_tau_s
                             : 0.0;
  const bool informative = measured.averages >= 2;
  const double averages = static_cast<double>(std::max<std::size_t>(measured.averages, 1));
  for (std::size_t k = 0; k < n; ++k) {
    const double f = measured.frequency_hz[k];
    if (!(f > 0.0) || f > max_frequency_hz) continue;
    std::complex<double> ratio = measured.h1[k];
    if (options.channel_delay_s != 0.0) {
      // (V1') the fit's channel delay removed: the data's s includes the window's σ (always, the
      // lines are windowed whether or not the window is corrected for below).
      const double data_sigma =
          measured.exponential_window_tau_s > 0 ? 1.0 / measured.exponential_window_tau_s : 0.0;
      ratio *= std::exp(std::complex<double>(data_sigma, kTwoPi * f) * options.channel_delay_s);
    }
    if (sigma_w > 0.0) {
      const std::complex<double> windowed = fit.evaluate_s({sigma_w, kTwoPi * f});
      ratio *= std::abs(windowed) > 0.0 ? fit.evaluate(f) / windowed : 0.0;
    }
    const double g2 = std::clamp(measured.coherence[k], kMinCoherence, 1.0 - kCoherenceMargin);
    const double e2 = (1.0 - g2) / (2.0 * averages * g2);  // (V2)
    frequency_hz_.push_back(f);
    data_.push_back(ratio);
    weight_.push_back(
        informative && std::isfinite(ratio.real()) && std::isfinite(ratio.imag()) ? 1.0 / e2 : 0.0);
  }
  // Windows and errors. Each side of a point's window, [lo, i] and [i, hi], starts at the relative
  // half-width w (and half of min_lines) and grows line by line, up to
  // max_smoothing_relative_width, until its own error is ≤ √2·max_relative_error (then the whole
  // window's is about max_relative_error or less). A point is reliable when both sides get there:
  // data on one side only (the coherence lost above it) do not verify it.
  //
  // The error of a window's weighted mean counts the correlation of its lines (V3): the exponential
  // window correlates the noise of lines m apart by Re ρ_m = 1/(1 + (π τ m Δf)²) (docs/modal-fit.md
  // eq. E3), so with the weights w_j = 1/e_j² and s_j = √w_j = 1/e_j
  //   ε² = Q / (Σ_j w_j)²,   Q = Σ_j Σ_l s_j s_l Re ρ_{j−l},   W = 1/ε² = (Σ w)² / Q
  // (W = Σ w for independent lines). Counting the lines as independent understated ε by up to
  // √κ (κ = 4.6 on the independent plant's impulse FRF: 1.22 Hz lines, τ = 0.178 s).
  const std::size_t m = frequency_hz_.size();
  const double tau_data = measured.exponential_window_tau_s > 0 && options.correlated_lines
                              ? measured.exponential_window_tau_s
                              : 0.0;
  std::vector<double> root_weight(m);
  for (std::size_t k = 0; k < m; ++k) root_weight[k] = std::sqrt(weight_[k]);
  const auto correlation = [&](std::size_t j, std::size_t l) {
    if (j == l) return 1.0;
    if (tau_data <= 0.0) return 0.0;
    const double x = std::numbers::pi * tau_data * (frequency_hz_[j] - frequency_hz_[l]);
    return 1.0 / (1.0 + x * x);
  };
  // s_k Σ_{l ∈ [a, b]} s_l Re ρ_{kl}, k outside [a, b].
  const auto cross = [&](std::size_t k, std::size_t a, std::size_t b) {
    double q = 0.0;
    if (tau_data > 0.0) {
      for (std::size_t l = a; l <= b; ++l) q += root_weight[l] * correlation(k, l);
    }
    return root_weight[k] * q;
  };
  const auto quadratic = [&](std::size_t a, std::size_t b) {
    double q = 0.0;
    for (std::size_t j = a; j <= b; ++j) {
      q += weight_[j];
      if (j > a) q += 2.0 * cross(j, a, j - 1);
    }
    return q;
  };
  std::vector<double> cumulative(m + 1, 0.0);  // Σ weight_[0 … k−1]
  for (std::size_t k = 0; k < m; ++k) cumulative[k + 1] = cumulative[k] + weight_[k];
  const auto sum = [&](std::size_t a, std::size_t b) { return cumulative[b + 1] - cumulative[a]; };
  // The effective weight W = 1/ε² of [a, b] from its Q.
  const auto effective = [&](std::size_t a, std::size_t b, double q) {
    const double s = sum(a, b);
    return q > 0.0 ? s * s / q : 0.0;
  };
  const double w = options.smoothing_relative_width, w_max = options.max_smoothing_relative_width;
  const double side_weight = 1.0 / (2.0 * options.max_relative_error * options.max_relative_error);
  const double total_weight = 1.0 / (options.max_relative_error * options.max_relative_error);
  const std::size_t half = (options.min_lines - 1) / 2;
  lo_.resize(m);
  hi_.resize(m);
  error_.assign(m, std::numeric_limits<double>::infinity());
  std::vector<bool> supported(m, false);
  // Only the lines up to the end of the checked range are needed (below): the scan stops at the
  // first unreliable point after a reliable start, or when no start is found by max_start_hz.
  bool started = false;
  for (std::size_t i = 0; i < m; ++i) {
    const double f = frequency_hz_[i];
    std::size_t a = i, b = i;
    while (a > 0 && (frequency_hz_[a - 1] >= f / (1.0 + w) || i - a < half)) --a;
    while (b + 1 < m && (frequency_hz_[b + 1] <= f * (1.0 + w) || b - i < half)) ++b;
    double q_left = quadratic(a, i), q_right = quadratic(i, b), q_all = quadratic(a, b);
    // One more line on the left (right): Q of that side and of the whole window grow by its weight
    // and twice its correlated products with the lines already in them.
    const auto extend_left = [&] {
      --a;
      q_left += weight_[a] + 2.0 * cross(a, a + 1, i);
      q_all += weight_[a] + 2.0 * cross(a, a + 1, b);
    };
    const auto extend_right = [&] {
      ++b;
      q_right += weight_[b] + 2.0 * cross(b, i, b - 1);
      q_all += weight_[b] + 2.0 * cross(b, a, b - 1);
    };
    while (effective(a, i, q_left) < side_weight && a > 0 &&
           frequency_hz_[a - 1] >= f / (1.0 + w_max)) {
      extend_left();
    }
    while (effective(i, b, q_right) < side_weight && b + 1 < m &&
           frequency_hz_[b + 1] <= f * (1.0 + w_max)) {
      extend_right();
    }
    // Then both sides together, the lighter one first, until the whole window reaches its error:
    // two sides each just short of √2·max_relative_error (the lines of an anti-resonance on both
    // sides) still make a reliable point when their neighbours within w_max carry the rest.
    while (effective(a, b, q_all) < total_weight) {
      const bool can_a = a > 0 && frequency_hz_[a - 1] >= f / (1.0 + w_max);
      const bool can_b = b + 1 < m && frequency_hz_[b + 1] <= f * (1.0 + w_max);
      if (!can_a && !can_b) break;
      if (can_a && (!can_b || effective(a, i, q_left) <= effective(i, b, q_right))) {
        extend_left();
      } else {
        extend_right();
      }
    }
    lo_[i] = a;
    hi_[i] = b;
    // A side that reaches the end of the data (the FRF's lowest or highest line) has nothing more
    // to borrow: it counts as supported, the whole window's error decides.
    supported[i] = (effective(a, i, q_left) >= side_weight || a == 0) &&
                   (effective(i, b, q_right) >= side_weight || b + 1 == m);
    const double total = effective(a, b, q_all);
    error_[i] = total > 0.0 ? 1.0 / std::sqrt(total) : std::numeric_limits<double>::infinity();
    const bool ok = supported[i] && error_[i] <= options.max_relative_error;
    if (started ? !ok : (!ok && f > options.max_start_hz)) break;
    started = started || ok;
  }
  // The check starts at the first reliable point, if it lies at or below max_start_hz, and ends
  // before the first unreliable one after it.
  const auto reliable = [&](std::size_t i) {
    return supported[i] && error_[i] <= options.max_relative_error;
  };
  first_point_ = 0;
  while (first_point_ < m && !reliable(first_point_) &&
         frequency_hz_[first_point_] <= options.max_start_hz) {
    ++first_point_;
  }
  if (first_point_ < m && reliable(first_point_)) {
    reliable_points_ = first_point_;
    while (reliable_points_ < m && reliable(reliable_points_)) ++reliable_points_;
    reliable_min_hz_ = frequency_hz_[first_point_];
    reliable_max_hz_ = frequency_hz_[reliable_points_ - 1];
  } else {
    first_point_ = reliable_points_ = 0;
  }
}

MeasuredValidation MeasuredFrfCheck::check(const DiscreteStateSpace& compensator,
                                           bool stop_at_first_outside) const {
  MeasuredValidation v;
  v.reliable_min_hz = reliable_min_hz_;
  v.reliable_max_hz = reliable_max_hz_;
  if (reliable_points_ == 0) return v;
  const TransferEvaluator c(compensator);
  // ρ of every line the reliable points' windows need, computed on demand.
  std::vector<std::complex<double>> rho(hi_[reliable_points_ - 1] + 1);
  std::size_t computed = 0;
  double previous_f = 0.0, previous_deviation = 0.0;
  computed = lo_[first_point_];
  for (std::size_t i = first_point_; i < reliable_points_; ++i) {
    for (; computed <= hi_[i]; ++computed) {
      rho[computed] = c.frequency_response(frequency_hz_[computed]) * data_[computed];
    }
    std::complex<double> sum = 0.0;
    double weights = 0.0;
    for (std::size_t j = lo_[i]; j <= hi_[i]; ++j) {
      sum += weight_[j] * rho[j];
      weights += weight_[j];
    }
    const double magnitude = std::abs(sum / weights);
    const double f = frequency_hz_[i];
    // Beyond the band by more than z·ε counts (z = 0: any excursion); NaN: outside.
    const double raw_deviation = std::abs(magnitude - 1.0);
    const double deviation = raw_deviation - options_.significance * error_[i];
    ++v.lines_checked;
    v.frequency_hz.push_back(f);
    v.magnitude.push_back(magnitude);
    v.relative_error.push_back(error_[i]);
    v.worst_deviation = std::max(v.worst_deviation, raw_deviation);
    if (!(deviation <= options_.tolerance)) {
      if (!v.left_band) {
        v.left_band = true;
        v.first_outside_hz = f;
        v.magnitude_at_first_outside = magnitude;
        // The crossing, linear in the deviation between the last point inside and this one.
        if (i == first_point_) {
          v.bandwidth_hz = 0.0;
        } else if (std::isfinite(deviation) && deviation > previous_deviation) {
          const double t =
              (options_.tolerance - previous_deviation) / (deviation - previous_deviation);
          v.bandwidth_hz = previous_f + t * (f - previous_f);
        } else {
          v.bandwidth_hz = previous_f;
        }
      }
      if (stop_at_first_outside) return v;
    }
    previous_f = f;
    previous_deviation = deviation;
  }
  if (!v.left_band) v.bandwidth_hz = reliable_max_hz_;
  return v;
}

MeasuredValidation validate_on_measured_frf(const DiscreteStateSpace& compensator,
                                            const frf::FrfData& measured,
                                            const modal::ModalModel& fit,
                                            const MeasuredValidationOptions& options) {
  return MeasuredFrfCheck(measured, fit, 0.5 / compensator.sample_time_s, options)
      .check(compensator);
}

}  // namespace drivecal::compensator
