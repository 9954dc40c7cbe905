#pragma once
// Synthesis and tuning of the Kalman compensator for one axis (docs/compensator.md, "Tuning").
// Pipeline: realise the fit (R1–R2), discretise (D1), balance and truncate (balanced_reduction),
// augment with the load-torque random walk (K2), then for each process-noise level the DARE (E1),
// the filter and its export (K3–K4), followed by the band limit of the estimate (output_filter,
// F1), its bandwidth and noise gain.
//
// The measurement noise r is the variance of white noise of one-sided PSD S_v sampled at 1/T:
//   r = S_v · 1/(2T)                                                                    (T1)
// The gain depends on q/r only; the tuning searches p = (log10(q/r), log10 f_c, Q) with NLopt
//   maximise  bandwidth_hz(p)           (±10 % criterion on |C(e^{jωT})·G_fit(jω)|, claimed up to
//                                        the model's band, model_band_max_hz)
//   subject to noise_rms_gain(p) ≤ max_noise_rms_gain                                  (T2)
// first globally (DIRECT-L over the box of the options, infeasible points scored below every
// feasible one), then locally (COBYLA with the constraint) from the best point found. Among equal
// bandwidths the lower noise gain wins. Deterministic: no random starts.

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/compensator/bandwidth.hpp"
#include "drivecal/compensator/dare.hpp"
#include "drivecal/compensator/kalman_design.hpp"
#include "drivecal/compensator/measured_validation.hpp"
#include "drivecal/compensator/output_filter.hpp"
#include "drivecal/compensator/state_space.hpp"
#include "drivecal/modal/modal_fit.hpp"
#include "drivecal/modal/modal_model.hpp"

namespace drivecal::compensator {

struct CompensatorOptions {
  double sample_time_s = 1e-4;  // the runtime's sample time (1/profile sample_rate_hz), > 0
  // The noise limit (T2): RMS of the estimate's noise over the RMS of white measurement noise on u.
  // 5 (+14 dB): the compensated force signal may be at most five times as noisy as the raw one;
  // the raw signal itself is amplified 3–4× around the first mode by the structure.
  double max_noise_rms_gain = 5.0;
  double min_log10_noise_ratio = -12.0;  // search range of log10(q/r)
  double max_log10_noise_ratio = 12.0;
  int global_evaluations = 60;  // DIRECT-L evaluations in log10(q/r) (≥ 10)
  int local_evaluations = 40;   // COBYLA evaluations in log10(q/r) (≥ 0)
  BandwidthOptions bandwidth;   // criterion and grid; max_frequency_hz absent: Nyquist
  // The band limit of the estimate (F1); disabled: the Kalman filter's estimate itself.
  OutputFilterOptions output_filter;
  // The highest frequency up to which the fitted model was measured (the modal fit's band,
  // modal::ModalFitSummary::band_max_hz, where the FRF's coherence ends): the compensator's
  // bandwidth is claimed (CompensatorResult::bandwidth_hz) only up to it, since beyond it the fit
  // extrapolates and a bandwidth found there is the model's, not the machine's. The tuning itself
  // is not limited by it (it maximises the bandwidth on the fit over the whole scan, so that the
  // design does not give up bandwidth the machine may have). None: up to bandwidth.max_frequency_hz
  // or Nyquist.
  std::optional<double> model_band_max_hz;
  // The tuning maximises the bandwidth by a criterion this much tighter than bandwidth.tolerance
  // (±7 % for ±10 %), so that the model's own error (a few per cent where the FRF was measured
  // well) cannot carry the compensated response of the machine out of the ±10 % band (T3).
  double design_margin = 0.03;
  // The check on the measured FRF (measured_validation.hpp), used by the overload of
  // design_compensator that is given the measured FRF: the result's `measured` by this criterion,
  // and, with tune_on_measured, the tuning maximises min(bandwidth on the fit, bandwidth on the
  // measured FRF where |C·H1| leaves the band at a reliable point), both with the design margin.
  MeasuredValidationOptions measured;
  bool tune_on_measured = true;
  // z of the tuning's check (MeasuredValidationOptions::significance): the measured FRF limits a
  // design point where |C·H1| leaves the tuning's band by more than z standard errors of the
  // averaged data, not where its own noise alone carries it out.
  double measured_tuning_significance = 1.0;
  DareOptions dare;
  void validate() const;  // InputError naming the field
};

// One evaluated process-noise level (the tuning's trace, for reports).
struct TuningPoint {
  double log10_noise_ratio = 0.0;        // log10(q/r)
  double output_filter_corner_hz = 0.0;  // f_c of (F1); 0: no band limit
  double output_filter_quality = 0.0;    // Q of (F1)
  // On the fitted model by the tuning's criterion: tolerance − design_margin (T3).
  double bandwidth_hz = 0.0;
  // On the measured FRF by the same criterion, where |C·H1| leaves the band at a reliable point;
  // infinity when it does not (or no measured FRF is used): nothing measured limits the design.
  double measured_bandwidth_hz = std::numeric_limits<double>::infinity();
  // What the tuning maximises: min(bandwidth_hz, measured_bandwidth_hz).
  double tuned_bandwidth_hz() const { return std::min(bandwidth_hz, measured_bandwidth_hz); }
  double noise_rms_gain = 0.0;
  bool dare_converged = false;
  bool feasible = false;  // DARE converged and the noise limit holds
};

struct CompensatorResult {
  DiscreteStateSpace compensator;        // (K4) followed by (F1): what the runtime runs
  KalmanDesign design;                   // the Kalman filter alone (K3–K4)
  double output_filter_corner_hz = 0.0;  // f_c of (F1); 0: none
  double output_filter_quality = 0.0;    // Q of (F1)
  // Where the claim ends (model_band_max_hz, else the scan's end) and whether the compensated
  // response on the fit was still within the band there: the bandwidth is then at least this
  // (on the fit), but no more is claimed.
  double bandwidth_limit_hz = 0.0;
  bool bandwidth_at_limit = false;
  double process_noise_Nm2 = 0.0;      // q
  double measurement_noise_Nm2 = 0.0;  // r (T1)
  double bandwidth_hz = 0.0;  // compensated, on the fitted model (contract), ≤ bandwidth_limit_hz
  double extrapolated_bandwidth_hz = 0.0;   // the same without the claim's limit
  double design_bandwidth_hz = 0.0;         // the same by the tuning's criterion (T3)
  double uncompensated_bandwidth_hz = 0.0;  // |G_fit| alone
  // The check on the measured FRF by the contract's tolerance (the overload given the FRF).
  std::optional<MeasuredValidation> measured;
  // What the compensator is verified to reach: bandwidth_hz, or the measured bandwidth if lower.
  double verified_bandwidth_hz() const {
    return measured ? std::min(bandwidth_hz, measured->bandwidth_hz) : bandwidth_hz;
  }
  double noise_rms_gain = 0.0;         // (N1), ≤ max_noise_rms_gain
  double peak_gain = 0.0;              // max |C(e^{jωT})| up to Nyquist
  int model_states = 0;                // of the fit's realisation (R1)–(R2)
  int reduced_states = 0;              // after balanced_truncation (plant states used)
  double reduction_error_bound = 0.0;  // max change of |G| by the truncation
  std::vector<TuningPoint> trace;      // every evaluation, in order
  std::string brief_report() const;
};

// Designs and tunes the compensator for the fitted model. `noise_psd_Nm2_per_Hz` is the one-sided
// PSD of the noise on the disturbance torque u (frf::FrfData::output_noise_psd), > 0.
// Throws InputError for invalid options or model, a model whose static gain |G(0)| < 0.1 (the
// load torque would be unobservable), or when no process-noise level meets the noise limit.
CompensatorResult design_compensator(const modal::ModalModel& model, double noise_psd_Nm2_per_Hz,
                                     const CompensatorOptions& options = {});

// The same for a modal fit: its model, and its band's upper end (ModalFitSummary::band_max_hz) as
// model_band_max_hz (unless the options give a lower one).
CompensatorResult design_compensator(const modal::ModalFitResult& fit, double noise_psd_Nm2_per_Hz,
                                     const CompensatorOptions& options = {});

// The same, validated on (and, with options.tune_on_measured, tuned against) the measured FRF the
// fit came from (docs/compensator.md, "Validation on the measured FRF"): result.measured is set.
CompensatorResult design_compensator(const modal::ModalFitResult& fit, const frf::FrfData& measured,
                                     double noise_psd_Nm2_per_Hz,
                                     const CompensatorOptions& options = {});

}  // namespace drivecal::compensator
