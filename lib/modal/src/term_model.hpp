#pragma once
// The modal model in normalised parameters with its analytic derivatives (docs/modal-fit.md
// §8):
//   pair (mode or damped pair)  x = (ω, ζ, a, b):  (a + b·σ) / (σ² + 2ζσ + 1),  σ = s/ω
//                               so α = a ω², β = b ω
//   real pole                   x = (p, c):         c / (1 + s/p),  so r = c p
//   direct term                 x = (D), or D = g₀ − Σ a − Σ c when G(0) = g₀ is imposed
// G(0) = Σ a + Σ c + D.

#include <complex>
#include <cstddef>
#include <utility>
#include <vector>

#include "drivecal/modal/modal_model.hpp"
#include "drivecal/modal/modal_refinement.hpp"
#include "drivecal/modal/weighted_frf.hpp"

namespace drivecal::modal::detail {

struct Layout {
  std::size_t modes = 0;
  std::size_t pairs = 0;
  std::size_t reals = 0;
  bool free_direct_term = false;  // false: D eliminated by the static gain

  std::size_t size() const noexcept {
    return 4 * (modes + pairs) + 2 * reals + (free_direct_term ? 1 : 0);
  }
  std::size_t pair_offset(std::size_t k) const noexcept { return 4 * k; }  // modes, then pairs
  std::size_t real_offset(std::size_t j) const noexcept { return 4 * (modes + pairs) + 2 * j; }
  std::size_t direct_offset() const noexcept { return 4 * (modes + pairs) + 2 * reals; }
};

// G(s) at s = sigma + j omega for parameters x, and its derivative with respect to every
// parameter (jacobian: layout.size() values, may be null); `static_gain` is g₀ when D is
// eliminated. Derivatives of a pair with N = a + bσ, Q = σ² + 2ζσ + 1, T = N/Q:
//   ∂T/∂a = 1/Q, ∂T/∂b = σ/Q, ∂T/∂ζ = −2σN/Q², ∂T/∂ω = −(σ/ω)(b/Q − N(2σ + 2ζ)/Q²);
// of a real pole T = c/(1 + s/p): ∂T/∂c = 1/(1 + s/p), ∂T/∂p = c (s/p²)/(1 + s/p)²;
// with D eliminated every ∂/∂a and ∂/∂c gains −1.
std::complex<double> evaluate_terms(const Layout& layout, const double* x, double sigma,
                                    double omega, double static_gain,
                                    std::complex<double>* jacobian);

// A row of the prior on the normalised residues (weighted_frf.hpp, residue_fit.hpp): the residual
// Σ coefficient·x[index] − target, linear in the residues a, b, c and D.
struct PriorRow {
  std::vector<std::pair<std::size_t, double>> terms;  // (parameter index, coefficient)
  double target = 0;
};
// λ·a, λ·b for every pair, λ·c for every real pole, and λ_D·D: the free D itself, or, with D
// eliminated by G(0) = g₀, λ_D(g₀ − Σ a − Σ c) as −λ_D Σ a − λ_D Σ c − (−λ_D g₀). None for λ ≤ 0.
// λ_D (lambda_direct) weighs the D row instead of λ.
std::vector<PriorRow> prior_rows(const Layout& layout, double lambda, double lambda_direct,
                                 double static_gain);

// The lowest frequency a damped pair may take in the refinement (modal_refinement.hpp): the band's
// [band_min/term_band_factor_low, …], and high enough that even the least damped pair decays at
// least as fast as the exponential window, ζω ≥ 1/τ for ζ ≥ min_pair_damping.
double damped_pair_min_frequency_hz(const WeightedFrf& data, const RefinementOptions& options,
                                    double max_mode_damping);

// The layout of a model (D free or eliminated).
Layout layout_of(const ModalModel& model, bool free_direct_term);
// Normalised parameters of a model.
std::vector<double> to_parameters(const ModalModel& model, const Layout& layout);
// The model of normalised parameters.
ModalModel from_parameters(const std::vector<double>& x, const Layout& layout, double static_gain);

}  // namespace drivecal::modal::detail
