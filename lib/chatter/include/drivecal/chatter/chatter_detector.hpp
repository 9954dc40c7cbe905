#pragma once
// Run-time chatter detector (issue 5 §6, docs/chatter.md): a sliding-window spectrum (Hann, FFT
// every hop) of one or more drive-derived signals; the strongest line away from the tooth-passing
// and spindle harmonics (optionally inside structural mode bands), compared with the forced
// (harmonic) power in the same band and with the noise floor, gives an indicator; hysteresis over
// consecutive windows gives chatter events. push() is noexcept and allocates nothing.

#include <array>
#include <memory>
#include <span>
#include <vector>

#include "drivecal/chatter/chatter_options.hpp"

namespace drivecal::chatter {

struct ChatterSample {
  double t_s = 0.0;
  std::array<double, kMaxChannels> value{};  // the first `channels` entries are used
  double spindle_speed_rad_per_s = 0.0;      // spindle speed (sign ignored), e.g. n ist S
  int flutes = 0;                            // teeth of the tool in the spindle (0: unknown)
  bool judge = true;  // false (air, entry/exit): a window containing it starts no event
};

// The latest evaluation.
struct ChatterWindow {
  double t_s = 0.0;     // centre of the window
  bool judged = false;  // every sample had judge = true, speed and level steady enough
  double dominant_frequency_hz = 0.0;  // strongest non-harmonic line (interpolated)
  double chatter_power = 0.0;          // its power above the noise (signal units², mean square)
  double forced_power = 0.0;           // harmonic lines within forced_band_ratio of the line
  double noise_floor_power = 0.0;      // mean noise power per bin (median / ln 2)
  double snr = 0.0;                    // chatter_power / (noise floor × 1.5 bins, Hann ENBW)
  double forced_ratio = 0.0;           // chatter_power / max(forced_power, noise × 1.5 bins)
  double indicator = 0.0;              // min(snr / snr_on, forced_ratio / forced_ratio_on)
  double spindle_hz = 0.0;             // mean spindle rotation frequency over the window
  double speed_variation = 0.0;        // |mean(newer half) − mean(older half)| / mean speed
  double tooth_frequency_hz = 0.0;     // N·n used for the exclusions (0: none)
  double level_change = 1.0;           // RMS of the newer half / RMS of the older half
};

struct ChatterEvent {
  double start_t_s = 0.0;     // centre of the first window of the confirming run
  double detected_t_s = 0.0;  // time of the sample at which it was confirmed
  double end_t_s = 0.0;       // centre of the first window of the releasing run (ongoing: latest)
  double dominant_frequency_hz = 0.0;  // of the window with the highest indicator
  double peak_indicator = 0.0;
  double peak_snr = 0.0;
  double peak_chatter_power = 0.0;
  bool ongoing = false;
};

class ChatterDetector {
 public:
  // Validates the options (InputError naming the field), plans the FFT and allocates everything.
  explicit ChatterDetector(const ChatterDetectorOptions& options);
  ~ChatterDetector();
  ChatterDetector(const ChatterDetector&) = delete;
  ChatterDetector& operator=(const ChatterDetector&) = delete;
  ChatterDetector(ChatterDetector&&) noexcept;
  ChatterDetector& operator=(ChatterDetector&&) noexcept;

  // One sample. Every hop_samples (once the window is full) the spectrum is evaluated inside this
  // call: cost O(channels · N_w log N_w). Returns true when last_window() is new. A sample with a
  // non-finite value is taken as 0 and makes its window unjudged.
  bool push(const ChatterSample& sample) noexcept;

  const ChatterWindow& last_window() const noexcept { return window_; }
  bool in_chatter() const noexcept { return event_.ongoing; }
  bool event_started() const noexcept { return started_; }       // at the last push
  bool event_ended() const noexcept { return ended_; }           // at the last push
  const ChatterEvent& event() const noexcept { return event_; }  // ongoing or last finished
  int events() const noexcept { return events_; }                // events started so far
  // Forgets the signal history and the events (a new program); keeps the plan.
  void reset() noexcept;

  const ChatterDetectorOptions& options() const noexcept { return options_; }
  double bin_hz() const noexcept { return options_.bin_hz(); }
  // Summed one-sided power per bin of the last evaluation (signal units², Parseval-scaled: the
  // bins of a sinusoid of amplitude A sum to A²/2), bin k at k·bin_hz().
  std::span<const double> power_spectrum() const noexcept { return power_; }

 private:
  void evaluate() noexcept;
  void update_events() noexcept;

  struct Fft;
  ChatterDetectorOptions options_;
  std::unique_ptr<Fft> fft_;
  std::vector<double> ring_;             // channels × N_w, sample-major per channel
  std::vector<double> speed_;            // N_w spindle speeds
  std::vector<unsigned char> unjudged_;  // N_w flags
  std::vector<double> hann_;
  std::vector<double> power_;            // N_w/2 + 1
  std::vector<unsigned char> kind_;      // per bin: 0 outside, 1 candidate, 2 harmonic
  std::vector<unsigned char> searched_;  // per bin: inside the search band and the mode bands
  std::size_t band_first_ = 1;           // search band bins [first, last]
  std::size_t band_last_ = 1;
  std::vector<double> scratch_;     // noise-floor median
  double window_power_gain_ = 1.0;  // N_w · Σw²
  long head_ = 0;                   // next write index
  long filled_ = 0;                 // samples in the ring (≤ N_w)
  long since_eval_ = 0;
  double speed_sum_ = 0.0;
  long unjudged_count_ = 0;
  int flutes_ = 0;
  double last_t_s_ = 0.0;
  ChatterWindow window_;
  ChatterEvent event_;
  int events_ = 0;
  bool started_ = false;
  bool ended_ = false;
  int run_ = 0;  // consecutive windows ≥ 1 (not in chatter) / < release (in chatter)
  double run_start_t_s_ = 0.0;
  bool samples_judged_ = false;  // every sample of the last window had judge = true
};

}  // namespace drivecal::chatter
