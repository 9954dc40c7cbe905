#pragma once
// The FRF lines a modal fit uses: the chosen estimator inside the fit band, with the weight of each
// line (docs/modal-fit.md §2):
//
//   w_f = sqrt(γ_f² / (1 − γ_f² + ε)) / max(|H_f|, floor)
//
// The first factor is the inverse of the H1 estimator's standard deviation relative to |H|
// (var Ĥ1 ≈ |H|² (1 − γ²) / (2 n_d γ²)), ε keeping it finite where γ² = 1; dividing by |H| makes
// the fit minimise the relative error, which is what a compensator that inverts G needs.

#include <complex>
#include <cstddef>
#include <optional>
#include <vector>

#include "drivecal/frf/frf_data.hpp"
#include "drivecal/modal/modal_model.hpp"

namespace drivecal::modal {

enum class FrfEstimator {
  h1,  // S_xy/S_xx: noise on the output (motor torque), the default for impulse tests
  h2,  // S_yy/S_yx: noise on the input
};

struct WeightingOptions {
  FrfEstimator estimator = FrfEstimator::h1;
  // Fit band. None: from the lowest line, and up to the automatic upper end below.
  std::optional<double> band_min_hz;
  std::optional<double> band_max_hz;
  // Automatic upper end: where the coherence is lost for good. The local coherence of a line is
  // the median γ² over the lines within a relative distance auto_band_relative_width of its
  // frequency, f/(1 + r) … f·(1 + r), and over at least auto_band_smoothing_lines lines centred on
  // it. Scanning up from the first line whose local coherence reaches auto_band_min_coherence, the
  // band ends at the last line before the local coherence first falls below it. The median over a
  // relative window ignores an anti-resonance's narrow dip (a few per cent of f wide) and the
  // chance lines of high γ² among pure noise (with few averages a noise line has γ² ≥ 0.5 now and
  // then) that a short average would take for data. At most auto_band_max_hz: the compensator's
  // band of interest (a 250 Hz bandwidth target) with a factor of two, below the drive's own
  // high-frequency dynamics (coupling mode, sampled loops) that a wider band would force the fit to
  // model.
  double auto_band_min_coherence = 0.5;
  double auto_band_max_hz = 500.0;
  double auto_band_relative_width = 0.1;
  std::size_t auto_band_smoothing_lines = 5;
  // The trusted band (WeightedFrf::trusted_max_hz): up to where one line of the FRF measures |G|
  // to this relative error (1σ) or better, var Ĥ1/|H|² ≈ (1 − γ²)/(2 n_d γ²), i.e. where the local
  // coherence (as above) is ≥ 1/(1 + 2 n_d e²) (0.83 for n_d = 10 averages and e = 10 %). Above
  // it the data cannot confirm a compensated response within ±10 %, and the fit, which follows
  // the noise there, was seen 10–20 % off the true |G| (γ² 0.45–0.8 on the simulated machine).
  double trusted_relative_error = 0.1;
  // ε of the coherence weight, > 0.
  double coherence_epsilon = 1e-3;
  // Weight the relative error (divide by |H|); false: the absolute error.
  bool relative_error = true;
  // floor = magnitude_floor_fraction · max |H| in the band, so a line near zero cannot dominate.
  double magnitude_floor_fraction = 1e-3;
  // At least this many lines in the band.
  std::size_t min_lines = 20;

  // Throws InputError naming the violated field ("WeightingOptions.coherence_epsilon").
  void validate() const;
};

struct WeightedFrf {
  std::vector<double> frequency_hz;     // ascending, inside the band
  std::vector<std::complex<double>> h;  // the estimator
  std::vector<double> coherence;        // γ² (1 where the data had none)
  std::vector<double> weight;           // w_f above
  double band_min_hz = 0;
  double band_max_hz = 0;
  // The trusted band's upper end (WeightingOptions::trusted_relative_error), ≤ band_max_hz;
  // band_max_hz when the data have no coherence or no number of averages.
  double trusted_max_hz = 0;
  double magnitude_floor = 0;  // floor of the relative weight's |H|
  // 1/τ of the exponential window, 1/s (0: none). The data is G(s + 1/τ) at s = j2πf.
  double window_decay_rate_per_s = 0;
  // κ ≥ 1: how much more a sum over the lines varies than it would with independent lines. The
  // exponential window correlates the noise of neighbouring lines: with w(t) = e^{−t/τ} the noise
  // of lines m apart correlates as ρ_m = 1/(1 + jπτ m Δf) (the transform of w², record ≫ τ), and
  // κ = Σ_m Re ρ_m = (π/a)·coth(π/a), a = πτΔf (docs/modal-fit.md, "Correlated lines"). 1 without
  // a window. The BIC counts N/κ independent observations and the covariance is scaled by κ.
  double line_correlation = 1.0;
  // λ of the Gaussian prior on the normalised residues (a = α/ω², b = β/ω of each pair, c = r/p of
  // each real pole, and D; residue_fit.hpp): the least squares gain the rows λ·a, λ·b, λ·c, λ·D.
  // 0: none (make_weighted_frf leaves it 0; fit_modal_model sets it, docs/modal-fit.md §7).
  double residue_prior_weight = 0;
  // λ_D of the same prior on the direct term D (its row λ_D·D instead of λ·D).
  double direct_term_prior_weight = 0;
  // τ_d, s: the measurement channel's delay removed from h (docs/modal-fit.md §8a). The measured
  // FRF is H_f = e^{−s_f τ_d} G(s_f), s_f = 1/τ + jω_f (a delay or the linear-phase part of an
  // anti-alias filter in one channel; τ_d < 0: the force channel lags, H leads), and h holds
  // H_f·e^{s_f τ_d}, the delay-free G(s_f) that the modal model fits. 0 from make_weighted_frf; set
  // by set_channel_delay. The weights are those of the measured H (|e^{s_f τ_d}| = e^{τ_d/τ}
  // differs from 1 by 2.5·10⁻⁴ for 55 µs and τ = 0.22 s, far below the weights' own precision).
  double channel_delay_s = 0;

  std::size_t size() const noexcept { return frequency_hz.size(); }
};

// κ of WeightedFrf::line_correlation for an exponential window of time constant τ (0: none, κ = 1)
// on lines Δf apart. Throws InputError for a negative τ or a non-positive Δf.
double line_correlation(double window_tau_s, double line_spacing_hz);

// Checks the data (lengths, ascending positive frequencies, finite values, γ² in [0, 1]) and
// selects the band. Throws InputError naming the field ("FrfData.h1[17]") or the option.
WeightedFrf make_weighted_frf(const frf::FrfData& data, const WeightingOptions& options);

// Sets the channel delay removed from h to `delay_s` (WeightedFrf::channel_delay_s): h_f is
// multiplied by e^{s_f (delay_s − data.channel_delay_s)}. Throws InputError for a non-finite delay.
void set_channel_delay(WeightedFrf& data, double delay_s);

// Replaces |H_f| in the relative weights by the model's |G(s_f)| (same floor). No effect when
// options.relative_error is false.
void reweight_with_model(WeightedFrf& data, const ModalModel& model,
                         const WeightingOptions& options);

}  // namespace drivecal::modal
