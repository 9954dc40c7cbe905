#pragma once
// The wizard's quality gates (docs/wizard.md, "Quality gates"): after each recording and after
// the fit, what is wrong in plain language and what to do about it at the machine.

#include <optional>
#include <string>
#include <vector>

#include "drivecal/acquire/capture_job.hpp"

namespace drivecal::wizard {

inline constexpr std::size_t kMinPlateauSamples = 10;

struct GateOptions {
  double coherence_threshold = 0.8;  // γ² below this in a sub-band fails the impulse gate
  double coherence_low_hz = 20.0;    // band judged: [low, min(high, the FRF's range)]
  // 10 % above the target bandwidth: the compensator's claim rests on the FRF up to there.
  double coherence_high_hz = 275.0;
  double coherence_sub_band_hz = 40.0;  // width of the sub-bands the advice names
  int min_accepted_hits = 5;            // (at most the hits asked for)
  // Constant-speed time a plateau needs (the sweep's shortest plateaus, at the top speed, hold
  // about 0.07 s); at least kMinPlateauSamples samples.
  double min_plateau_s = 0.02;
  double target_bandwidth_hz = 250.0;  // compensated bandwidth the profile should reach
  void validate() const;               // InputError naming the field
};

struct GateResult {
  bool passed = true;
  // One sentence each: what is wrong, then what to do ("coherence below 0.8 between 150 and
  // 190 Hz: hit harder, closer to the nut").
  std::vector<std::string> problems;
  std::vector<std::string> notes;  // facts worth saying that do not fail the gate
};

// The coherence of an FRF over a band, and its worst sub-band.
struct CoherenceCheck {
  double band_low_hz = 0, band_high_hz = 0;
  double mean = 0;  // mean γ² over the band
  double worst_low_hz = 0, worst_high_hz = 0;
  double worst_mean = 0;  // lowest mean γ² of a sub-band (steps of a quarter width)
  std::size_t lines = 0;  // FRF lines in the band
};

// nullopt when the band holds fewer than 2 lines.
std::optional<CoherenceCheck> check_coherence(const std::vector<double>& frequency_hz,
                                              const std::vector<double>& coherence,
                                              double max_frequency_hz, const GateOptions& options);

// Plain-language advice for a rejected hit, from the FRF's reason ("double hit", "too weak", ...).
std::string hit_advice(const std::string& verdict);

GateResult judge_sweep(const acquire::CaptureSummary& summary, const GateOptions& options);
GateResult judge_impulse(const acquire::CaptureSummary& summary, int hits_wanted,
                         const std::optional<CoherenceCheck>& coherence,
                         const GateOptions& options);
// `fit_hz`: the bandwidth on the fitted model; `measured_hz`: on the measured FRF (if known).
GateResult judge_bandwidth(const std::string& axis, double fit_hz,
                           std::optional<double> measured_hz, const GateOptions& options);

}  // namespace drivecal::wizard
