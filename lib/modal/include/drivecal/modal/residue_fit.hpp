#pragma once
// Residues for given poles by linear least squares (least-squares frequency domain, LSFD;
// docs/modal-fit.md §7): with every ω, ζ, p fixed, G(s) of modal_model.hpp is linear in
// α, β, r and D. The weighted complex error w_f (G(s_f) − H_f), s_f = j ω_f + 1/τ (the data of an
// exponentially windowed response is G(s + 1/τ)), is minimised over its real and imaginary parts.
//
// Static gain: a position-controlled drive with integral action has G(0) = 1 exactly (contract,
// "Units and signs"), a value the data cannot show (no 0 Hz line) but the compensator relies on.
// With constrain_static_gain the fit eliminates D = g₀ − Σ α/ω² − Σ r/p, so G(0) = g₀ holds
// exactly.

#include "drivecal/modal/modal_model.hpp"
#include "drivecal/modal/weighted_frf.hpp"

namespace drivecal::modal {

struct ResidueOptions {
  bool constrain_static_gain = true;
  double static_gain = 1.0;  // g₀, finite
  // σ_c, the prior standard deviation of every normalised residue (a = α/ω², b = β/ω, c = r/p,
  // D: each term's size relative to G(0) = 1, of order one for a physical term) used by
  // fit_modal_model: λ = s/σ_c with s the residual standard deviation of the fit, so that a residue
  // c costs (c/σ_c)² in the BIC. Two near-equal heavily damped poles with huge residues of
  // opposite sign (an ill-conditioned way to fit noise, which extrapolates wildly outside the
  // band) are then only kept if the data demand them. Infinity: no prior.
  double residue_prior_std = 10.0;
  // σ_D, the same for the direct term D = G(∞).
  double direct_term_prior_std = 10.0;

  // Throws InputError naming the violated field ("ResidueOptions.static_gain").
  void validate() const;
};

struct ResidueFitResult {
  ModalModel model;  // the poles given, residues and D fitted
  double cost = 0;   // ½ Σ_f w_f² |G(s_f) − H_f|²
};

// `poles` gives ω, ζ of each mode and damped pair and p of each real pole; its residues and D are
// ignored. With data.residue_prior_weight λ > 0 the prior rows λ·(a, b, c, D) join the least
// squares. Throws InputError for an invalid pole set or a rank-deficient problem (two equal poles:
// the data rows alone decide, the prior would hide it).
ResidueFitResult fit_residues(const WeightedFrf& data, const ModalModel& poles,
                              const ResidueOptions& options);

// ½ Σ_f w_f² |G(s_f) − H_f|² + ½ λ² Σ (a² + b² + c² + D²) of a model (λ:
// data.residue_prior_weight), the objective of fit_residues and refine_modal_model.
double weighted_cost(const WeightedFrf& data, const ModalModel& model);
// The prior's part ½ λ² Σ (a² + b² + c² + D²) alone.
double prior_cost(const WeightedFrf& data, const ModalModel& model);

}  // namespace drivecal::modal
