#pragma once
// What a modal fit did and why (docs/modal-fit.md §6): the orders used, poles per order,
// every pole cluster with the decision taken on it, the chosen modes with their reason and
// uncertainty, and the fit quality. brief_report() is the text a commissioning engineer reads.

#include <cstddef>
#include <string>
#include <vector>

#include "drivecal/modal/modal_model.hpp"
#include "drivecal/modal/modal_refinement.hpp"
#include "drivecal/modal/pole_cluster.hpp"

namespace drivecal::modal {

// Upper end of the roll-off check above the band, relative to band_max.
inline constexpr double kRolloffCheckFactor = 10.0;

enum class ClusterDecision {
  mode,         // in the model as a physical mode
  damped_pair,  // in the model as a heavily damped pair
  real_pole,    // in the model as a real pole
  rejected,
};
const char* to_string(ClusterDecision decision) noexcept;

struct ClusterReport {
  PoleCluster cluster;
  ClusterDecision decision = ClusterDecision::rejected;
  std::string reason;  // e.g. "stable over 2 orders < 4", "contribution 0.4 % < 2 %"
};

struct ModeReport {
  Mode mode;
  ModeUncertainty std;                  // one standard deviation (0 when not available)
  double identified_damping_ratio = 0;  // as in the data, before the window correction
  double local_contribution = 0;        // peak contribution / |H| around the mode
  double bic_gain = 0;                  // BIC without the mode − BIC with it (> 0: it helps)
  std::string reason;                   // why it was chosen
};

struct ModalFitSummary {
  double band_min_hz = 0;
  double band_max_hz = 0;
  // Up to where the data measure |G| well enough to confirm a compensated response
  // (WeightedFrf::trusted_max_hz): the compensator claims its bandwidth only up to it.
  double trusted_max_hz = 0;
  std::size_t lines = 0;
  double window_decay_rate_per_s = 0;  // 1/τ removed from every pole
  double line_correlation = 1.0;       // κ of the lines (WeightedFrf): BIC and covariance use it
  std::vector<int> orders;
  std::vector<std::size_t> poles_per_order;         // in the band
  std::vector<std::size_t> stable_poles_per_order;  // of them classified stable
  std::vector<ClusterReport> clusters;
  std::vector<ModeReport> modes;                 // parallel to the model's modes
  std::vector<ModeUncertainty> damped_pair_std;  // parallel to the model's damped pairs
  std::vector<RealPoleUncertainty> real_pole_std;
  double direct_term_std = 0;
  std::vector<std::string> added_terms;    // non-modal terms the search added, and why
  std::vector<std::string> dropped_modes;  // modes not from a cluster that were dropped, and why

  bool static_gain_constrained = false;
  double static_gain = 0;  // G(0) of the model
  double residue_fit_cost =
      0;  // ½ Σ w²|e|² after the linear residue fit with the final poles' starts
  double initial_cost = 0;  // before the final refinement
  double final_cost = 0;
  int iterations = 0;
  bool converged = false;
  std::string refinement_message;
  bool covariance_available = false;
  // sqrt(Σ γ² |G − H|²/|H|² / Σ γ²) over the band, and the largest |G − H|/|H| where γ² ≥ 0.9.
  double rms_relative_error = 0;
  double max_relative_error = 0;
  // The measurement channel's delay τ_d, s, fitted with the poles (docs/modal-fit.md §8a): the
  // measured FRF is e^{−s τ_d} G(s), the model is the delay-free G (negative: the data lead, as
  // when the force channel's anti-alias filter delays the force), and its standard deviation
  // (0 without covariance). 0 and false when not fitted (RefinementOptions::fit_channel_delay).
  // The delay is tested like a term: kept if the BIC without it is worse by ≥ min_bic_gain
  // (channel_delay_bic_gain, and the decision in channel_delay_reason), else τ_d = 0.
  bool channel_delay_fitted = false;
  double channel_delay_s = 0;
  double channel_delay_std_s = 0;
  double channel_delay_bic_gain = 0;
  std::string channel_delay_reason;
  // λ of the prior on the normalised residues at the end (WeightedFrf::residue_prior_weight).
  double residue_prior_weight = 0;
  // The model above the band, where nothing was measured: max |G(f)| / |G(band_max)| over
  // f in [band_max, kRolloffCheckFactor·band_max] (warned about when > 1: the model rises where a
  // drive's G falls), and |G| / |G(band_max)| at the check range's end.
  double above_band_peak_ratio = 0;
  double above_band_end_ratio = 0;
  std::vector<std::string> warnings;

  std::string brief_report() const;
};

}  // namespace drivecal::modal
