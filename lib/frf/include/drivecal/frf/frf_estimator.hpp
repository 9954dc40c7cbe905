#pragma once
// The disturbance FRF G = T_m / T_c from a continuous impulse record (docs/frf.md):
//   input  T_c = F_hammer · l / (2π·η)  [N·m]   (contract eq. 2, the hammer force in contract sign)
//   output T_m = K_t · i                [N·m]
// Hits are found and judged (hit_finder.hpp), each accepted hit is windowed (windows.hpp) and
// transformed with FFTW, and the auto and cross spectra averaged over the accepted hits give
// H1 = S_xy/S_xx, H2 = S_yy/S_yx and γ² = |S_xy|²/(S_xx·S_yy).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/capture/axis_parameters.hpp"
#include "drivecal/capture/capture.hpp"
#include "drivecal/frf/frf_data.hpp"
#include "drivecal/frf/frf_options.hpp"
#include "drivecal/frf/hit_decision.hpp"
#include "drivecal/frf/hit_finder.hpp"

namespace drivecal::frf {

// One impulse record, already in SI: the hammer force and the motor torque on one time base.
struct ImpulseRecord {
  std::string source;                   // names the record in messages ("cap.h5: /runs/impulse_x")
  double sample_rate_hz = 0;            // > 0
  double start_time_s = 0;              // time of sample 0 (hit times are reported on this clock)
  std::vector<double> hammer_force_N;   // contract sign: positive pushes the table toward −
  std::vector<double> motor_torque_Nm;  // T_m = K_t·i, same length
  // Motor shaft velocity Ω, same length; empty: unknown (the motion rule of docs/frf.md, "Hits on
  // a moving axis", is then not applied).
  std::vector<double> motor_velocity_rad_per_s;
  double screw_lead_mm = 0;  // l, > 0
  double efficiency = 0;     // η, 0 < η ≤ 1

  // Throws InputError naming `source` and the field.
  void validate() const;
};

// Which rule set the upper end of the frequency range.
enum class FrequencyLimit { kInputRolloff, kSampleRateFraction, kUserLimit };

// "hammer spectrum roll-off", "fraction of the sample rate", "max_frequency_hz".
const char* to_string(FrequencyLimit limit) noexcept;

// The hit decisions and the analysis window, before any spectrum is computed.
struct HitAnalysis {
  std::vector<HitDecision> hits;
  std::size_t accepted = 0;
  double force_baseline_N = 0;       // median of the force record
  double force_noise_std_N = 0;      // σ_F (median absolute deviation)
  double detection_threshold_N = 0;  // on |F − F₀|
  // Amplitude decay time constant of the response to the hits whose force is usable (energy
  // envelope of their force-weighted mean response, docs/frf.md); none if it could not be
  // measured above the noise.
  std::optional<double> response_decay_time_constant_s;
  std::size_t window_samples = 0;  // analysis window incl. pre-trigger
  std::size_t pretrigger_samples = 0;
  double window_length_s = 0;
  bool window_automatic = true;
  double output_noise_std_Nm = 0;  // σ of T_m in the noise record (0 if none)
  std::size_t noise_record_begin = 0, noise_record_end = 0;  // the samples it came from
  std::vector<std::string> warnings;
  HitScan force_scan;  // the hit finder's view of the force (hits[k] ↔ force_scan.hits[k])
};

struct FrfResult {
  FrfData frf;
  std::vector<HitDecision> hits;
  FrfOptions options;  // as given

  // What was used.
  std::size_t window_samples = 0;
  std::size_t pretrigger_samples = 0;
  double window_length_s = 0;
  bool window_automatic = true;
  std::size_t fft_length = 0;
  double frequency_resolution_hz = 0;  // Δf = fs / fft_length
  double max_frequency_hz = 0;         // upper end of frf.frequency_hz's range
  FrequencyLimit frequency_limit = FrequencyLimit::kSampleRateFraction;
  double input_rolloff_frequency_hz = 0;  // where S_xx fell by input_rolloff_dB (0: never)
  std::optional<double> response_decay_time_constant_s;
  double force_baseline_N = 0;
  double force_noise_std_N = 0;
  double detection_threshold_N = 0;
  double output_noise_std_Nm = 0;
  // Averaged one-sided energy spectral densities on frf.frequency_hz, 2·|Δt·X|², (N·m·s)² per
  // hit: the hammer's (input) and the response's (output).
  std::vector<double> input_energy_spectrum;
  std::vector<double> output_energy_spectrum;
  std::vector<std::string> warnings;

  // A few lines for a terminal: hits accepted/rejected with reasons, window, τ, range.
  std::string brief_report() const;
};

// Finds and judges the hits and fixes the analysis window. Never throws for bad data (no hits,
// all rejected): the decisions say why; throws InputError for invalid options or records.
HitAnalysis analyse_hits(const ImpulseRecord& record, const FrfOptions& options = {});

// The FRF over the accepted hits. Throws InputError naming the record when no hit is found or
// none is accepted (the message lists each hit's reason), or for invalid options or records.
FrfResult estimate_frf(const ImpulseRecord& record, const FrfOptions& options = {});

// The record of an impulse run: T_m = K_t·current, F = hammer_force, Ω = velocity where the run
// has it, the time base from the run's sample rate and the first `time` value. Throws InputError
// naming the run if it is not an impulse run or lacks a dataset, or if the datasheet is invalid.
ImpulseRecord impulse_record(const capture::Run& run, const capture::AxisParameters& axis);

// estimate_frf(impulse_record(run, axis), options).
FrfResult estimate_frf(const capture::Run& run, const capture::AxisParameters& axis,
                       const FrfOptions& options = {});

}  // namespace drivecal::frf
