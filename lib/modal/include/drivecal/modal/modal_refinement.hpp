#pragma once
// Nonlinear refinement of every modal parameter (ω, ζ, α, β of each mode and damped pair, p, r of
// each real pole, D) on the complex FRF with Ceres (docs/modal-fit.md §8). Residuals
// are the real and imaginary parts of w_f (G(s_f) − H_f), s_f = jω_f + 1/τ, so the parameters are
// those of the unwindowed G: the exponential window's damping is removed exactly (σ = σ_id − 1/τ,
// which is ζ = ζ_id − 1/(ω_n τ) to first order). Internally a pair is (ω, ζ, a = α/ω², b = β/ω) and
// a real pole (p, c = r/p), all of order one; with the static-gain constraint D is eliminated.
// The residues being linear, Ceres moves only the poles (variable projection: the residues of each
// step are the linear least-squares solution); the covariance is that of all parameters.
// Ceres stays private: no Ceres type in this header.

#include <string>
#include <vector>

#include "drivecal/modal/modal_model.hpp"
#include "drivecal/modal/residue_fit.hpp"
#include "drivecal/modal/weighted_frf.hpp"

namespace drivecal::modal {

struct RefinementOptions {
  bool enabled = true;
  int max_iterations = 200;
  double function_tolerance = 1e-9;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-9;
  // A mode's ω stays within (1 ± frequency_bound) of its start (the poles are good to ~1 %; a
  // pole that wants to move further is fitting something else).
  double frequency_bound = 0.05;
  // Lower bound of every ζ, keeping the refined poles stable (ζ > 0).
  double min_damping_ratio = 1e-4;
  // Damping of the damped pairs: ζ in [min_pair_damping, max_pair_damping] (min_pair_damping at
  // most the modes' upper bound max_mode_damping; ζ ≤ 1: complex or critically damped poles, so
  // that both poles of a pair obey the frequency bounds below; an overdamped pair's slow pole
  // would lie up to 2ζ times below its ω, where nothing bounds it. Two real poles are two real
  // pole terms). A damped pair down to ζ = 0.15 is a heavily damped pole the diagram did not
  // stabilise (at the noisy top of the band a ζ = 0.2 pole moves more than the clusters' 1 %
  // between orders); it is kept as a non-modal term, not reported as a mode.
  double min_pair_damping = 0.15;
  double max_pair_damping = 1.0;
  // Bounds of ω, p of damped pairs and real poles relative to the band:
  // [band_min/term_band_factor_low, band_max·term_band_factor]. Below the band nothing is
  // measured: a term allowed to move there bends G between 0 Hz and the band's lower edge unseen,
  // and a compensator built on it is wrong exactly where the force is quasi-static. The same holds
  // at the band's lowest lines, which an impulse FRF measures least well (leakage of the record and
  // windows, which the coherence does not show: a few per cent of bias were seen at the first line
  // with γ² = 0.999): a term there is seen from one side only. term_band_factor_low = 1/3 keeps
  // every non-modal term at least three times the lowest line's frequency.
  double term_band_factor = 10.0;
  double term_band_factor_low = 1.0 / 3.0;
  // The measurement channel's delay τ_d (docs/modal-fit.md §8a): the data are e^{−s_f τ_d} G(s_f),
  // which a sum of modes follows only to first order (a pure delay is not rational; its first
  // order is the same poles with other residues, docs/modal-fit.md D2). With fit_channel_delay the
  // refinement estimates τ_d with the poles (it multiplies the whole basis, so variable projection
  // keeps it among the nonlinear parameters) within [min_channel_delay_s, max_channel_delay_s];
  // the model stays the delay-free G. The default bounds admit a lead only (τ_d ≤ 0): the delay of
  // the reference (force) channel, such as the hammer channel's anti-alias filter, which the
  // runtime path does not have. A lag of the response channel (the drive's current sampling) is
  // in the runtime path as well and belongs to G; and a lag is what the plant's own dynamics
  // above the band look like in it (a pair at ω_n far above the band lags by ≈ 2ζ/ω_n), so a
  // free lag trades with them (seen: +500 µs with a 1.3 kHz ζ 0.15 pair on the analytic FRF of
  // the simulated machine, whose true delay is 0). −0.5 ms is ten times the delay of a 5 kHz
  // anti-alias filter and keeps ω τ_d at a 500 Hz band's top within π/2.
  // Off by default (docs/modal-fit.md §8a): on the noisy FRFs measured it was never significant
  // and changed nothing, while on a very clean
  // FRF of a plant that is not a finite sum of modes (sampled loops) it takes a spurious lead
  // (−228 µs on the simulated machine's analytic FRF) that leaves the delay-free G's phase wrong.
  bool fit_channel_delay = false;
  double min_channel_delay_s = -0.5e-3;
  double max_channel_delay_s = 0.0;
  // Standard deviations from ceres::Covariance (scaled by the residual variance, see the doc).
  bool compute_covariance = true;

  // Throws InputError naming the violated field ("RefinementOptions.frequency_bound").
  void validate() const;
};

// One standard deviation of each parameter of a term.
struct ModeUncertainty {
  double frequency_hz = 0;
  double damping_ratio = 0;
  double residue = 0;
  double residue_s = 0;
};
struct RealPoleUncertainty {
  double frequency_hz = 0;
  double residue = 0;
};

struct RefinementResult {
  ModalModel model;
  double initial_cost = 0;  // ½ Σ w² |e|² at the start
  double final_cost = 0;
  int iterations = 0;
  bool converged = false;  // Ceres reported convergence
  std::string message;     // Ceres's termination message
  bool covariance_available = false;
  std::vector<ModeUncertainty> mode_std;         // parallel to model.modes
  std::vector<ModeUncertainty> damped_pair_std;  // parallel to model.damped_pairs
  std::vector<RealPoleUncertainty> real_pole_std;
  double direct_term_std = 0;
  // Modes whose ζ ended on a bound (min_damping_ratio or max_mode_damping), by index.
  std::vector<std::size_t> modes_at_damping_bound;
  // The channel delay τ_d, s, of the data this model belongs to (absolute: data.channel_delay_s
  // plus what the refinement moved it by; data.channel_delay_s when it was not fitted): the costs
  // are those of the data corrected by it (set_channel_delay). Its standard deviation (0 when not
  // fitted or no covariance) and whether it ended on its bound ±max_channel_delay_s.
  double channel_delay_s = 0;
  double channel_delay_std_s = 0;
  bool channel_delay_fitted = false;
  bool channel_delay_at_bound = false;
};

// Refines `start` (a ResidueFitResult's model, say). Modes keep ζ in [min_damping_ratio,
// max_mode_damping], damped pairs in [max_mode_damping, max_pair_damping], and each mode's
// frequency within (1 ± frequency_bound) of its anchor (mode_anchor_hz[k], where the diagram
// found it; empty: the start), so that repeated refinements cannot walk a mode away. With
// options.enabled = false the start is returned with its cost. With options.fit_channel_delay
// the data's channel delay (data.channel_delay_s, the start) is refined too
// (result.channel_delay_s). Never throws for non-convergence (see converged/message); throws
// InputError for invalid options or start.
RefinementResult refine_modal_model(const WeightedFrf& data, const ModalModel& start,
                                    const ResidueOptions& residue_options,
                                    const RefinementOptions& options, double max_mode_damping,
                                    const std::vector<double>& mode_anchor_hz = {});

}  // namespace drivecal::modal
