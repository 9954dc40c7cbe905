#pragma once
// Options of the whole modal fit (docs/modal-fit.md). Every default is the automatic fit: no user
// input needed. The overrides of SelectionOptions let a user correct the automatic choice.

#include <cstddef>
#include <optional>
#include <vector>

#include "drivecal/modal/lscf.hpp"
#include "drivecal/modal/modal_refinement.hpp"
#include "drivecal/modal/pole_cluster.hpp"
#include "drivecal/modal/residue_fit.hpp"
#include "drivecal/modal/stabilisation_diagram.hpp"
#include "drivecal/modal/weighted_frf.hpp"

namespace drivecal::modal {

struct SelectionOptions {
  // A mode is kept only if its peak in the data (|term| at s = 1/τ + jω, which is |α + jβω|/(2ζω²)
  // without a window) is at least this fraction of the FRF level |H| around its frequency (median
  // over ω(1 ± ζ_id) and at least 5 lines) ...
  double min_local_contribution = 0.02;
  // ... and if the median coherence over the same lines is at least this (a peak of low coherence
  // is a disturbance in the response, not a resonance the hammer excited) ...
  double min_mode_coherence = 0.5;
  // ... and if the fit without it is worse by at least this much in the Bayesian information
  // criterion BIC = N_eff ln(2·cost/N) + k ln N_eff, N = 2·lines, N_eff = N/κ
  // (WeightedFrf::line_correlation), k = parameters ("strong evidence").
  double min_bic_gain = 10.0;
  // ... and if the refined fit determines it: one standard deviation (ceres::Covariance) of its
  // frequency at most this fraction of it, of its damping at most max_relative_damping_std of it.
  double max_relative_frequency_std = 0.01;
  double max_relative_damping_std = 0.25;
  // Non-modal terms (damped pairs, real poles) the search may add beyond the stable ones, each kept
  // only if it gains min_bic_gain.
  int max_added_terms = 3;
  // Start grid of that search: this many log-spaced frequencies over the band, pairs with each of
  // the damping ratios below (all ≥ max_mode_damping) and real poles.
  int search_frequencies = 24;
  // A search pair that ends on ζ = max_mode_damping may become a mode (docs/modal-fit.md §6,
  // "Weak modes"): if the fit with it as a mode is as good and the diagram supports it.
  bool confirm_search_modes = true;
  std::vector<double> search_damping_ratios = {0.5, 0.9};

  // --- overrides (none by default) ---
  // Exactly this many modes: the most significant (BIC gain) if more were found, else the best
  // remaining mode clusters are added (longest stable run, then most members; every pole of the
  // diagram belongs to a cluster). These modes are then kept whatever their significance.
  std::optional<std::size_t> number_of_modes;
  // A mode near each of these frequencies, kept whatever its significance: the best cluster within
  // override_frequency_tolerance, else the nearest pole of the highest order, else a start at the
  // given frequency with ζ = 0.05.
  std::vector<double> include_frequencies_hz;
  // No mode within override_frequency_tolerance of these.
  std::vector<double> exclude_frequencies_hz;
  double override_frequency_tolerance = 0.03;  // relative

  // Throws InputError naming the violated field ("SelectionOptions.number_of_modes").
  void validate() const;
};

struct ModalFitOptions {
  WeightingOptions weighting;
  LscfOptions lscf;
  StabilisationOptions stabilisation;
  ClusterOptions clusters;
  SelectionOptions selection;
  ResidueOptions residues;
  RefinementOptions refinement;

  // Validates every part; the error names the field ("ModalFitOptions.lscf.max_order").
  void validate() const;
};

}  // namespace drivecal::modal
