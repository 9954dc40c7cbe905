#include "drivecal/modal/weighted_frf.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "drivecal/core/error.hpp"

namespace drivecal::modal {

namespace {
// γ² may exceed 1 by rounding in an estimator; more than this is an error in the data.
constexpr double kCoherenceRoundingTolerance = 1e-6;

[[noreturn]] void option_error(const std::string& field, const std::string& what) {
  throw InputError("modal fit options: " + what, "WeightingOptions." + field);
}
[[noreturn]] void data_error(const std::string& field, const std::string& what,
                             const std::string& hint = {}) {
  throw InputError("FRF data: " + what, "FrfData." + field, hint);
}
std::string indexed(const char* name, std::size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}
}  // namespace

void WeightingOptions::validate() const {
  if (band_min_hz && (!std::isfinite(*band_min_hz) || *band_min_hz < 0)) {
    option_error("band_min_hz", "must be finite and ≥ 0");
  }
  if (band_max_hz && (!std::isfinite(*band_max_hz) || *band_max_hz <= 0)) {
    option_error("band_max_hz", "must be finite and > 0");
  }
  if (band_min_hz && band_max_hz && *band_min_hz >= *band_max_hz) {
    option_error("band_max_hz", "must exceed band_min_hz");
  }
  if (!(auto_band_max_hz > 0 && std::isfinite(auto_band_max_hz))) {
    option_error("auto_band_max_hz", "must be finite and > 0");
  }
  if (!(auto_band_min_coherence >= 0 && auto_band_min_coherence < 1)) {
    option_error("auto_band_min_coherence", "must be in [0, 1)");
  }
  if (!(trusted_relative_error > 0 && std::isfinite(trusted_relative_error))) {
    option_error("trusted_relative_error", "must be finite and > 0");
  }
  if (!(auto_band_relative_width >= 0 && auto_band_relative_width < 1)) {
    option_error("auto_band_relative_width", "must be in [0, 1)");
  }
  if (auto_band_smoothing_lines < 1) option_error("auto_band_smoothing_lines", "must be ≥ 1");
  if (!(coherence_epsilon > 0 && coherence_epsilon <= 1)) {
    option_error("coherence_epsilon", "must be in (0, 1]");
  }
  if (!(magnitude_floor_fraction > 0 && magnitude_floor_fraction < 1)) {
    option_error("magnitude_floor_fraction", "must be in (0, 1)");
  }
  if (min_lines < 8) option_error("min_lines", "must be ≥ 8");
}

double line_correlation(double window_tau_s, double line_spacing_hz) {
  if (!(window_tau_s >= 0) || !std::isfinite(window_tau_s)) {
    throw InputError("must be finite and ≥ 0", "line_correlation: window_tau_s");
  }
  if (!(line_spacing_hz > 0) || !std::isfinite(line_spacing_hz)) {
    throw InputError("must be finite and > 0", "line_correlation: line_spacing_hz");
  }
  if (window_tau_s == 0) return 1.0;
  // κ = Σ_m 1/(1 + a²m²) = (π/a)·coth(π/a), a = πτΔf; → 1 for a ≫ 1 (a window much shorter than
  // the line spacing's period leaves the lines independent).
  const double a = std::numbers::pi * window_tau_s * line_spacing_hz;
  const double x = std::numbers::pi / a;
  return std::max(1.0, x / std::tanh(x));
}

WeightedFrf make_weighted_frf(const frf::FrfData& data, const WeightingOptions& options) {
  options.validate();
  const std::size_t n = data.frequency_hz.size();
  if (n == 0) data_error("frequency_hz", "no lines", "estimate the FRF first");
  const bool use_h2 = options.estimator == FrfEstimator::h2;
  const auto& h = use_h2 ? data.h2 : data.h1;
  const char* h_name = use_h2 ? "h2" : "h1";
  if (h.size() != n) {
    data_error(h_name, std::to_string(h.size()) + " values for " + std::to_string(n) + " lines");
  }
  if (!data.coherence.empty() && data.coherence.size() != n) {
    data_error("coherence", std::to_string(data.coherence.size()) + " values for " +
                                std::to_string(n) + " lines");
  }
  if (!std::isfinite(data.exponential_window_tau_s) || data.exponential_window_tau_s < 0) {
    data_error("exponential_window_tau_s", "must be finite and ≥ 0");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double f = data.frequency_hz[i];
    if (!std::isfinite(f) || f <= 0) data_error(indexed("frequency_hz", i), "not finite and > 0");
    if (i > 0 && f <= data.frequency_hz[i - 1]) {
      data_error(indexed("frequency_hz", i), "not ascending");
    }
    if (!std::isfinite(h[i].real()) || !std::isfinite(h[i].imag())) {
      data_error(indexed(h_name, i), "not finite");
    }
    if (!data.coherence.empty()) {
      const double c = data.coherence[i];
      if (!std::isfinite(c) || c < 0 || c > 1 + kCoherenceRoundingTolerance) {
        data_error(indexed("coherence", i), "not in [0, 1]");
      }
    }
  }
  const auto coherence_at = [&](std::size_t i) {
    return data.coherence.empty() ? 1.0 : std::min(1.0, data.coherence[i]);
  };

  // The local coherence of line i: the median γ² over f/(1 + r) … f·(1 + r), at least
  // auto_band_smoothing_lines lines centred on it.
  const double r = options.auto_band_relative_width;
  const std::size_t half = options.auto_band_smoothing_lines / 2;
  std::vector<double> window;
  const auto local_coherence = [&](std::size_t i) {
    const double f = data.frequency_hz[i];
    std::size_t lo = i >= half ? i - half : 0;
    std::size_t hi = std::min(n - 1, i + half);
    while (lo > 0 && data.frequency_hz[lo - 1] >= f / (1.0 + r)) --lo;
    while (hi + 1 < n && data.frequency_hz[hi + 1] <= f * (1.0 + r)) ++hi;
    window.clear();
    for (std::size_t k = lo; k <= hi; ++k) window.push_back(coherence_at(k));
    const std::size_t m = window.size() / 2;
    std::nth_element(window.begin(), window.begin() + static_cast<std::ptrdiff_t>(m), window.end());
    if (window.size() % 2 == 1) return window[m];
    const double upper = window[m];
    return 0.5 * (upper + *std::max_element(window.begin(),
                                            window.begin() + static_cast<std::ptrdiff_t>(m)));
  };
  // Scanning up from the first line whose local coherence reaches `threshold`, the last line before
  // it first falls below (n: never reached; at most the line at or above `cap_hz`).
  const auto coherent_until = [&](double threshold, double cap_hz) {
    std::size_t first = n;
    for (std::size_t i = 0; i < n; ++i) {
      const bool good = local_coherence(i) >= threshold;
      if (first == n) {
        if (good) first = i;
      } else if (!good) {
        return i - 1;
      }
      if (first != n && data.frequency_hz[i] >= cap_hz) return i;
    }
    return first == n ? n : n - 1;
  };

  // Band: the lines inside [min, max]; the automatic upper end where the local coherence first
  // falls below auto_band_min_coherence after it first reached it.
  double band_min = options.band_min_hz.value_or(data.frequency_hz.front());
  double band_max = data.frequency_hz.back();
  if (options.band_max_hz) {
    band_max = *options.band_max_hz;
  } else if (!data.coherence.empty()) {
    const std::size_t last =
        coherent_until(options.auto_band_min_coherence, options.auto_band_max_hz);
    if (last == n) {
      data_error("coherence", "below the automatic band's minimum on every line",
                 "check the hits, or give WeightingOptions.band_max_hz");
    }
    band_max = data.frequency_hz[last];
  }
  if (!options.band_max_hz) band_max = std::min(band_max, options.auto_band_max_hz);

  WeightedFrf out;
  out.window_decay_rate_per_s =
      data.exponential_window_tau_s > 0 ? 1.0 / data.exponential_window_tau_s : 0.0;
  double max_magnitude = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = data.frequency_hz[i];
    if (f < band_min || f > band_max) continue;
    out.frequency_hz.push_back(f);
    out.h.push_back(h[i]);
    out.coherence.push_back(coherence_at(i));
    max_magnitude = std::max(max_magnitude, std::abs(h[i]));
  }
  if (out.size() < options.min_lines) {
    throw InputError("modal fit: " + std::to_string(out.size()) + " FRF lines in the band [" +
                         std::to_string(band_min) + ", " + std::to_string(band_max) +
                         "] Hz, fewer than " + std::to_string(options.min_lines),
                     "WeightingOptions.band_min_hz/band_max_hz",
                     "widen the band or measure a finer frequency resolution");
  }
  if (!(max_magnitude > 0)) data_error(h_name, "zero on every line of the band");
  out.band_min_hz = out.frequency_hz.front();
  out.band_max_hz = out.frequency_hz.back();
  out.line_correlation =
      line_correlation(data.exponential_window_tau_s,
                       (out.band_max_hz - out.band_min_hz) / static_cast<double>(out.size() - 1));
  // The trusted band: where one line measures |G| to trusted_relative_error (1σ) or better.
  out.trusted_max_hz = out.band_max_hz;
  if (!data.coherence.empty() && data.averages > 0) {
    const double e = options.trusted_relative_error;
    const double threshold = 1.0 / (1.0 + 2.0 * static_cast<double>(data.averages) * e * e);
    const std::size_t last = coherent_until(threshold, out.band_max_hz);
    out.trusted_max_hz =
        last == n ? out.band_min_hz
                  : std::clamp(data.frequency_hz[last], out.band_min_hz, out.band_max_hz);
  }

  out.magnitude_floor = options.magnitude_floor_fraction * max_magnitude;
  out.weight.resize(out.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double c = out.coherence[i];
    double w = std::sqrt(c / (1.0 - c + options.coherence_epsilon));
    if (options.relative_error) w /= std::max(std::abs(out.h[i]), out.magnitude_floor);
    out.weight[i] = w;
  }
  return out;
}

void set_channel_delay(WeightedFrf& data, double delay_s) {
  if (!std::isfinite(delay_s)) {
    throw InputError("must be finite", "set_channel_delay: delay_s");
  }
  const double change_s = delay_s - data.channel_delay_s;
  if (change_s == 0.0) return;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const std::complex<double> s(data.window_decay_rate_per_s,
                                 2.0 * std::numbers::pi * data.frequency_hz[i]);
    data.h[i] *= std::exp(s * change_s);  // H e^{s τ_d}: the delay-free G(s_f)
  }
  data.channel_delay_s = delay_s;
}

void reweight_with_model(WeightedFrf& data, const ModalModel& model,
                         const WeightingOptions& options) {
  if (!options.relative_error) return;
  for (std::size_t i = 0; i < data.size(); ++i) {
    const double c = data.coherence[i];
    const std::complex<double> s(data.window_decay_rate_per_s,
                                 2.0 * std::numbers::pi * data.frequency_hz[i]);
    data.weight[i] = std::sqrt(c / (1.0 - c + options.coherence_epsilon)) /
                     std::max(std::abs(model.evaluate_s(s)), data.magnitude_floor);
  }
}

}  // namespace drivecal::modal
