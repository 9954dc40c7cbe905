#pragma once
// Options of the FRF estimation from an impulse record (docs/frf.md). Every default is what a
// commissioning engineer gets without touching anything; FrfResult says what was actually used.

#include <cstddef>
#include <optional>

#include "drivecal/frf/hit_finder.hpp"

namespace drivecal::frf {

struct FrfOptions {
  HitFinderOptions hits;

  // Segment start before the main pulse's support begins, s. Must hold the force window's
  // margin and taper.
  double pretrigger_s = 0.005;
  // Mean removed from each hit's force and response: over this long before the pulse (cut at the
  // record's start and at the previous hit's window), s.
  double pre_hit_mean_s = 0.05;

  // Analysis window (pre-trigger included). None: automatic, decay_time_constants × the measured
  // response decay time constant, within [min_window_length_s, max_window_length_s] and at most
  // the shortest regular hit spacing (plus the pre-trigger), rounded up to a power-of-two number of
  // samples where that fits.
  std::optional<double> window_length_s;
  double decay_time_constants = 6.0;  // method-notes §4: truncation error < 0.5 %
  double min_window_length_s = 0.2;
  double max_window_length_s = 1.0;  // docs/frf.md: why not longer
  // FFT length (zero padding after the window). None: the next power of two ≥ window samples;
  // the line spacing is then Δf = fs / fft_length.
  std::optional<std::size_t> fft_length;

  // Force window: flat over the pulse's support widened by the margin on both sides, then a
  // raised-cosine taper of the given length, s.
  double force_window_margin_s = 0.0005;
  double force_window_taper_s = 0.0005;
  // Exponential window on force and response, falling to this value at the window's end
  // (τ = T_w / ln(1/final)). 1: no exponential window.
  double exponential_final_value = 0.01;

  // Frequency range: up to where the averaged hammer autospectrum has fallen by input_rolloff_dB
  // below its 0 Hz value, at most max_frequency_fraction·fs and max_frequency_hz if given.
  double input_rolloff_dB = 20.0;
  double max_frequency_fraction = 0.4;
  std::optional<double> max_frequency_hz;

  // Motion during the hits (docs/frf.md, "Hits on a moving axis"), when the record has a motor
  // velocity series. The axis was moving before a hit when |mean velocity| over the pre-hit span
  // exceeds moving_velocity_rad_per_s; such a hit is rejected (kMotionReversal) if within the
  // analysis window the velocity, smoothed over motion_smoothing_s, reverses or falls below
  // min_speed_fraction of the pre-hit speed. A hit at standstill is accepted with a warning.
  double moving_velocity_rad_per_s = 0.5;
  double min_speed_fraction = 0.2;
  double motion_smoothing_s = 0.001;

  // Output noise: the record before the first hit's pre-hit mean interval must be at least this
  // long to measure it (else the record after the last window is tried), s.
  double min_noise_record_s = 0.05;
  // With a motor velocity series the noise record is only the part where the axis moves steadily,
  // less this settling time after a start or a reversal (the structure rings after a start as
  // after a hit: 0.25 s are three decay time constants of a 40 Hz mode with ζ = 0.05), s.
  double noise_settle_s = 0.25;

  // Throws InputError naming the violated field ("FrfOptions.pretrigger_s").
  void validate() const;
};

}  // namespace drivecal::frf
