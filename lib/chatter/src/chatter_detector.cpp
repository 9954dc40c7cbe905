#include "drivecal/chatter/chatter_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "real_fft.hpp"

namespace drivecal::chatter {

struct ChatterDetector::Fft {
  explicit Fft(std::size_t n) : fft(n) {}
  detail::RealFft fft;
};

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Median of an exponentially distributed (χ², 2 degrees of freedom) bin power = mean · ln 2.
constexpr double kMedianToMean = 1.0 / std::numbers::ln2;
// A line's power over its Hann peak bin's power at δ = 0 (1 + 2 · 0.25), and Hann's equivalent
// noise bandwidth in bins.
constexpr double kHannPeakToLine = 1.5;
constexpr double kHannNoiseBandwidthBins = 1.5;
// Floor of the noise power so that an all-zero signal gives snr = 0, not NaN.
constexpr double kTinyPower = std::numeric_limits<double>::min();

enum BinKind : unsigned char { kOutside = 0, kCandidate = 1, kHarmonic = 2 };

// Distance of f from the nearest positive multiple of base (orders ≥ 1).
double distance_to_harmonic(double f_hz, double base_hz) noexcept {
  const double order = std::max(1.0, std::round(f_hz / base_hz));
  return std::abs(f_hz - order * base_hz);
}

}  // namespace

ChatterDetector::ChatterDetector(const ChatterDetectorOptions& options) : options_(options) {
  options_.validate();
  const auto w = static_cast<std::size_t>(options_.window_samples);
  fft_ = std::make_unique<Fft>(w);
  ring_.assign(w * static_cast<std::size_t>(options_.channels), 0.0);
  speed_.assign(w, 0.0);
  unjudged_.assign(w, 0);
  hann_.resize(w);
  // Periodic Hann window w[n] = sin²(π n / N_w) (DFT-even).
  double sum_sq = 0.0;
  for (std::size_t n = 0; n < w; ++n) {
    const double s = std::sin(std::numbers::pi * static_cast<double>(n) / static_cast<double>(w));
    hann_[n] = s * s;
    sum_sq += hann_[n] * hann_[n];
  }
  window_power_gain_ = static_cast<double>(w) * sum_sq;
  power_.assign(w / 2 + 1, 0.0);
  kind_.assign(w / 2 + 1, kOutside);
  // The search band's bins (never DC) and, within it, the bins the line is searched in.
  const double df = options_.bin_hz();
  band_first_ =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(options_.band_low_hz / df)));
  band_last_ = std::min(w / 2, static_cast<std::size_t>(std::floor(options_.band_high_hz / df)));
  searched_.assign(w / 2 + 1, 0);
  for (std::size_t k = band_first_; k <= band_last_; ++k) {
    const double f = static_cast<double>(k) * df;
    bool inside = options_.mode_bands.empty();
    for (const FrequencyBand& b : options_.mode_bands) {
      inside = inside || (f >= b.low_hz && f <= b.high_hz);
    }
    searched_[k] = inside ? 1 : 0;
  }
  scratch_.assign(w / 2 + 1, 0.0);
}

ChatterDetector::~ChatterDetector() = default;
ChatterDetector::ChatterDetector(ChatterDetector&&) noexcept = default;
ChatterDetector& ChatterDetector::operator=(ChatterDetector&&) noexcept = default;

void ChatterDetector::reset() noexcept {
  std::fill(ring_.begin(), ring_.end(), 0.0);
  std::fill(speed_.begin(), speed_.end(), 0.0);
  std::fill(unjudged_.begin(), unjudged_.end(), 0);
  std::fill(power_.begin(), power_.end(), 0.0);
  head_ = filled_ = since_eval_ = 0;
  unjudged_count_ = 0;
  flutes_ = 0;
  last_t_s_ = 0.0;
  window_ = {};
  event_ = {};
  events_ = 0;
  started_ = ended_ = false;
  run_ = 0;
  run_start_t_s_ = 0.0;
  samples_judged_ = false;
}

bool ChatterDetector::push(const ChatterSample& sample) noexcept {
  started_ = ended_ = false;
  const long w = options_.window_samples;
  bool bad = !sample.judge;
  for (int c = 0; c < options_.channels; ++c) {
    double v = sample.value[static_cast<std::size_t>(c)];
    if (!std::isfinite(v)) {
      v = 0.0;
      bad = true;
    }
    ring_[static_cast<std::size_t>(c * w + head_)] = v;
  }
  const double speed = std::abs(sample.spindle_speed_rad_per_s);
  speed_[static_cast<std::size_t>(head_)] = std::isfinite(speed) ? speed : 0.0;
  unsigned char& flag = unjudged_[static_cast<std::size_t>(head_)];
  if (filled_ == w) unjudged_count_ -= flag;
  flag = bad ? 1 : 0;
  unjudged_count_ += flag;
  flutes_ = sample.flutes;
  last_t_s_ = sample.t_s;
  head_ = (head_ + 1) % w;
  if (filled_ < w) ++filled_;
  ++since_eval_;
  if (filled_ < w || since_eval_ < options_.hop_samples) return false;
  since_eval_ = 0;
  evaluate();
  update_events();
  return true;
}

void ChatterDetector::evaluate() noexcept {
  const long w = options_.window_samples;
  const std::size_t bins = power_.size();
  const double df = options_.bin_hz();
  std::fill(power_.begin(), power_.end(), 0.0);

  // Summed one-sided power spectrum of the mean-removed, Hann-windowed channels, scaled so that
  // Σ_k P_k is the mean square (Parseval with the window's power gain N_w·Σw²).
  std::span<double> in = fft_->fft.input();
  double older_sq = 0.0;  // Σ (x − mean)² over the older and the newer half, all channels
  double newer_sq = 0.0;
  for (int c = 0; c < options_.channels; ++c) {
    const double* x = ring_.data() + c * w;
    double mean = 0.0;
    for (long n = 0; n < w; ++n) mean += x[n];
    mean /= static_cast<double>(w);
    // Oldest first: ring [head, w) then [0, head); windowed into the FFT input, with the sums
    // of squares of the older and the newer half (level gate).
    const long tail = w - head_;
    const long half = w / 2;
    double* dst = in.data();
    const double* win = hann_.data();
    for (long n = 0; n < w; ++n) {
      const double d = x[n < tail ? head_ + n : n - tail] - mean;
      dst[n] = d * win[n];
      (n < half ? older_sq : newer_sq) += d * d;
    }
    fft_->fft.execute();
    const auto out = fft_->fft.output();
    for (std::size_t k = 0; k < bins; ++k) {
      const bool edge = k == 0 || 2 * k == static_cast<std::size_t>(w);
      power_[k] += (edge ? 1.0 : 2.0) * std::norm(out[k]) / window_power_gain_;
    }
  }

  ChatterWindow r;
  r.t_s = last_t_s_ - 0.5 * static_cast<double>(w - 1) / options_.sample_rate_hz;
  samples_judged_ = unjudged_count_ == 0;
  r.judged = samples_judged_;
  // Mean speed of the older and the newer half of the window: their difference is the drift
  // that smears the harmonics (a periodic ripple from the cut's torque does not).
  double older = 0.0;
  double newer = 0.0;
  for (long n = 0; n < w; ++n) {
    const long idx = n < w - head_ ? head_ + n : n - (w - head_);  // oldest first
    (2 * n < w ? older : newer) += speed_[static_cast<std::size_t>(idx)];
  }
  const double speed_mean = (older + newer) / static_cast<double>(w);
  r.spindle_hz = speed_mean / kTwoPi;
  const double half = static_cast<double>(w / 2);
  r.speed_variation =
      speed_mean > 0.0
          ? std::abs(newer / static_cast<double>(w - w / 2) - older / half) / speed_mean
          : 0.0;
  const bool steady_speed = r.speed_variation <= options_.max_speed_variation;
  // Level change between the halves: a step in the forced vibration (breakage, tip loss, an
  // engagement change) leaks beside the harmonics while it lies inside the window.
  r.level_change = older_sq > 0.0 ? std::sqrt(newer_sq / older_sq) : (newer_sq > 0.0 ? 1e9 : 1.0);
  const bool steady_level = r.level_change <= options_.max_level_change &&
                            r.level_change >= 1.0 / options_.max_level_change;
  const bool turning = r.spindle_hz >= options_.min_spindle_hz;
  r.tooth_frequency_hz = turning ? r.spindle_hz * std::max(1, flutes_) : 0.0;
  const double tooth_hw = options_.tooth_half_width_hz();
  const double spindle_hw = r.spindle_hz >= options_.spindle_min_spacing_bins * df
                                ? options_.spindle_half_width_hz()
                                : -1.0;

  // Classify the bins of the search band: harmonic (within the exclusion of k·N·n or k·n) or
  // candidate; the noise floor is the median of the candidates' power.
  std::size_t candidates = 0;
  for (std::size_t k = band_first_; k <= band_last_; ++k) {
    const double f = static_cast<double>(k) * df;
    bool harmonic = false;
    if (turning) {
      harmonic = distance_to_harmonic(f, r.tooth_frequency_hz) <= tooth_hw ||
                 (spindle_hw >= 0.0 && distance_to_harmonic(f, r.spindle_hz) <= spindle_hw);
    }
    kind_[k] = harmonic ? kHarmonic : kCandidate;
    if (!harmonic) scratch_[candidates++] = power_[k];
  }
  double noise = kTinyPower;
  if (candidates > 0) {
    const auto mid = scratch_.begin() + static_cast<long>(candidates / 2);
    std::nth_element(scratch_.begin(), mid, scratch_.begin() + static_cast<long>(candidates));
    noise = std::max(kTinyPower, *mid * kMedianToMean);
  }
  r.noise_floor_power = noise;

  // The strongest candidate bin inside the mode bands (or anywhere in the search band).
  long peak = -1;
  for (std::size_t k = band_first_; k <= band_last_; ++k) {
    if (kind_[k] != kCandidate || !searched_[k]) continue;
    if (peak < 0 || power_[k] > power_[static_cast<std::size_t>(peak)]) {
      peak = static_cast<long>(k);
    }
  }
  if (peak >= 0) {
    // Peak frequency: Gaussian (log-parabolic) interpolation of the three bins around the peak.
    double delta = 0.0;
    const auto p = static_cast<std::size_t>(peak);
    if (p >= 1 && p + 1 < bins && power_[p - 1] > 0.0 && power_[p] > 0.0 && power_[p + 1] > 0.0) {
      const double a = std::log(power_[p - 1]);
      const double b = std::log(power_[p]);
      const double c = std::log(power_[p + 1]);
      const double den = a - 2.0 * b + c;
      if (den < 0.0) delta = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
    }
    r.dominant_frequency_hz = (static_cast<double>(peak) + delta) * df;
    // The line's power from its peak bin alone (the neighbours may be excluded harmonics): a
    // sinusoid of power A²/2 at δ bins from bin k puts (2/3)·D(δ)²·A²/2 into it, with the Hann
    // kernel D(δ) = sinc(δ) / (1 − δ²) (D(0) = 1; Σw² = 3N/8).
    const double sinc =
        delta == 0.0 ? 1.0 : std::sin(std::numbers::pi * delta) / (std::numbers::pi * delta);
    const double kernel = sinc / (1.0 - delta * delta);
    const double line = power_[p] * kHannPeakToLine / (kernel * kernel);
    const double line_noise = kHannNoiseBandwidthBins * noise;
    r.chatter_power = std::max(0.0, line - line_noise);
    // The forced (harmonic) power near the line, in [f / r, f · r]: same signal path, similar
    // frequency, so the ratio does not depend on the transfer function from the cut to the
    // signal. Each harmonic's line power from its strongest bin within ±1 bin of k·base (base:
    // the spindle frequency when its harmonics are resolved, else the tooth frequency), over the
    // whole spectrum (not only the search band). The two tooth harmonics that bracket the line,
    // k·f_t ≤ f < (k + 1)·f_t, always count: regenerative chatter lies between them
    // (f_c = f_t (k + ε/2π)), and where the band is narrower than the tooth spacing (f below
    // f_t / (r − 1)) it may otherwise hold only the weak runout lines, so that whether the
    // strong tooth harmonic next to the line counts would hang on a band edge (docs/chatter.md
    // section 2, step 5).
    double forced = 0.0;
    const double base = spindle_hw >= 0.0 ? r.spindle_hz : r.tooth_frequency_hz;
    if (turning && base > 0.0) {
      auto add = [&](double order) {
        const auto centre = static_cast<long>(std::lround(order * base / df));
        double strongest = 0.0;
        for (long k = centre - 1; k <= centre + 1; ++k) {
          if (k >= 1 && k < static_cast<long>(bins)) {
            strongest = std::max(strongest, power_[static_cast<std::size_t>(k)]);
          }
        }
        forced += std::max(0.0, (strongest - noise) * kHannPeakToLine);
      };
      const double lo = r.dominant_frequency_hz / options_.forced_band_ratio;
      const double hi = r.dominant_frequency_hz * options_.forced_band_ratio;
      const double first = std::max(1.0, std::ceil(lo / base));
      double last = first - 1.0;
      for (double order = first; order * base <= hi; order += 1.0) {
        add(order);
        last = order;
      }
      // The bracketing tooth harmonics, in orders of base (N per tooth harmonic when base is the
      // spindle frequency), unless the band already counted them.
      const double per_tooth = std::max(1.0, std::round(r.tooth_frequency_hz / base));
      const double k = std::floor(r.dominant_frequency_hz / (per_tooth * base));
      for (const double order : {k * per_tooth, (k + 1.0) * per_tooth}) {
        if (order >= 1.0 && (order < first || order > last)) add(order);
      }
    }
    r.forced_power = forced;
    r.snr = r.chatter_power / line_noise;
    r.forced_ratio = r.chatter_power / std::max(r.forced_power, line_noise);
    r.indicator = std::min(r.snr / options_.snr_on, r.forced_ratio / options_.forced_ratio_on);
  }
  // The level gate guards against the leakage of a step, which stays near the thresholds; a line
  // far above them (a violently growing chatter changes the level) is judged. A speed drift
  // smears every harmonic and is never judged.
  r.judged =
      samples_judged_ && steady_speed && (steady_level || r.indicator >= options_.strong_indicator);
  window_ = r;
}

void ChatterDetector::update_events() noexcept {
  const ChatterWindow& r = window_;
  if (!event_.ongoing) {
    if (r.judged && r.indicator >= 1.0) {
      if (run_ == 0) run_start_t_s_ = r.t_s;
      ++run_;
    } else {
      run_ = 0;
    }
    if (run_ >= options_.confirm_windows) {
      event_ = {};
      event_.start_t_s = run_start_t_s_;
      event_.detected_t_s = last_t_s_;
      event_.end_t_s = r.t_s;
      event_.dominant_frequency_hz = r.dominant_frequency_hz;
      event_.peak_indicator = r.indicator;
      event_.peak_snr = r.snr;
      event_.peak_chatter_power = r.chatter_power;
      event_.ongoing = true;
      ++events_;
      started_ = true;
      run_ = 0;
    }
    return;
  }
  if (samples_judged_ && r.indicator > event_.peak_indicator) {
    event_.peak_indicator = r.indicator;
    event_.dominant_frequency_hz = r.dominant_frequency_hz;
  }
  event_.peak_snr = std::max(event_.peak_snr, r.snr);
  event_.peak_chatter_power = std::max(event_.peak_chatter_power, r.chatter_power);
  event_.end_t_s = r.t_s;
  // A speed drift does not end an event (chatter itself slows the spindle); unjudged samples
  // (air, the monitor's gate) do.
  const bool releasing = !samples_judged_ || r.indicator < options_.release_fraction;
  if (releasing) {
    if (run_ == 0) run_start_t_s_ = r.t_s;
    ++run_;
  } else {
    run_ = 0;
  }
  if (run_ >= options_.release_windows) {
    event_.end_t_s = run_start_t_s_;
    event_.ongoing = false;
    ended_ = true;
    run_ = 0;
  }
}

}  // namespace drivecal::chatter
