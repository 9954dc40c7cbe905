#pragma once
// Options of the run-time chatter detector (docs/chatter.md, "Options").

#include <vector>

namespace drivecal::chatter {

// Signals one detector sums (their power spectra); all of the same kind and unit.
inline constexpr int kMaxChannels = 4;

// A frequency band [low_hz, high_hz], e.g. a structural (tool-tip) mode's neighbourhood.
struct FrequencyBand {
  double low_hz = 0.0;
  double high_hz = 0.0;
};

struct ChatterDetectorOptions {
  double sample_rate_hz = 10000.0;  // rate of push() (the scope rate), > 0
  int channels = 1;                 // 1 … kMaxChannels signals of the same kind, spectra summed
  int window_samples = 4096;        // FFT length N_w (Hann window), 64 … 65536
  int hop_samples = 250;            // one evaluation every hop: 1 … window, ≤ 50 ms
  double band_low_hz = 200.0;       // search band of the chatter line, 0 ≤ low < high ≤ Nyquist
  double band_high_hz = 2000.0;
  // Structural modes: when not empty the chatter line is searched only in these bands (within
  // the search band); the noise floor is still taken over the whole search band.
  std::vector<FrequencyBand> mode_bands;
  // Half-widths of the excluded neighbourhoods of the tooth-passing harmonics k·N·n and of the
  // spindle harmonics k·n (n the spindle's rotation frequency). 0: 2 bins for the tooth
  // harmonics, 1 bin for the spindle harmonics; < 0 (spindle only): no spindle exclusion.
  double tooth_exclusion_half_width_hz = 0.0;
  double spindle_exclusion_half_width_hz = 0.0;
  // The spindle harmonics are excluded only when they are at least this many bins apart (a
  // coarser spectrum would lose most of the band); the forced ratio then rejects them. > 0.
  double spindle_min_spacing_bins = 6.0;
  // The forced power is that of the harmonic lines within [f / r, f · r] around the line f. > 1.
  double forced_band_ratio = 1.25;
  // Thresholds, indicator = min(snr / snr_on, forced_ratio / forced_ratio_on) (docs/chatter.md):
  double snr_on = 30.0;           // line power / (noise floor × 1.5 bins), > 1
  double forced_ratio_on = 0.1;   // line power / forced (harmonic) power near it, > 0
  double release_fraction = 0.5;  // an event ends below this indicator, (0, 1]
  int confirm_windows = 2;        // consecutive windows ≥ 1 to start an event, ≥ 1
  int release_windows = 4;        // consecutive windows < release_fraction to end it, ≥ 1
  double min_spindle_hz = 1.0;    // slower spindles: no harmonic exclusion (nothing cuts), > 0
  // A window whose spindle speed drifts by more than this fraction of its mean (difference of
  // the mean speeds of its older and newer halves) is not judged: the harmonics smear over the
  // bins while the speed changes (0.5 %: ±2 bins at 2 kHz with 4096 samples). > 0.
  double max_speed_variation = 0.005;
  // A window whose newer half's RMS differs from its older half's by more than this factor (or
  // its inverse) is not judged: a step in the forced vibration (tooth breakage, tip loss, an
  // engagement change) leaks beside the harmonics while it lies inside the window. A growing
  // chatter line is too small against the forced vibration's RMS at its onset to trip it.
  // Neither gate ends a running event. > 1.
  double max_level_change = 1.25;
  // A window whose indicator reaches this is judged despite the level gate (not despite the
  // speed gate or the samples' judge flag): the leakage of a step stays near 1 … 2. ≥ 1.
  double strong_indicator = 10.0;

  // Throws InputError whose where names the violated field ("chatter options: field
  // 'hop_samples'").
  void validate() const;

  // The effective half-widths (defaults resolved against the bin width).
  double bin_hz() const noexcept { return sample_rate_hz / window_samples; }
  double tooth_half_width_hz() const noexcept;
  double spindle_half_width_hz() const noexcept;  // < 0: none
};

}  // namespace drivecal::chatter
