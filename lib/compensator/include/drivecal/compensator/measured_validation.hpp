#pragma once
// Validation of a compensator on the MEASURED FRF (docs/compensator.md, "Validation on the measured
// FRF"). validation.bandwidth_hz is the contract's criterion on the fitted model; the fit
// extrapolates and errs, and the compensator inverts it. This check puts the measured H1 in the
// model's place where the data can tell:
//
//   ρ_k = C(e^{jω_k T}) · G_fit(jω_k) · H1_k / G_fit(jω_k + σ_w)                           (V1)
//
// (σ_w = 1/τ of the exponential window: the data are G(jω + σ_w), the fit is the window-free G,
// so H1_k / G_fit(jω_k + σ_w) is the fit's error measured on line k and ρ_k the compensated
// response with that error; σ_w = 0: ρ_k = C·H1_k. With the fit's channel delay τ_d, H1_k is
// first multiplied by e^{(σ_w + jω_k) τ_d}, V1', options.channel_delay_s.) The random error of one
// line of H1 from n_d averages (Bendat & Piersol, normalised random error of |Ĥ|):
//
//   e_k = sqrt((1 − γ_k²) / (2 n_d γ_k²))                                                    (V2)
//
// and ρ is averaged over a window of lines around each line, weighted by 1/e_k², which gives R_k
// and its error, with the correlation c_m = 1/(1 + (π τ m Δf)²) that the exponential window puts
// between lines m apart (docs/modal-fit.md eq. E3):
//
//   ε_k² = Σ_j Σ_l c_{j−l}/(e_j e_l) / (Σ_j 1/e_j²)²                                          (V3)
//
// (= 1/Σ 1/e_j² for independent lines). Each side of the window starts at the relative half-width
// w (at least `min_lines` lines in all) and widens, up to w_max, until it alone carries an error
// ≤ √2·max_relative_error, and then both sides together (the lighter first, still within w_max)
// until the whole window's error is ≤ max_relative_error: a few lines of low coherence (an
// anti-resonance) are bridged by their neighbours, a point with good data on one side only (the
// coherence lost above it) is not (a side that reaches the FRF's first or last line has nothing
// more to borrow and counts as supported).
// Scanning up from the lowest line, a point is reliable while both sides reach their error and
// ε_k ≤ max_relative_error; the measured bandwidth is the frequency where |R| first leaves
// 1 ± tolerance by more than significance·ε_k (interpolated between the two lines), and the scan
// stops at the first unreliable point (reliable_max_hz, the coherence-limited upper end: beyond
// it the data cannot confirm a ±10 % band).

#include <complex>
#include <cstddef>
#include <string>
#include <vector>

#include "drivecal/compensator/state_space.hpp"
#include "drivecal/frf/frf_data.hpp"
#include "drivecal/modal/modal_model.hpp"

namespace drivecal::compensator {

struct MeasuredValidationOptions {
  double tolerance = 0.10;  // the contract's ±10 %, in (0, 1)
  // w: relative half-width of the averaging window, f/(1 + w) … f·(1 + w), in [0, 0.5].
  double smoothing_relative_width = 0.03;
  // w_max: how far each side of the window may widen to reach its error, in [w, 0.5] (±15 %: with
  // the lines' correlation (V3) a point needs more of them than independent lines would).
  double max_smoothing_relative_width = 0.15;
  std::size_t min_lines = 3;  // lines averaged at least (odd counts centre on the line), ≥ 1
  // A point is reliable while the error ε of its averaged ratio is at most this (1σ, relative):
  // 0.05 puts the band's edge 2σ from a correct response, 3σ with significance 1, so noise alone
  // rarely fails a point. (With the lines counted as independent, the first version's 0.025 was
  // about this in truth; at 0.025 with (V3) virtual-tnc's Y and Z lose reliability at their first
  // anti-resonance, 37–87 Hz.)
  double max_relative_error = 0.05;
  // The check starts at the first reliable line if that lies at or below this frequency, else
  // nothing is verified. The lowest lines of a short record (a 1 s window of a traversing axis)
  // can be unreliable; below ~10 Hz the compensated response is held at 1 by construction
  // (C(1)·G(0) = 1, the model's criterion covers it), so the check may start above them.
  double max_start_hz = 10.0;
  // Correct the data for the exponential window with the fit (V1); false: ρ = C·H1.
  bool correct_exponential_window = true;
  // Count the correlation the exponential window puts between neighbouring lines in the error ε
  // of a window's mean (V3); false: the lines count as independent (ε too small by up to √κ).
  bool correlated_lines = true;
  // z, ≥ 0: a point counts as outside the band only when |R| leaves 1 ± tolerance by more than
  // z·ε, i.e. when the data show it by z standard errors (1: by one, so at most ±15 % on |R| at
  // a reliable point); 0: any excursion of the averaged ratio, its noise included. The tuning uses
  // CompensatorOptions::measured_tuning_significance.
  double significance = 1.0;
  // τ_d, s: the measurement channel's delay the modal fit removed
  // (ModalFitSummary::channel_delay_s, docs/modal-fit.md §8a), removed from H1 in the same way,
  // H1_k·e^{s_k τ_d} with s_k = σ_w + jω_k (V1'), so that the check measures the same delay-free G
  // the compensator was designed for: the hammer channel's delay is not in the runtime path. |e^{s
  // τ_d}| = e^{σ_w τ_d}, so |ρ| changes only by that factor (|C·H1| = |C|·|H1|), but ρ's phase is
  // the plant's. 0: none. design_compensator(fit, measured, …) sets it from the fit.
  double channel_delay_s = 0.0;
  void validate() const;  // InputError naming the field
};

struct MeasuredValidation {
  // Up to where |C·H1| (V1) stays within 1 ± tolerance, at most reliable_max_hz; 0 when the first
  // line is outside or unreliable.
  double bandwidth_hz = 0.0;
  // The last reliable point before the first unreliable one (or the last line checked): the
  // coherence-limited upper end of the check. 0: not even the first line is reliable.
  double reliable_max_hz = 0.0;
  double reliable_min_hz = 0.0;  // where the check started (the first reliable line)
  // Whether the response left the band at a reliable point (else the bandwidth is the reliable
  // end: the machine may have more, but no more is verified).
  bool left_band = false;
  double first_outside_hz = 0.0;            // the first reliable point outside the band (left_band)
  double magnitude_at_first_outside = 0.0;  // |R| there
  double worst_deviation = 0.0;             // max ||R| − 1| over the reliable points checked
  std::size_t lines_checked = 0;
  // Per reliable point checked, for reports: frequency, |R|, ε.
  std::vector<double> frequency_hz, magnitude, relative_error;
  std::string brief_report() const;
};

// The check of (V1)–(V2) on one measured FRF, prepared once (the lines' data ratios, weights,
// windows and reliability do not depend on the compensator) and applied to many compensators (the
// tuning). `measured`: H1, coherence, averages, exponential_window_tau_s; `fit`: the fitted model.
// Lines above `max_frequency_hz` (the compensator's Nyquist frequency) are not checked. With fewer
// than two averages the coherence says nothing about the noise: every line is unreliable
// (bandwidth 0). InputError for invalid options or an FRF whose vectors disagree in length.
class MeasuredFrfCheck {
 public:
  MeasuredFrfCheck(const frf::FrfData& measured, const modal::ModalModel& fit,
                   double max_frequency_hz, const MeasuredValidationOptions& options = {});

  // `compensator` SISO, discrete. Stops at the first violation when `stop_at_first_outside` (the
  // tuning needs no more), else checks every reliable point.
  MeasuredValidation check(const DiscreteStateSpace& compensator,
                           bool stop_at_first_outside = false) const;

  // The coherence-limited upper end (independent of the compensator).
  double reliable_max_hz() const noexcept { return reliable_max_hz_; }

 private:
  MeasuredValidationOptions options_;
  std::vector<double> frequency_hz_;        // lines checked (up to max_frequency_hz)
  std::vector<std::complex<double>> data_;  // G_fit(jω)·H1/G_fit(jω + σ_w) per line
  std::vector<double> weight_;              // 1/e² (V2)
  std::vector<std::size_t> lo_, hi_;        // the averaging window of each point, [lo, hi]
  std::vector<double> error_;               // ε of each point
  std::size_t first_point_ = 0;             // the first reliable point
  std::size_t reliable_points_ = 0;         // one past the last reliable point (0: none)
  double reliable_min_hz_ = 0.0;            // points before the first unreliable one
  double reliable_max_hz_ = 0.0;
};

// One-shot: MeasuredFrfCheck(measured, fit, Nyquist of the compensator, options).check(...).
MeasuredValidation validate_on_measured_frf(const DiscreteStateSpace& compensator,
                                            const frf::FrfData& measured,
                                            const modal::ModalModel& fit,
                                            const MeasuredValidationOptions& options = {});

}  // namespace drivecal::compensator
